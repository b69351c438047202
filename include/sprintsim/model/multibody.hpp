#pragma once
/// The multibody model built from an imported ModelSpec: kinematics, mass
/// matrix and inverse dynamics with exact derivatives, in Eigen types only
/// (no Simbody in this header). q is in the model's coordinate order, radians
/// and metres, and v = q̇ (every joint is a function-based joint with
/// nq = nu). The equations are in docs/theory.md, section "Multibody".
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "sprintsim/model/model.hpp"

namespace sprintsim::model {

/// A load in the form GRF arrive in (OpenSim ExternalForce, point and force
/// expressed in ground): force F_G [N] applied at the material point of `body`
/// that coincides with the ground point p_G [m] at the current pose, plus a
/// free moment M_G [N m].
struct ExternalLoad {
  int body = 0;
  Eigen::Vector3d point_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d moment_G = Eigen::Vector3d::Zero();
};

/// A station's position and velocity and its body's angular velocity (ground)
/// with their partials: what a force element at a body point needs.
struct StationKinematics {
  Eigen::Vector3d p, v, w;
  Eigen::Matrix3d R_GB;            ///< ∂p/∂p_B
  Eigen::MatrixXd dp_dq, dv_dq, dv_dv, dw_dq, dw_dv;  ///< 3 × nq each (∂p/∂v = 0)
};

/// τ and its partials. Columns of dtau_dloads: for load i, 6 columns
/// [F_x F_y F_z M_x M_y M_z] starting at 6 i (∂τ/∂F = −Jᵀ).
struct InverseDynamicsDerivatives {
  Eigen::VectorXd tau;
  Eigen::MatrixXd dtau_dq, dtau_dv, dtau_da, dtau_dloads;
  /// ∂τ/∂p_G of each load's application point: 3 columns per load (eq. 15b).
  Eigen::MatrixXd dtau_dpoints;
};

class Multibody {
public:
  explicit Multibody(ModelSpec spec);

  int nq() const { return static_cast<int>(spec_.coordinates.size()); }
  int num_bodies() const { return static_cast<int>(spec_.bodies.size()); }
  const ModelSpec& spec() const { return spec_; }
  Eigen::VectorXd default_q() const;

  /// X_GB of every body.
  std::vector<Transform> calc_body_poses(const Eigen::VectorXd& q) const;
  Eigen::Vector3d calc_station_position(const Eigen::VectorXd& q, int body,
                                        const Eigen::Vector3d& p_B) const;
  Eigen::Vector3d calc_station_velocity(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                        int body, const Eigen::Vector3d& p_B) const;
  Eigen::Vector3d calc_station_acceleration(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                            const Eigen::VectorXd& a, int body,
                                            const Eigen::Vector3d& p_B) const;
  /// 3 × nq: ∂(station velocity)/∂v = ∂(station position)/∂q.
  Eigen::MatrixXd calc_station_jacobian(const Eigen::VectorXd& q, int body,
                                        const Eigen::Vector3d& p_B) const;
  /// Positions (3 × k) and stacked Jacobians (3k × nq) of k stations in one
  /// kinematic pass.
  void calc_stations(const Eigen::VectorXd& q, const std::vector<int>& bodies,
                     const std::vector<Eigen::Vector3d>& points, Eigen::Matrix3Xd& positions,
                     Eigen::MatrixXd* jacobian) const;
  /// ∇²_z (wᵀ τ(z)) for z = (q, v, a) (3 nq × 3 nq, symmetric), the loads held fixed (their
  /// points fixed in ground): the inverse dynamics' contribution to a Hessian of the
  /// Lagrangian with multipliers w (second-order adjoints over one recorded tape of the
  /// recursive pass, the (q, v, a) directions coloured by the tree; eqs. 14b, 14e).
  Eigen::MatrixXd calc_inverse_dynamics_hessian(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                const Eigen::VectorXd& a, const Eigen::VectorXd& w,
                                                const std::vector<ExternalLoad>& loads = {}) const;
  /// ∇(wᵀ τ) for multipliers w by one reverse sweep through the recursive pass (eq. 14d):
  /// τ and the rows wᵀ ∂τ/∂· of InverseDynamicsDerivatives, each matrix one row (dtau_da =
  /// (M w)ᵀ, dtau_dloads 6 columns and dtau_dpoints 3 per load). What a Lagrangian gradient
  /// needs, at a fraction of the cost of the full first-order block.
  InverseDynamicsDerivatives calc_inverse_dynamics_gradient(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                            const Eigen::VectorXd& a, const Eigen::VectorXd& w,
                                                            const std::vector<ExternalLoad>& loads = {}) const;
  /// The same by hyper-dual numbers (8 × 8 lanes per pass), slow: the reference for tests and bench.
  Eigen::MatrixXd calc_inverse_dynamics_hessian_reference(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                          const Eigen::VectorXd& a, const Eigen::VectorXd& w,
                                                          const std::vector<ExternalLoad>& loads = {}) const;
  /// Station kinematics with exact partials (dual numbers through the
  /// recursive pass, theory.md eq. 14).
  StationKinematics calc_station_kinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& v, int body,
                                            const Eigen::Vector3d& p_B) const;
  /// 3 × nq angular velocity Jacobian of a body, in ground.
  Eigen::MatrixXd calc_angular_jacobian(const Eigen::VectorXd& q, int body) const;
  /// 3 × n_markers, ground frame.
  Eigen::Matrix3Xd calc_marker_positions(const Eigen::VectorXd& q) const;
  Eigen::Vector3d calc_com(const Eigen::VectorXd& q) const;
  /// The whole-body centre of mass and its 3 × nq Jacobian ∂c/∂q = Σ mᵢ Jᵢ / Σ mᵢ, Jᵢ the
  /// station Jacobian of body i's mass centre (theory.md eq. 107b).
  Eigen::Vector3d calc_com(const Eigen::VectorXd& q, Eigen::MatrixXd& jacobian) const;
  Eigen::Vector3d calc_com_velocity(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const;
  Eigen::MatrixXd calc_mass_matrix(const Eigen::VectorXd& q) const;

  /// τ = M(q) a + C(q, v) − g(q) − Σ Jᵢᵀ loadᵢ: the generalized forces that
  /// produce acceleration a (docs/theory.md eq. 12).
  Eigen::VectorXd calc_inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                        const Eigen::VectorXd& a,
                                        const std::vector<ExternalLoad>& loads = {}) const;
  /// τ with ∂τ/∂q, ∂τ/∂v (one vector forward sweep over a tape of our recursive
  /// Newton–Euler pass, eq. 14, exact to rounding), ∂τ/∂a = M(q) and ∂τ/∂loads.
  InverseDynamicsDerivatives calc_inverse_dynamics_derivatives(
      const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
      const std::vector<ExternalLoad>& loads = {}) const;

private:
  struct HessianPlan;  // the Hessian's seed colouring and recovery (inverse_dynamics.cpp)
  static std::shared_ptr<const HessianPlan> make_hessian_plan(const ModelSpec& spec);
  void check_sizes(const Eigen::VectorXd& q, const char* what) const;
  ModelSpec spec_;
  std::shared_ptr<const HessianPlan> hessian_plan_;
};

}  // namespace sprintsim::model
