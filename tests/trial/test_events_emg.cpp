#include <catch2/catch.hpp>

#include <cmath>
#include <complex>

#include "sprintsim/core/error.hpp"
#include "sprintsim/trial/emg.hpp"
#include "sprintsim/trial/events.hpp"
#include "sprintsim/trial/filter.hpp"

using namespace sprintsim;

namespace {
// 1 kHz vertical force with two stances, 0.1–0.2 s and 0.501–0.621 s.
trial::Table two_stances() {
  trial::Table t;
  t.file = "grf.mot";
  t.labels = {"fy"};
  const int n = 801;
  t.time.resize(n);
  t.data.setZero(n, 1);
  for (int i = 0; i < n; ++i) {
    const double s = i / 1000.0;
    t.time[i] = s;
    if (s >= 0.1 - 1e-9 && s < 0.2 - 1e-9) t.data(i, 0) = 30 + 1000 * std::sin(M_PI * (s - 0.1) / 0.1);
    if (s >= 0.501 - 1e-9 && s < 0.621 - 1e-9) t.data(i, 0) = 30 + 1500 * std::sin(M_PI * (s - 0.501) / 0.12);
  }
  return t;
}
}  // namespace

TEST_CASE("stances from a 20 N threshold and the window snapped to motion capture", "[unit]") {
  const auto grf = two_stances();
  const auto s = trial::find_stances(grf, "fy", "r", 20.0);
  REQUIRE(s.size() == 2);
  CHECK(s[0].touchdown == Approx(0.100));
  CHECK(s[0].takeoff == Approx(0.200));
  CHECK(s[1].touchdown == Approx(0.501));
  CHECK(s[1].takeoff == Approx(0.621));
  Eigen::VectorXd mocap(201);
  for (int i = 0; i < 201; ++i) mocap[i] = 0.004 * i;  // 250 Hz
  const auto w = trial::analysis_window(s[1], grf, mocap, 50);
  CHECK(w.start == Approx(0.452));  // 0.451 → nearest 250 Hz sample
  CHECK(w.end == Approx(0.672));    // 0.671 → nearest
}

TEST_CASE("a threshold never crossed and a window off the data are refused, naming the file", "[unit]") {
  auto grf = two_stances();
  CHECK_THROWS_WITH(trial::find_stances(grf, "fy", "r", 5000.0),
                    Catch::Contains("grf.mot: column 'fy' never rises through 5000 N"));
  const auto s = trial::find_stances(grf, "fy", "r", 20.0);
  Eigen::VectorXd mocap(26);
  for (int i = 0; i < 26; ++i) mocap[i] = 0.1 + 0.004 * i;  // 0.1–0.2 s only
  CHECK_THROWS_WITH(trial::analysis_window(s[0], grf, mocap, 50, "ik.mot"), Catch::Contains("ik.mot: the window") &&
                                                                            Catch::Contains("runs off the kinematics"));
  CHECK_THROWS_WITH(trial::analysis_window(s[0], grf, mocap, 150), Catch::Contains("runs off the GRF record"));
  grf.data(150, 0) = std::nan("");
  CHECK_THROWS_WITH(trial::find_stances(grf, "fy", "r", 20.0), Catch::Contains("is NaN"));
}

TEST_CASE("non-uniform sampling is refused with the row", "[unit]") {
  trial::Table t;
  t.file = "emg.csv";
  t.first_data_line = 2;
  t.time.resize(5);
  t.time << 0, 0.001, 0.002, 0.0035, 0.0045;
  CHECK_THROWS_WITH(trial::uniform_rate(t), Catch::Contains("emg.csv:5: time step") && Catch::Contains("expected uniform sampling"));
  t.time << 0, 1, 2, 3, 4;  // 1 Hz: times in milliseconds read as seconds, or frame numbers
  CHECK_THROWS_WITH(trial::uniform_rate(t), Catch::Contains("emg.csv: sampled at 1 Hz, expected at least 10 Hz"));
  t.time << 0, 0.1, 0.2, 0.3, 0.4;
  CHECK(trial::uniform_rate(t) == Approx(10));
}

TEST_CASE("EMG envelope: a burst gives a high envelope only where it is active", "[unit]") {
  trial::Table raw;
  raw.file = "burst.csv";
  raw.labels = {"VL", "TA"};
  const int n = 3000;
  raw.time.resize(n);
  raw.data.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const double t = i / 1500.0;
    raw.time[i] = t;
    const double carrier = std::sin(2 * M_PI * 97.0 * t) + 0.5 * std::sin(2 * M_PI * 211.0 * t);
    raw.data(i, 0) = 0.3 + ((t > 0.8 && t < 1.2) ? 1.0 : 0.02) * carrier;  // DC offset removed by the band-pass
    raw.data(i, 1) = 0.02 * carrier;
  }
  auto env = trial::emg_envelope(raw);
  auto env2 = env;
  trial::normalise_emg({&env, &env2});
  CHECK(env.data.col(0).maxCoeff() == Approx(1.0));
  const double inside = env.data(1500, 0), outside = env.data(300, 0);
  CHECK(inside > 0.8);
  CHECK(outside < 0.1);
  const std::string csv = "time,VL\n0,1\n0.001,x\n";
  CHECK_THROWS_WITH(trial::read_emg_csv_string(csv, "e.csv"), Catch::Contains("e.csv:3: channel 'VL': found 'x'"));
  CHECK_THROWS_WITH(trial::read_emg_csv_string("t,VL\n", "h.csv"), Catch::Contains("h.csv:1: first column is 't'"));
  CHECK_THROWS_WITH(trial::read_emg_csv_string("time,VL,VL\n0,1,2\n", "d.csv"),
                    Catch::Contains("d.csv:1: channel 'VL' is named twice (columns 2 and 3)"));
  CHECK_THROWS_WITH(trial::read_emg_csv_string("time,,VL\n0,1,2\n", "n.csv"), Catch::Contains("n.csv:1: column 2 has no name"));
  CHECK_THROWS_WITH(trial::read_emg_csv_string("time\n0\n", "o.csv"), Catch::Contains("o.csv:1: only a time column"));
}

TEST_CASE("high-pass Butterworth: zero DC gain, -3 dB at the cut-off", "[unit]") {
  const auto sos = trial::butterworth_highpass(4, 20.0, 1500.0);
  const auto gain = [&](double f) {
    const std::complex<double> z1 = std::polar(1.0, -2.0 * M_PI * f / 1500.0);
    std::complex<double> h = 1.0;
    for (const auto& s : sos) h *= (s.b0 + s.b1 * z1 + s.b2 * z1 * z1) / (1.0 + s.a1 * z1 + s.a2 * z1 * z1);
    return std::abs(h);
  };
  CHECK(gain(0.0) == Approx(0.0).margin(1e-12));
  CHECK(gain(20.0) == Approx(1.0 / std::sqrt(2.0)).margin(1e-9));
  CHECK(gain(700.0) == Approx(1.0).margin(1e-3));
}
