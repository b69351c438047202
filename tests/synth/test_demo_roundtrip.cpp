#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <fstream>
#include <random>

#include "sprintsim/core/error.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/synth/demo_trial.hpp"
#include "sprintsim/preprocess/id_tool.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/preprocess/loads.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/trc.hpp"
#include "support/support.hpp"

using namespace sprintsim;

TEST_CASE("IK recovers the known motion of the demo trial and ID runs on it", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  mkdir("demo_roundtrip", 0755);
  const auto files = synth::make_demo_trial(mb, "demo_roundtrip");
  const auto data = trial::read_trc(files.markers);
  const auto ik = preprocess::run_inverse_kinematics(mb, data, {});
  const auto truth = trial::read_storage(files.truth_mot);
  CHECK(ik.frames_not_converged == 0);
  CHECK((ik.motion.data - truth.data).cwiseAbs().maxCoeff() < 1e-3);  // deg / m; markers written at 1e-10 mm
  CHECK(ik.marker_errors.data.col(2).maxCoeff() < 1e-6);
  // ID of the true motion (unfiltered) must equal the multibody ID at the splined states.
  const auto loads = trial::read_external_loads(files.grf_xml);
  const auto grf = trial::read_storage(loads.datafile);
  preprocess::IdToolOptions o;
  o.cutoff_hz = -1;
  const auto tau = preprocess::run_inverse_dynamics(mb, truth, &loads, &grf, o);
  CHECK(tau.labels.size() == static_cast<size_t>(mb.nq()));
  CHECK(tau.find("pelvis_ty_force") >= 0);
  CHECK(tau.find("knee_angle_r_moment") >= 0);
  // Vertical pelvis force balances weight plus inertia: its mean is close to zero
  // only when the GRF is included; without it the model hangs on the residual.
  const auto tau_free = preprocess::run_inverse_dynamics(mb, truth, nullptr, nullptr, o);
  const double with = tau.column("pelvis_ty_force").mean(), without = tau_free.column("pelvis_ty_force").mean();
  CHECK(without > with);
}

TEST_CASE("a .trc lacking a marker the IK needs is refused", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  mkdir("demo_missing", 0755);
  const auto files = synth::make_demo_trial(mb, "demo_missing");
  auto data = trial::read_trc(files.markers);
  preprocess::IkToolOptions o;
  o.weights["RKNE"] = 10.0;
  data.names[data.find("RKNE")] = "RKNEE_renamed";
  CHECK_THROWS_WITH(preprocess::run_inverse_kinematics(mb, data, o),
                    Catch::Contains("marker 'RKNE' missing; the IK needs it"));
}

TEST_CASE("ExternalLoads and marker-weight files: bad input names file, line and value", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  {
    std::ofstream f("loads_bad_frame.xml");
    f << "<OpenSimDocument><ExternalLoads><objects>\n<ExternalForce name=\"R\">\n<applied_to_body>calcn_r</applied_to_body>"
         "<force_expressed_in_body>tibia_r</force_expressed_in_body><force_identifier>f_v</force_identifier>"
         "<point_identifier>f_p</point_identifier></ExternalForce></objects></ExternalLoads></OpenSimDocument>\n";
  }
  CHECK_THROWS_WITH(trial::read_external_loads("loads_bad_frame.xml"),
                    Catch::Contains("loads_bad_frame.xml:2: ExternalForce 'R' has <force_expressed_in_body> tibia_r") &&
                        Catch::Contains("expects GRF expressed in ground"));
  {
    std::ofstream f("loads_bad_body.xml");
    f << "<OpenSimDocument><ExternalLoads><objects>\n<ExternalForce name=\"R\">\n<applied_to_body>calcn_rr</applied_to_body>"
         "<force_identifier>ground_force_r_v</force_identifier><point_identifier>ground_force_r_p</point_identifier>"
         "</ExternalForce></objects></ExternalLoads></OpenSimDocument>\n";
  }
  const auto spec = trial::read_external_loads("loads_bad_body.xml");
  const auto grf = trial::read_storage_string(
      "g\nendheader\ntime\tground_force_r_vx\tground_force_r_vy\tground_force_r_vz\tground_force_r_px\t"
      "ground_force_r_py\tground_force_r_pz\n0 1 2 3 4 5 6\n",
      "g.mot");
  CHECK_THROWS_WITH(preprocess::resolve_external_loads(spec, mb.spec(), grf),
                    Catch::Contains("is applied to body 'calcn_rr'") && Catch::Contains("did you mean 'calcn_r'"));
  {
    std::ofstream f("weights_bad.txt");
    f << "# marker weights\nRKNE 2\nRANK two\n";
  }
  CHECK_THROWS_WITH(preprocess::read_marker_weights("weights_bad.txt", nullptr),
                    Catch::Contains("weights_bad.txt:3: weight of marker 'RANK': found 'two', expected a number"));
  {
    std::ofstream f("weights_ok.txt");
    f << "RKNE 2\nRANK 0.5  # ankle\n";
  }
  const auto w = preprocess::read_marker_weights("weights_ok.txt", nullptr);
  CHECK(w.at("RKNE") == 2.0);
  CHECK(w.at("RANK") == 0.5);
}

