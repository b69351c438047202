#include <catch2/catch.hpp>

#include <cmath>
#include <complex>

#include "sprintsim/core/error.hpp"
#include "sprintsim/trial/filter.hpp"
#include "sprintsim/trial/quintic_spline.hpp"

using namespace sprintsim;

namespace {
double gain(const std::vector<trial::Biquad>& sos, double f, double fs) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * M_PI * f / fs);
  std::complex<double> h = 1.0;
  for (const auto& s : sos) h *= (s.b0 + s.b1 * z1 + s.b2 * z1 * z1) / (1.0 + s.a1 * z1 + s.a2 * z1 * z1);
  return std::abs(h);
}
}  // namespace

TEST_CASE("Butterworth low-pass: unit DC gain, -3 dB at the cut-off, maximally flat", "[unit]") {
  for (int order : {1, 2, 3, 4, 6}) {
    const auto sos = trial::butterworth_lowpass(order, 20.0, 1000.0);
    CHECK(gain(sos, 0.0, 1000.0) == Approx(1.0).margin(1e-12));
    CHECK(gain(sos, 20.0, 1000.0) == Approx(1.0 / std::sqrt(2.0)).margin(1e-9));
    // Bilinear Butterworth: |H|² = 1 / (1 + (tan(πf/fs)/tan(πfc/fs))^(2n)).
    const double r = std::tan(M_PI * 60.0 / 1000.0) / std::tan(M_PI * 20.0 / 1000.0);
    CHECK(gain(sos, 60.0, 1000.0) == Approx(1.0 / std::sqrt(1.0 + std::pow(r, 2 * order))).epsilon(1e-9));
  }
  CHECK_THROWS_WITH(trial::butterworth_lowpass(4, 600.0, 1000.0), Catch::Contains("half the sampling rate"));
  // Far below the rate the sections lose every digit and the data would become NaN.
  CHECK_THROWS_WITH(trial::butterworth_lowpass(4, 1e-300, 1000.0), Catch::Contains("expected at least 1e-4 of the sampling rate"));
  CHECK_NOTHROW(trial::butterworth_lowpass(4, 0.2, 1000.0));
}

TEST_CASE("filtfilt keeps slow signals and has no phase lag", "[unit]") {
  const double fs = 250.0;
  Eigen::VectorXd x(500);
  for (int i = 0; i < 500; ++i) x[i] = std::sin(2 * M_PI * 2.0 * i / fs) + 0.3 * std::sin(2 * M_PI * 60.0 * i / fs);
  const auto y = trial::filtfilt(trial::butterworth_lowpass(4, 12.0, fs), trial::pad_odd(x, 250));
  double worst = 0;
  for (int i = 50; i < 450; ++i) worst = std::max(worst, std::abs(y[250 + i] - std::sin(2 * M_PI * 2.0 * i / fs)));
  CHECK(worst < 2e-3);
}

TEST_CASE("quintic spline differentiates smooth data", "[unit]") {
  const int n = 200;
  Eigen::VectorXd t(n), y(n);
  for (int i = 0; i < n; ++i) {
    t[i] = 0.004 * i;
    y[i] = std::sin(5.0 * t[i]);
  }
  const trial::QuinticSpline s(t, y);
  for (int i = 40; i < 160; i += 7) {
    const double ti = t[i] + 0.001;
    CHECK(s.eval(ti, 0) == Approx(std::sin(5 * ti)).margin(1e-9));
    CHECK(s.eval(ti, 1) == Approx(5 * std::cos(5 * ti)).margin(1e-6));
    CHECK(s.eval(ti, 2) == Approx(-25 * std::sin(5 * ti)).margin(1e-4));
  }
}
