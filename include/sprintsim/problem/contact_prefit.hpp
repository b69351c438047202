#pragma once
/// The contact model fitted to the measured ground reaction forces at the measured kinematics,
/// before the optimal control problem (docs/theory.md "The contact pre-fit"): the foot's
/// calibrated parameters (sphere positions, stiffness, dissipation) minimise the squared
/// difference between the spheres' summed force and moment at the data's q, q̇ and the force
/// plate's, over the stance of every trial and a margin around it, by projected
/// Levenberg–Marquardt inside the parameters' bounds. The first iterate of the tracking problem
/// then starts from contact forces that already resemble the data instead of from the layout's
/// generic values.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sprintsim/effects/builtin.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/problem/tracking_problem.hpp"

namespace sprintsim::problem {

struct ContactPrefitOptions {
  double margin = 0.03;         ///< [s] samples from touchdown − margin to take-off + margin
  int max_iterations = 100;
  double moment_length = 0.2;   ///< [m] moments scaled by body weight × this (forces by body weight)
  /// Weight of the horizontal force residuals: at the data's kinematics a sphere's friction points
  /// along the IK's own (noisy) slip velocity, which the solve then adjusts; the normal force and
  /// the centre of pressure (the moments) are what the parameters must get right.
  double horizontal_weight = 0.2;
  double plane_tolerance = 1e-4;  ///< [m] scale of the sphere-plane residuals (eq. 39)
  /// [m] scale of the prior on the sphere coordinates (eq. 114b): each pulled towards the
  /// layout's position (heights towards it after their common shift). At fixed, noisy IK
  /// kinematics the centre of pressure alone would move spheres by centimetres to fit it.
  double position_prior = 0.01;
  /// The fit is kept only when the vertical force's RMS difference after it is at most this
  /// fraction of the one before (eq. 114c); otherwise the parameters go back to their start.
  double keep_ratio = 0.7;
};

struct ContactPrefitResult {
  int samples = 0, iterations = 0;
  double cost_before = 0, cost_after = 0;   ///< ½ Σ r² of the scaled residuals, after: plus the prior
  /// RMS difference of the contact model's force from the measured, per component [N].
  Eigen::Vector3d force_rmsd_before = Eigen::Vector3d::Zero(), force_rmsd_after = Eigen::Vector3d::Zero();
  /// The vertical force's RMS difference relative to the measured range [%], before and after.
  double vertical_percent_before = 0, vertical_percent_after = 0;
  std::vector<std::string> names;           ///< the fitted parameters
  Eigen::VectorXd before, after;            ///< their values
  bool kept = false;                        ///< the fit is in the contact (else its start is)
  bool fitted() const { return !names.empty() && samples > 0; }
};

/// Fits the parameters of `contact` marked calibrate (the others held) and writes the result
/// into it when it is kept (ContactPrefitResult::kept; else the start stays). Trials without a stance inside their data, or no calibrated parameter: nothing
/// changes (samples = 0 or names empty).
ContactPrefitResult prefit_contact(const model::Multibody& model, effects::FootContact& contact,
                                   const std::vector<TrackedTrial>& trials, const ContactPrefitOptions& options = {});

/// The pre-fit's scaled residuals at the contact's current parameters (eq. 114a: per sample the
/// force over body weight and the moment about the trial's moment point over body weight ×
/// moment_length, then the sphere-plane residuals over plane_tolerance) and, when J is given,
/// their Jacobian over the calibrated parameters (in parameter order).
void contact_prefit_residuals(const model::Multibody& model, effects::FootContact& contact,
                              const std::vector<TrackedTrial>& trials, const ContactPrefitOptions& options,
                              Eigen::VectorXd& residuals, Eigen::MatrixXd* jacobian);

/// "contact pre-fit: ..." lines for the log.
std::string describe(const ContactPrefitResult& result);

}  // namespace sprintsim::problem