TEST_CASE("calc_stations gives the same positions and Jacobians as the single-station calls", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  std::mt19937 rng(4);
  const auto s = test::random_state(mb.default_q(), rng, 0.4, 1, 1);
  const std::vector<int> bodies{0, 3, 6, model::kGround};
  const std::vector<Eigen::Vector3d> pts{{0.1, 0, 0}, {0.05, -0.02, 0.01}, {0.2, 0.0, -0.03}, {1, 2, 3}};
  Eigen::Matrix3Xd X;
  Eigen::MatrixXd J;
  mb.calc_stations(s.q, bodies, pts, X, &J);
  for (size_t i = 0; i < bodies.size(); ++i) {
    CHECK((X.col(i) - mb.calc_station_position(s.q, bodies[i], pts[i])).norm() < 1e-14);
    CHECK((J.middleRows(3 * i, 3) - mb.calc_station_jacobian(s.q, bodies[i], pts[i])).norm() < 1e-14);
  }
}

TEST_CASE("make_trial on the demo trial, and its bad inputs named by file", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  mkdir("demo_trial", 0755);
  const auto files = synth::make_demo_trial(mb, "demo_trial");
  const auto T = preprocess::make_trial(mb, files.truth_mot, files.grf_xml);
  // 2.5 BW · sin² bump over 0.1–0.3 s: 20 N is crossed at 0.107 s and 0.294 s.
  CHECK(T.stance.touchdown == Approx(0.107));
  CHECK(T.stance.takeoff == Approx(0.294));
  CHECK(T.window.start == Approx(0.055));  // 0.057 snapped to the 200 Hz samples
  CHECK(T.window.end == Approx(0.345));    // 0.344 snapped
  CHECK(T.time.size() == 59);
  CHECK(T.record.size() >= 4);
  {  // A known GRF delay moves the events and the resampled GRF back by it (eq. 125).
    preprocess::TrialOptions o;
    o.grf_time_offset = 0.004;
    const auto S = preprocess::make_trial(mb, files.truth_mot, files.grf_xml, o);
    CHECK(S.stance.touchdown == Approx(0.107 - 0.004));
    CHECK(S.stance.takeoff == Approx(0.294 - 0.004));
    const auto raw = trial::read_storage(trial::read_external_loads(files.grf_xml).datafile);
    const auto loads = trial::read_external_loads(files.grf_xml);
    // Unfiltered: the shifted series at a window time equals the record 4 ms later (linear interpolation).
    o.grf_cutoff = 0;
    const auto U = preprocess::make_trial(mb, files.truth_mot, files.grf_xml, o);
    int fy = -1;
    for (size_t c = 0; c < raw.labels.size(); ++c)
      if (raw.labels[c] == loads.forces[0].force_identifier + "y") fy = static_cast<int>(c);
    REQUIRE(fy >= 0);
    const double t = U.time[30] + 0.004;
    Eigen::Index i = 0;
    while (raw.time[i + 1] < t) ++i;
    const double w = (t - raw.time[i]) / (raw.time[i + 1] - raw.time[i]);
    CHECK(U.grf[0].force(30, 1) == Approx((1 - w) * raw.data(i, fy) + w * raw.data(i + 1, fy)).margin(1e-9));
  }
  {  // An explicit window, snapped to the 200 Hz samples; the time series cover it exactly.
    preprocess::TrialOptions o;
    o.window_start = 0.0612;
    o.window_end = 0.3207;
    const auto W = preprocess::make_trial(mb, files.truth_mot, files.grf_xml, o);
    CHECK(W.window.start == Approx(0.060));
    CHECK(W.window.end == Approx(0.320));
    CHECK(W.time[0] == Approx(0.060));
    CHECK(W.time[W.time.size() - 1] == Approx(0.320));
    CHECK(W.time.size() == 53);
    CHECK(W.stance.touchdown == Approx(0.107));
    o.window_end = 0.25;  // before take-off
    CHECK_THROWS_WITH(preprocess::make_trial(mb, files.truth_mot, files.grf_xml, o),
                      Catch::Contains("does not hold the r stance"));
    o.window_end = 5.0;  // past the kinematics
    CHECK_THROWS_WITH(preprocess::make_trial(mb, files.truth_mot, files.grf_xml, o),
                      Catch::Contains("runs past the kinematics"));
    o.window_end = std::numeric_limits<double>::quiet_NaN();  // only one end
    CHECK_THROWS_WITH(preprocess::make_trial(mb, files.truth_mot, files.grf_xml, o), Catch::Contains("needs both its start and its end"));
  }
  auto truth = trial::read_storage(files.truth_mot);
  // NaN inside the window.
  auto bad = truth;
  bad.data(40, 3) = std::nan("");
  trial::write_storage("demo_trial/nan.mot", bad);
  CHECK_THROWS_WITH(preprocess::make_trial(mb, "demo_trial/nan.mot", files.grf_xml),
                    Catch::Contains("demo_trial/nan.mot:") && Catch::Contains("is NaN inside the window"));
  // A missing column.
  auto missing = truth;
  missing.labels[5] = "not_a_coordinate";
  trial::write_storage("demo_trial/missing.mot", missing);
  CHECK_THROWS_WITH(preprocess::make_trial(mb, "demo_trial/missing.mot", files.grf_xml),
                    Catch::Contains("demo_trial/missing.mot: column 'pelvis_tz' missing"));
  // Non-uniform sampling.
  auto jumpy = truth;
  for (Eigen::Index i = 60; i < jumpy.time.size(); ++i) jumpy.time[i] += 0.002;
  trial::write_storage("demo_trial/jumpy.mot", jumpy);
  CHECK_THROWS_WITH(preprocess::make_trial(mb, "demo_trial/jumpy.mot", files.grf_xml),
                    Catch::Contains("demo_trial/jumpy.mot:") && Catch::Contains("expected uniform sampling"));
  // A window that runs off the kinematics.
  trial::Table short_kin = truth;
  short_kin.time = truth.time.head(40);
  short_kin.data = truth.data.topRows(40);
  trial::write_storage("demo_trial/short.mot", short_kin);
  CHECK_THROWS_WITH(preprocess::make_trial(mb, "demo_trial/short.mot", files.grf_xml), Catch::Contains("runs off the kinematics"));
}

