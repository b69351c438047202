#pragma once
/// Digital Butterworth low-pass filters (bilinear transform with pre-warping,
/// second-order sections) and the zero-lag forward–backward application
/// (docs/theory.md eqs. 20–22).
#include <Eigen/Core>
#include <vector>

namespace sprintsim::trial {

/// One biquad y = (b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²) x.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

/// Butterworth low-pass of `order` at cut-off `fc` [Hz] for sampling rate `fs` [Hz].
std::vector<Biquad> butterworth_lowpass(int order, double fc, double fs);

/// Causal filtering; the state starts at the steady state of x[0].
Eigen::VectorXd filter_causal(const std::vector<Biquad>& sos, const Eigen::VectorXd& x);

/// Mirror-and-invert padding (x[−k] = 2 x[0] − x[k]) of `n` samples per end.
Eigen::VectorXd pad_odd(const Eigen::VectorXd& x, int n);

/// Forward then backward pass (zero phase, squared magnitude response).
Eigen::VectorXd filtfilt(const std::vector<Biquad>& sos, const Eigen::VectorXd& x);

}  // namespace sprintsim::trial
