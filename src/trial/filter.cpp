#include "sprintsim/trial/filter.hpp"

#include <cmath>
#include <complex>
#include <string>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::trial {

namespace {
// Butterworth sections by the bilinear transform with pre-warping (eqs. 20–21):
// the same denominators for low- and high-pass, numerators ω_a² (1 + z⁻¹)² or
// K² (1 − z⁻¹)² (first-order section: ω_a (1 + z⁻¹) or K (1 − z⁻¹)).
std::vector<Biquad> butterworth(int order, double fc, double fs, bool high) {
  const char* kind = high ? "high-pass" : "low-pass";
  if (order < 1) throw InputError("Butterworth filter order " + std::to_string(order) + ", expected >= 1");
  if (!(fc > 0) || !(fc < fs / 2))
    throw InputError(std::string(kind) + " cut-off " + std::to_string(fc) + " Hz, expected 0 < fc < " +
                     std::to_string(fs / 2) + " Hz (half the sampling rate)");
  // Below 1e-4 of the sampling rate the sections' coefficients lose every digit (the gain ω_a²
  // underflows against K²) and the filtered data become NaN.
  if (fc < 1e-4 * fs)
    throw InputError(std::string(kind) + " cut-off " + text::format_number(fc) + " Hz, expected at least 1e-4 of the " +
                     "sampling rate (" + text::format_number(1e-4 * fs) + " Hz)");
  const double K = 2.0 * fs;
  const double wa = K * std::tan(M_PI * fc / fs);  // pre-warped analog cut-off (eq. 20)
  std::vector<Biquad> sos;
  for (int k = 0; k < order / 2; ++k) {
    // Analog pole pair wa·exp(±jθ), θ = π(2k + 1 + n)/(2n) (eq. 21).
    const double theta = M_PI * (2.0 * k + 1.0 + order) / (2.0 * order);
    const double re = wa * std::cos(theta), mag2 = wa * wa;
    const double a0 = K * K - 2.0 * re * K + mag2;
    const double g = high ? K * K : mag2;
    Biquad b;
    b.b0 = g / a0;
    b.b1 = (high ? -2.0 : 2.0) * g / a0;
    b.b2 = g / a0;
    b.a1 = (2.0 * mag2 - 2.0 * K * K) / a0;
    b.a2 = (K * K + 2.0 * re * K + mag2) / a0;
    sos.push_back(b);
  }
  if (order % 2) {
    const double a0 = K + wa;
    const double g = high ? K : wa;
    Biquad b;
    b.b0 = g / a0;
    b.b1 = (high ? -g : g) / a0;
    b.a1 = (wa - K) / a0;
    sos.push_back(b);
  }
  return sos;
}
}  // namespace

std::vector<Biquad> butterworth_lowpass(int order, double fc, double fs) { return butterworth(order, fc, fs, false); }
std::vector<Biquad> butterworth_highpass(int order, double fc, double fs) { return butterworth(order, fc, fs, true); }

Eigen::VectorXd filter_causal(const std::vector<Biquad>& sos, const Eigen::VectorXd& x) {
  Eigen::VectorXd y = x;
  if (x.size() == 0) return y;
  for (const auto& s : sos) {
    // Transposed direct form II, started at the steady state of a constant
    // input y[0] (output g·y[0] with g the section's DC gain, 0 for a high-pass).
    const double x0 = y[0];
    const double g = (s.b0 + s.b1 + s.b2) / (1.0 + s.a1 + s.a2);
    double z2 = (s.b2 - s.a2 * g) * x0;
    double z1 = (s.b1 - s.a1 * g) * x0 + z2;
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double xi = y[i];
      const double yi = s.b0 * xi + z1;
      z1 = s.b1 * xi - s.a1 * yi + z2;
      z2 = s.b2 * xi - s.a2 * yi;
      y[i] = yi;
    }
  }
  return y;
}

Eigen::VectorXd pad_odd(const Eigen::VectorXd& x, int n) {
  const Eigen::Index N = x.size();
  if (n <= 0 || N < 2) return x;
  n = static_cast<int>(std::min<Eigen::Index>(n, N - 1));
  Eigen::VectorXd y(N + 2 * n);
  for (int k = 0; k < n; ++k) {
    y[n - 1 - k] = 2.0 * x[0] - x[k + 1];
    y[n + N + k] = 2.0 * x[N - 1] - x[N - 2 - k];
  }
  y.segment(n, N) = x;
  return y;
}

Eigen::VectorXd filtfilt(const std::vector<Biquad>& sos, const Eigen::VectorXd& x) {
  Eigen::VectorXd y = filter_causal(sos, x);
  y.reverseInPlace();
  y = filter_causal(sos, y);
  y.reverseInPlace();
  return y;
}

Eigen::VectorXd filtfilt_scipy(const std::vector<Biquad>& sos, int order, const Eigen::VectorXd& x) {
  const int padlen = 3 * (order + 1);
  if (x.size() <= padlen)
    throw InputError("zero-lag filtering needs more than " + std::to_string(padlen) + " samples, found " +
                     std::to_string(x.size()));
  const Eigen::VectorXd y = filtfilt(sos, pad_odd(x, padlen));
  return y.segment(padlen, x.size());
}

Eigen::VectorXd lowpass_zero_lag(const Eigen::VectorXd& x, double fs, double fc, int order) {
  if (fc <= 0) return x;
  return filtfilt_scipy(butterworth_lowpass(order, fc, fs), order, x);
}

}  // namespace sprintsim::trial
