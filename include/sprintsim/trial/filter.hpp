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

/// Butterworth high-pass of `order` at `fc` (same poles, s → ω_a/s).
std::vector<Biquad> butterworth_highpass(int order, double fc, double fs);

/// Causal filtering; the state starts at the steady state of x[0].
Eigen::VectorXd filter_causal(const std::vector<Biquad>& sos, const Eigen::VectorXd& x);

/// Mirror-and-invert padding (x[−k] = 2 x[0] − x[k]) of `n` samples per end.
Eigen::VectorXd pad_odd(const Eigen::VectorXd& x, int n);

/// Forward then backward pass (zero phase, squared magnitude response).
Eigen::VectorXd filtfilt(const std::vector<Biquad>& sos, const Eigen::VectorXd& x);

/// Zero-lag filtering as scipy.signal.filtfilt(b, a, x) does by default:
/// odd extension of padlen = 3·(order + 1) samples, both passes started at
/// their steady state, extension removed. Needs x.size() > padlen.
Eigen::VectorXd filtfilt_scipy(const std::vector<Biquad>& sos, int order, const Eigen::VectorXd& x);

/// 4th-order (or `order`) zero-lag Butterworth low-pass, scipy-compatible;
/// fc <= 0 returns x unchanged.
Eigen::VectorXd lowpass_zero_lag(const Eigen::VectorXd& x, double fs, double fc, int order = 4);

}  // namespace sprintsim::trial
