#pragma once
/// A torque-driven tracking problem with the measured GRF prescribed: the
/// diagnosis baseline of DESIGN.md ("ideal joint torques instead of muscles,
/// measured GRF prescribed") and the first full use of the transcription, the
/// Layout and the Ipopt adapter on a multibody model (docs/nlp_layout.md).
///
/// Variables (one trial): q, v at the 3N + 1 Radau points; per mesh interval
/// the controls a = v̇ (nq) and τ for every non-root coordinate. Constraints:
/// collocation defects for q̇ = v and v̇ = a (linear); at each interval start the
/// inverse dynamics with the measured GRF equals τ (root rows: 0, i.e. no
/// pelvis residuals), rows divided by body weight. Cost: tracking of the measured coordinates at the
/// collocation points (Radau quadrature) + effort on τ and a.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/transcription/layout.hpp"
#include "sprintsim/transcription/radau.hpp"

namespace sprintsim::problem {

struct TrackingData {
  Eigen::VectorXd time;          ///< mesh points t_0 < … < t_N (uniform) [s]
  Eigen::MatrixXd q, v, a;       ///< experimental coordinates at the mesh points (rows = time)
  /// Loads at each mesh point (prescribed GRF), one vector per point.
  std::vector<std::vector<model::ExternalLoad>> loads;
};

struct TorqueTrackingWeights {
  double tracking = 1.0;   ///< on Σ ((q − q̂)/s)², s = 10 % of the coordinate's range (pelvis_tx: 0.01 m)
  double torque = 1e-4;    ///< on Σ (τ/100 N m)²
  double acceleration = 1e-6;  ///< on Σ (a/100)²
};

class TorqueTrackingProblem : public nlp::SparseNlp {
public:
  TorqueTrackingProblem(const model::Multibody& model, TrackingData data, TorqueTrackingWeights weights = {});

  int num_variables() const override { return layout_.num_variables(); }
  int num_constraints() const override { return layout_.num_constraints(); }
  void bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl, Eigen::VectorXd& gu) const override;
  Eigen::VectorXd initial_guess() const override;
  double objective(const Eigen::VectorXd& x) const override;
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  nlp::SparsityPattern jacobian_pattern() const override { return jac_; }
  void jacobian_values(const Eigen::VectorXd& x, Eigen::VectorXd& values) const override;
  /// The exact Hessian of the Lagrangian: the objective's diagonal plus, per interval, the
  /// inverse dynamics' second derivatives over (q, v, a) at its start weighted by the multipliers.
  bool has_hessian() const override { return true; }
  nlp::SparsityPattern hessian_pattern() const override { return hes_; }
  void hessian_values(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda,
                      Eigen::VectorXd& values) const override;

  const transcription::Layout& layout() const { return layout_; }
  /// q at the mesh points of a solution (rows = mesh points).
  Eigen::MatrixXd mesh_q(const Eigen::VectorXd& x) const;
  /// The largest |root residual| over the mesh points of a solution [N or N m].
  double max_root_residual(const Eigen::VectorXd& x) const;

private:
  int qi(int point, int c) const { return q0_ + point * n_ + c; }
  int vi(int point, int c) const { return v0_ + point * n_ + c; }
  int ai(int interval, int c) const { return a0_ + interval * n_ + c; }
  int ti(int interval, int k) const { return t0_ + interval * na_ + k; }
  Eigen::VectorXd experimental_q(int point) const;
  void build_hessian_pattern();
  void node_dynamics(const Eigen::VectorXd& x, int interval, model::InverseDynamicsDerivatives* d,
                     Eigen::VectorXd* tau) const;

  const model::Multibody& model_;
  TrackingData data_;
  TorqueTrackingWeights w_;
  transcription::RadauCollocation rc_;
  transcription::Layout layout_;
  int N_ = 0, n_ = 0, na_ = 0;
  int q0_ = 0, v0_ = 0, a0_ = 0, t0_ = 0;
  std::vector<int> root_, actuated_;  ///< coordinate indices
  Eigen::VectorXd scale_;             ///< tracking normalisation per coordinate
  double h_ = 0;
  double weight_ = 1;  ///< body weight [N]: the dynamics rows are divided by it
  nlp::SparsityPattern jac_;
  std::vector<double> jac_constant_;  ///< values of the linear defect entries
  std::vector<int> dyn_entry_;        ///< start of each interval's dynamics block in the value vector
  nlp::SparsityPattern hes_;          ///< lower triangle, each entry once
  std::vector<std::vector<int>> node_vars_;  ///< per interval: q(3i), v(3i), a_i variable indices
  std::vector<std::vector<int>> node_slot_;  ///< per interval: slot of (a, b), a ≥ b, row-major lower
  std::vector<std::pair<int, double>> objective_diag_;  ///< (slot, ∂²J/∂x²)
  int dyn_row0_ = 0;                  ///< first dynamics constraint row
};

}  // namespace sprintsim::problem
