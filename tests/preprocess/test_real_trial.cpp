// Trial processing on the Dorn sprint (../shared/data).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/trial/emg.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"
#include "support/support.hpp"

using namespace sprintsim;

TEST_CASE("sprint stances are found at the documented times (±1 ms)", "[trial]") {
  const std::string d = test::data_path("dorn2012_sprint/sprint/");
  const auto loads = trial::read_external_loads(d + "sprint_grf.xml");
  const auto grf = trial::read_storage(loads.datafile);
  const auto s = preprocess::find_all_stances(loads, grf, 20.0);
  REQUIRE(s.size() == 4);
  const double expect[4][2] = {{0.359, 0.480}, {0.589, 0.708}, {0.821, 0.943}, {1.044, 1.168}};
  const char* feet[4] = {"r", "l", "r", "l"};
  for (int i = 0; i < 4; ++i) {
    CHECK(s[i].foot == feet[i]);
    CHECK(std::abs(s[i].touchdown - expect[i][0]) <= 0.001 + 1e-9);
    CHECK(std::abs(s[i].takeoff - expect[i][1]) <= 0.001 + 1e-9);
  }
}

TEST_CASE("every right-leg EMG channel is active during the right stances", "[trial]") {
  const std::string d = test::data_path("dorn2012_sprint/");
  auto env = trial::emg_envelope(trial::read_emg_csv(d + "derived/JA1Gait35_emg_raw.csv"));
  trial::normalise_emg({&env});
  const double right[2][2] = {{0.359, 0.480}, {0.821, 0.943}}, left[2][2] = {{0.589, 0.708}, {1.044, 1.168}};
  auto mean_in = [&](Eigen::Index c, const double (*iv)[2]) {
    double s = 0;
    int n = 0;
    for (int k = 0; k < 2; ++k)
      for (Eigen::Index i = 0; i < env.time.size(); ++i)
        if (env.time[i] >= iv[k][0] && env.time[i] <= iv[k][1]) {
          s += env.data(i, c);
          ++n;
        }
    return s / n;
  };
  REQUIRE(env.labels.size() == 12);
  const std::vector<std::string> stance_muscles{"VMO", "VL", "GMED", "GMAX", "MHAMS", "LHAMS", "MGAST", "LGAST", "MSOLEUS"};
  for (size_t c = 0; c < env.labels.size(); ++c) {
    INFO(env.labels[c]);
    const Eigen::Index ci = static_cast<Eigen::Index>(c);
    std::vector<double> v(env.data.col(ci).data(), env.data.col(ci).data() + env.data.rows());
    std::sort(v.begin(), v.end());
    const double baseline = v[v.size() / 10];  // 10th percentile: the channel at rest
    const double r = mean_in(ci, right), l = mean_in(ci, left);
    CHECK(r > 2.5 * baseline);  // active during the right stances
    // The stance muscles are right-leg: far more active in right than in left stances.
    // (TA, RF and AddMagnus peak in the right swing, i.e. during the left stances.)
    if (std::find(stance_muscles.begin(), stance_muscles.end(), env.labels[c]) != stance_muscles.end()) CHECK(r > 2.0 * l);
  }
}

TEST_CASE("a processed sprint trial: window, splined kinematics, GRF, ID, EMG, record", "[trial]") {
  const std::string d = test::data_path("dorn2012_sprint/");
  model::Multibody mb(model::read_osim(d + "model/JA1_SCALED_Osim40.osim"));
  preprocess::IkToolOptions o;
  o.locks = test::reference_ik_locks();
  const auto ik = preprocess::run_inverse_kinematics(mb, trial::read_trc(d + "sprint/sprint.trc"), o);
  trial::write_storage("sprint_ik_full.mot", ik.motion);
  preprocess::TrialOptions to;
  to.emg_files = {d + "derived/JA1Gait35_emg_raw.csv"};
  const auto T = preprocess::make_trial(mb, "sprint_ik_full.mot", d + "sprint/sprint_grf.xml", to);
  CHECK(T.stance.foot == "r");
  CHECK(T.stance.touchdown == Approx(0.359));
  CHECK(T.window.start == Approx(0.308));  // 0.309 snapped to 250 Hz
  CHECK(T.window.end == Approx(0.528));    // 0.530 snapped
  CHECK(T.time.size() == 56);
  // Pelvis forward speed ≈ 9.5 m/s.
  CHECK(T.v.col(mb.spec().find_coordinate("pelvis_tx")).mean() == Approx(9.5).margin(0.3));
  // Right vertical GRF peaks near 3.3 BW inside the window, zero in flight.
  const auto& r = T.grf[0];
  CHECK(r.foot == "r");
  CHECK(r.force.col(1).maxCoeff() > 2000);
  CHECK(std::abs(r.force(0, 1)) < 50);
  CHECK(T.pelvis_residuals.cols() == 6);
  CHECK(T.emg.labels.size() == 12);
  CHECK(T.emg.data.maxCoeff() <= 1.0 + 1e-12);
  CHECK(T.record.size() >= 5);
}

TEST_CASE("every .mot/.sto in ../shared/data reads", "[trial]") {
  for (const char* f : {"dorn2012_sprint/sprint/sprint_ik.mot", "dorn2012_sprint/sprint/sprint_id.sto",
                        "dorn2012_sprint/sprint/sprint_grf.mot", "dorn2012_sprint/sprint/sprint_ik_marker_errors.sto",
                        "dorn2012_sprint/jog/jog_ik.mot", "dorn2012_sprint/jog/jog_grf.mot", "dorn2012_sprint/jog/jog_id.sto",
                        "dorn2012_sprint/jog/jog_ik_marker_errors.sto", "hamner2013_run3/ikTrackingData.sto",
                        "hamner2013_run3/Run_3_grf.mot", "rajagopal2016_run/grf_run.mot",
                        "falisse2019_mtu_polynomials/muscle_analysis_input/dummy_motion.mot"}) {
    INFO(f);
    const auto t = trial::read_storage(test::data_path(f));
    CHECK(t.time.size() > 10);
    CHECK(t.data.cols() >= 3);
    CHECK(t.data.allFinite());
  }
  CHECK(trial::read_storage(test::data_path("dorn2012_sprint/sprint/sprint_ik.mot")).in_degrees);
  CHECK(trial::read_storage(test::data_path("hamner2013_run3/Run_3_grf.mot")).labels[0] == "R_ground_force_vx");
}
