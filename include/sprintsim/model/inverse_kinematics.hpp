#pragma once
/// Inverse kinematics of one frame: weighted least squares of marker errors,
/// min_q Σ wᵢ ‖xᵢ(q) − mᵢ‖², with locked coordinates fixed and clamped
/// coordinates kept in range (docs/theory.md eq. 16), solved by a projected
/// Levenberg–Marquardt iteration on the exact marker Jacobians.
#include <Eigen/Core>
#include <vector>

#include "sprintsim/model/multibody.hpp"

namespace sprintsim::model {

struct IkFrameResult {
  Eigen::VectorXd q;
  double total_squared_error = 0;  ///< Σ wᵢ‖eᵢ‖² [m²]
  double rms_error = 0;            ///< unweighted RMS over markers present [m]
  double max_error = 0;            ///< [m]
  int iterations = 0;
  bool converged = false;
};

class InverseKinematicsSolver {
public:
  /// `markers`: indices into the model's markers; `weights` the same length;
  /// `locked`: one flag per coordinate (locked ones keep their initial value).
  InverseKinematicsSolver(const Multibody& model, std::vector<int> markers, std::vector<double> weights,
                          std::vector<bool> locked);
  /// targets: 3 × markers.size() in ground [m]; NaN columns are skipped.
  IkFrameResult solve(const Eigen::Matrix3Xd& targets, const Eigen::VectorXd& q_init) const;

  int max_iterations = 200;
  double step_tolerance = 1e-10;

private:
  const Multibody& model_;
  std::vector<int> markers_;
  std::vector<double> weights_;
  std::vector<int> free_;  // free coordinate indices
  std::vector<int> bodies_;
  std::vector<Eigen::Vector3d> points_;
};

}  // namespace sprintsim::model
