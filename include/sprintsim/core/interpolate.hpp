#pragma once
/// Piecewise-linear interpolation of sampled data, held constant beyond the
/// first and last samples — the one used for EMG envelopes, GRF resampling,
/// data on the collocation grid and warm starts.
#include <Eigen/Core>

namespace sprintsim {

/// y sampled at increasing times t (at least one sample), evaluated at s.
double interpolate_linear(const Eigen::VectorXd& t, const Eigen::VectorXd& y, double s);

/// The same at every entry of `at`.
Eigen::VectorXd interpolate_linear(const Eigen::VectorXd& t, const Eigen::VectorXd& y, const Eigen::VectorXd& at);

}  // namespace sprintsim
