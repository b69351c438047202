#pragma once
/// Exact muscle–tendon path geometry of an imported model: MTU length (sum of
/// straight segments between the active path points), lengthening speed and
/// moment arms r = −∂L/∂q, with ConditionalPathPoints switched by their
/// coordinate's range and MovingPathPoints moving with their coordinate
/// (docs/theory.md eqs. 50–52). Wrap objects are ignored (warned at import).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sprintsim/model/multibody.hpp"

namespace sprintsim::model {

struct PathGeometry {
  Eigen::VectorXd length;        ///< L_i [m], one per muscle
  Eigen::VectorXd speed;         ///< dL_i/dt [m/s] (lengthening positive)
  Eigen::MatrixXd moment_arms;   ///< r_ij = −∂L_i/∂q_j [m or -], muscles × nq
};

/// All muscles of the model at (q, v); `with_moment_arms` false skips the
/// derivative passes (speed is then not computed either).
PathGeometry calc_muscle_paths(const Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                               bool with_moment_arms = true);

/// The coordinates a muscle can depend on: those of the joints on the tree
/// path between the bodies of its path points, plus the coordinates that
/// drive its conditional and moving points, in model order.
std::vector<int> find_spanned_coordinates(const ModelSpec& spec, int muscle);

/// InputError naming the muscle and the field when a parameter is missing or
/// not positive (max_isometric_force, optimal_fiber_length, tendon_slack_length)
/// or the pennation angle is outside [0, π/2).
void check_muscle_parameters(const ModelSpec& spec);

}  // namespace sprintsim::model