TEST_CASE("the GRF offset scan recovers a known delay of the GRF record", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  mkdir("demo_offset", 0755);
  const auto files = synth::make_demo_trial(mb, "demo_offset");
  const auto truth = trial::read_storage(files.truth_mot);
  preprocess::IdToolOptions o;
  o.cutoff_hz = -1;
  // The force that balances the pelvis translations exactly (applied to the pelvis), recorded
  // 6 ms late: the scan must find 6 ms, with a residual at rounding level there.
  const auto free = preprocess::run_inverse_dynamics(mb, truth, nullptr, nullptr, o);
  trial::Table grf;
  grf.file = "delayed_grf.mot";
  grf.labels = {"f_vx", "f_vy", "f_vz", "f_px", "f_py", "f_pz"};
  grf.time = truth.time.array() + 0.006;
  grf.data = Eigen::MatrixXd::Zero(truth.time.size(), 6);
  grf.data.col(0) = free.column("pelvis_tx_force");
  grf.data.col(1) = free.column("pelvis_ty_force");
  grf.data.col(2) = free.column("pelvis_tz_force");
  trial::ExternalLoadsSpec loads;
  loads.file = "delayed.xml";
  loads.forces.push_back({"balance", "pelvis", "f_v", "f_p", "", 1});
  const auto scan = preprocess::scan_grf_offset(mb, truth, loads, grf, o, 0.012, 0.002);
  REQUIRE(scan.best >= 0);
  REQUIRE(scan.rows.size() == 13);
  const auto& best = scan.rows[static_cast<size_t>(scan.best)];
  CHECK(best.offset == Approx(0.006).margin(1e-12));
  CHECK(best.force_rms < 1e-6 * scan.body_weight);
  for (const auto& r : scan.rows)
    if (std::abs(r.offset - 0.006) > 1e-9) CHECK(r.force_rms > 1e-3 * scan.body_weight);
  CHECK(scan.body_weight == Approx(mb.spec().total_mass() * 9.80665));
  // Frames the shifted record does not cover are left out; a window with none is refused.
  CHECK(scan.rows.front().frames < static_cast<int>(truth.time.size()));
  CHECK_THROWS_WITH(preprocess::scan_grf_offset(mb, truth, loads, grf, o, 0.002, 0.001, 50.0, 51.0),
                    Catch::Contains(truth.file) && Catch::Contains("no kinematics frame"));
  CHECK_THROWS_WITH(preprocess::scan_grf_offset(mb, truth, loads, grf, o, 0.01, 0.0), Catch::Contains("expected a step > 0"));
}
