#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/contact/smooth_contact.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/synth/synth.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"
#include "support/support.hpp"

using namespace sprintsim;
namespace fs = std::filesystem;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

synth::SynthOptions small(const std::string& out, std::uint64_t seed) {
  synth::SynthOptions o;
  o.phase = "max-velocity";
  o.model = test::source_path("data/models/sprintsim_demo.osim");
  o.output = out;
  o.seed = seed;
  o.intervals = 6;
  o.tracking_intervals = 2;
  o.force = true;
  // Gauss–Newton in both stages: the differenced Hessian of stage 2 is slow under the sanitizers.
  o.overrides = {"solver.max_iterations=40", "solver.print_level=0", "solver.hessian=\"gauss-newton\""};
  // No COM term on this 6-interval mesh (two mesh points in the stance): with it the truth flies
  // through the stance (zero GRF after 40 or 400 iterations; measured 2026-12-18), and these
  // tests are about the files. The bundled trials are made with the defaults (5 and 3).
  o.truth_com_weight = 0.0;
  o.truth_grf_weight = 1.0;
  return o;
}

/// The model's q at one row of a kinematics table (degrees converted for rotations).
Eigen::VectorXd template_q(const model::Multibody& mb, const trial::Table& tk, Eigen::Index row) {
  Eigen::VectorXd q(mb.nq());
  for (int c = 0; c < mb.nq(); ++c) {
    const auto& co = mb.spec().coordinates[static_cast<std::size_t>(c)];
    q[c] = tk.column(co.name)[row] * (tk.in_degrees && co.motion == model::MotionType::Rotational ? M_PI / 180 : 1.0);
  }
  return q;
}

/// The template of a synth folder over the first `fraction` of the stance (docs/theory.md eq.
/// 122): the foot rolls over and slips slowly, the contact model's force on each pose, moving from
/// the pose before, is the template's GRF, and the template COP moves along the floor at a
/// constant speed.
/// slip_limit [m/s]: the fastest the foot's slowest point may slip between stance samples;
/// tilt_limit [N m]: the pelvis-tilt row of the flights' inverse dynamics, RMS.
void check_template_foot(const std::string& dir, double fraction, bool contact_cop, double slip_limit = 0.5,
                         double tilt_limit = 200.0) {
  INFO(dir);
  model::Multibody mb(model::read_osim(dir + "/truth/model.osim"));
  const auto layout = contact::read_foot_layout(dir + "/truth/contact_layout.xml");
  const auto tk = trial::read_storage(dir + "/truth/template/kinematics.mot");
  const std::string t = slurp(dir + "/truth.toml");
  const double tc = std::stod(t.substr(t.find("contact_time = ", t.find("[template]")) + 15));
  auto pose = [&](Eigen::Index row) { return template_q(mb, tk, row); };
  Eigen::Index td = 0;
  while (tk.time[td] < 0.3 - 1e-9) ++td;
  // Between consecutive stance samples some sphere hardly moves (the one the foot rolls over; it
  // slips by what the friction law needs for the template's horizontal force), or with toes the
  // ball of the foot: the rearfoot's point under the MTP joint at its forefoot spheres' height
  // and mid-line (those within 2 cm of the foremost).
  std::pair<int, Eigen::Vector3d> ball{-1, Eigen::Vector3d::Zero()};
  if (contact_cop) {
    const int calcn = mb.spec().find_body("calcn_r"), toes = mb.spec().find_body("toes_r");
    REQUIRE(calcn >= 0);
    REQUIRE(toes >= 0);
    const auto P = mb.calc_body_poses(mb.default_q());
    const Eigen::Vector3d joint = P[static_cast<std::size_t>(calcn)].inverse() * P[static_cast<std::size_t>(toes)].p;
    double x_max = -1e9;
    for (const auto& sp : layout.spheres)
      if (sp.body == "calcn_r") x_max = std::max(x_max, sp.location.x());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& sp : layout.spheres)
      if (sp.body == "calcn_r" && sp.location.x() >= x_max - 0.02) mean += sp.location, ++n;
    REQUIRE(n > 0);
    ball = {calcn, Eigen::Vector3d(joint.x(), mean.y() / n, mean.z() / n)};
  }
  const double hs = tk.time[1] - tk.time[0];
  std::vector<std::pair<double, Eigen::Vector3d>> forces, cops;  // (time, the contact model's force, its centre of pressure)
  int stance = 0;
  double slip_max = 0;
  for (Eigen::Index k = td + 1; k < tk.time.size() && tk.time[k] < 0.3 + fraction * tc; ++k, ++stance) {
    INFO("t = " << tk.time[k]);
    double slide = 1e9;
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), cop = Eigen::Vector3d::Zero();
    const auto P1 = mb.calc_body_poses(pose(k)), P0 = mb.calc_body_poses(pose(k - 1));
    for (const auto& sp : layout.spheres) {
      const auto b = static_cast<std::size_t>(mb.spec().find_body(sp.body));
      const Eigen::Vector3d p = P1[b] * sp.location, p0 = P0[b] * sp.location;
      // The sphere's velocity and its body's angular velocity by backward differences.
      const Eigen::Matrix3d D = P1[b].R * P0[b].R.transpose(), W = (D - D.transpose()) / (2 * hs);
      const auto c = contact::calc_smooth_contact_value(p, (p - p0) / hs, Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)),
                                                        layout.stiffness.value, layout.dissipation.value, layout.params);
      f += c.force;
      cop += c.force.y() * c.point;
      slide = std::min(slide, std::abs(p.x() - p0.x()));
    }
    if (ball.first >= 0) {
      const auto b = static_cast<std::size_t>(ball.first);
      slide = std::min(slide, std::abs((P1[b] * ball.second).x() - (P0[b] * ball.second).x()));
    }
    slip_max = std::max(slip_max, slide / hs);
    forces.emplace_back(tk.time[k], f);
    cops.emplace_back(tk.time[k], cop / f.y());
  }
  CHECK(slip_max < slip_limit);  // m/s (0.39 where the demo's heel slaps down after its forefoot strike)
  CHECK(stance > 10);
  const auto tg = trial::read_storage(dir + "/truth/template/grf.mot");
  const Eigen::VectorXd fy = tg.column("ground_force_r_vy"), px = tg.column("ground_force_r_px");
  std::vector<double> xs;
  for (Eigen::Index i = 0; i < fy.size(); ++i)
    if (fy[i] > 0) xs.push_back(px[i]);
  const Eigen::VectorXd fx_t = tg.column("ground_force_r_vx");
  int fx_missed = 0, fy_missed = 0;
  for (const auto& [time, f] : forces) {
    const Eigen::Index i = static_cast<Eigen::Index>(std::lround(time * 2000));
    INFO("t = " << time);
    REQUIRE(tg.time[i] == Approx(time).margin(1e-9));
    // The template kinematics are written to 10 digits. On all samples but one: late in the
    // sprinter's stance the toes' balance switches branch inside the depth bisection (4 %).
    if (std::abs(f.y() - fy[i]) > 0.01 * std::abs(fy[i]) + 1.0) ++fy_missed;
    // The horizontal force by the held sphere's slip: on all samples but the one where the demo's
    // heel slaps down after its forefoot strike (-235 N for -50 N; the slip of the held forefoot,
    // lifted then, hardly moves the heel's friction).
    if (std::abs(f.x() - fx_t[i]) > 0.02 * std::abs(fx_t[i]) + 2.0) ++fx_missed;
  }
  CHECK(fx_missed <= 1);
  CHECK(fy_missed <= 1);
  // The whole body's centre of mass moves as the template GRF, gravity and drag make it (the
  // pelvis follows the stance leg's correction), away from the kinks at touchdown and take-off;
  // before 2026-12-17 the correction broke this by up to 2 kN.
  double mass = 0;
  for (const auto& b : mb.spec().bodies) mass += b.mass;
  const double bw = mass * 9.80665, h = tk.time[1] - tk.time[0];
  const Eigen::Vector3d g(0, -9.80665, 0);
  const Eigen::VectorXd& fx = fx_t;
  int checked = 0;
  for (Eigen::Index k = 1; k + 1 < tk.time.size(); ++k) {
    const double tk_k = tk.time[k];
    if (std::abs(tk_k - 0.3) < 0.005 || std::abs(tk_k - 0.3 - tc) < 0.005) continue;
    const Eigen::Vector3d a = (mb.calc_com(pose(k + 1)) - 2 * mb.calc_com(pose(k)) + mb.calc_com(pose(k - 1))) / (h * h);
    const Eigen::Index i = static_cast<Eigen::Index>(std::lround(tk_k * 2000));
    INFO("t = " << tk_k);
    CHECK(std::abs(mass * (a - g).y() - fy[i]) < 0.02 * bw);
    CHECK(std::abs(mass * a.x() - fx[i]) < 0.06 * bw);  // drag: about 0.03 BW
    ++checked;
  }
  CHECK(checked > 50);
  // In the flights no external moment acts: the body's angular momentum about the pelvis's tilt
  // axis is conserved (the pelvis-tilt row of the inverse dynamics is small; 952 and 762 N m RMS
  // on the two test templates without the tilt offset of 2026-12-17).
  const int itilt = mb.spec().find_coordinate("pelvis_tilt");
  double tilt_sq = 0;
  int flight = 0;
  for (Eigen::Index k = 1; k + 1 < tk.time.size(); ++k) {
    const double tt = tk.time[k];
    if (!((tt > 0.3 - 0.06 && tt < 0.3 - 0.006) || (tt > 0.3 + tc + 0.006 && tt < 0.3 + tc + 0.06))) continue;
    const Eigen::VectorXd q = pose(k), qp = pose(k + 1), qm = pose(k - 1);
    const double r = mb.calc_inverse_dynamics(q, (qp - qm) / (2 * h), (qp - 2 * q + qm) / (h * h))[itilt];
    tilt_sq += r * r, ++flight;
  }
  REQUIRE(flight > 20);
  CHECK(std::sqrt(tilt_sq / flight) < tilt_limit);
  REQUIRE(xs.size() > 20);
  if (contact_cop) {
    // A foot with toes: the template's centre of pressure is the contact model's on its poses.
    const Eigen::VectorXd pz = tg.column("ground_force_r_pz");
    for (const auto& [time, c] : cops) {
      INFO("t = " << time);
      const Eigen::Index i = static_cast<Eigen::Index>(std::lround(time * 2000));
      CHECK(px[i] == Approx(c.x()).margin(1e-3));
      CHECK(pz[i] == Approx(c.z()).margin(1e-3));
    }
  } else {
    // Without toes it moves along the floor at a constant speed.
    const double step = xs[1] - xs[0];
    CHECK(step > 0);
    for (std::size_t i = 1; i < xs.size(); ++i) CHECK(xs[i] - xs[i - 1] == Approx(step).margin(1e-7));  // 10 digits written
  }
}
// The bundled sprinter's template only: one iteration of each truth stage on six intervals, the
// bundled polynomials.
synth::SynthOptions sprinter_template_options(const std::string& phase, int seed, const std::string& output) {
  synth::SynthOptions o;
  o.phase = phase;
  o.model = test::source_path("data/models/sprintsim_sprinter.osim");
  o.output = output;
  o.seed = static_cast<std::uint64_t>(seed);
  o.intervals = 6;
  o.tracking_intervals = 2;
  o.force = true;
  o.polynomials = test::source_path("data/trials/max_velocity_1/polynomials.txt");
  o.overrides = {"solver.max_iterations=1", "solver.print_level=0", "solver.hessian=\"gauss-newton\""};
  return o;
}
}  // namespace

TEST_CASE("synth: contacts are runs of loaded samples; the metrics take the first", "[unit]") {
  Eigen::VectorXd fy = Eigen::VectorXd::Zero(12);
  CHECK(synth::find_contacts(fy, 20.0).count == 0);
  CHECK(synth::find_contacts(fy, 20.0).first == -1);
  fy.segment(2, 4).setConstant(500.0);
  fy[6] = 19.9;  // below the threshold: the first contact ends at sample 5
  auto c = synth::find_contacts(fy, 20.0);
  CHECK(c.count == 1);
  CHECK(c.first == 2);
  CHECK(c.last == 5);
  fy.segment(8, 3).setConstant(20.0);  // a second contact, at the threshold
  c = synth::find_contacts(fy, 20.0);
  CHECK(c.count == 2);
  CHECK(c.first == 2);
  CHECK(c.last == 5);
  fy[0] = 30.0;  // loaded from the first sample
  c = synth::find_contacts(fy, 20.0);
  CHECK(c.count == 3);
  CHECK(c.first == 0);
  CHECK(c.last == 0);
}

TEST_CASE("synth: phases and bad options are named errors", "[unit]") {
  CHECK(synth::sprint_phase("max-velocity").contact_time == Approx(0.1));
  CHECK_THROWS_WITH(synth::sprint_phase("top-speed"),
                    Catch::Contains("unknown sprint phase 'top-speed'; expected early-acceleration, mid-acceleration or max-velocity"));
  auto o = small("synth_bad", 1);
  o.tracking_intervals = 3;
  CHECK_THROWS_WITH(synth::synth_trial(o), Catch::Contains("at least 3 times the tracking mesh"));
  o = small("synth_bad", 1);
  o.model = "no_such.osim";
  CHECK_THROWS_WITH(synth::synth_trial(o), Catch::Contains("model file no_such.osim does not exist"));
  fs::create_directories("synth_full");
  std::ofstream("synth_full/keep.txt") << "user file\n";
  o = small("synth_full", 1);
  o.force = false;
  CHECK_THROWS_WITH(synth::synth_trial(o), Catch::Contains("exists and is not empty; give --force"));
  CHECK(slurp("synth_full/keep.txt") == "user file\n");
}

TEST_CASE("synth: a trial as a lab writes it, its truth file, bit for bit from its seed", "[unit][slow]") {
  const auto a = synth::synth_trial(small("synth_a", 7));
  const auto b = synth::synth_trial(small("synth_b", 7));
  const auto c = synth::synth_trial(small("synth_c", 8));
  for (const char* f : {"sprint_kinematics.mot", "sprint_grf.mot", "sprint_grf.xml", "truth.toml", "study.toml",
                        "study_truth.toml", "study_no_drag.toml"}) {
    INFO(f);
    REQUIRE(fs::exists(fs::path("synth_a") / f));
    CHECK(slurp(std::string("synth_a/") + f) == slurp(std::string("synth_b/") + f));
  }
  CHECK(slurp("synth_a/sprint_grf.mot") != slurp("synth_c/sprint_grf.mot"));
  // The truth studies track on the truth's window (mesh points on the truth's).
  CHECK_THAT(slurp("synth_a/truth.toml"), Catch::Contains("truth_window_s = ["));
  for (const char* f : {"synth_a/study_truth.toml", "synth_a/study_no_drag.toml"}) {
    INFO(f);
    CHECK_THAT(slurp(f), Catch::Contains("\nstart = ") && Catch::Contains("\nend = "));
  }
  CHECK_THAT(slurp("synth_a/study.toml"), !Catch::Contains("\nstart = "));
  // ... which lies on the lab's 250 Hz samples, the first and the last of its kinematics.
  {
    const std::string tt = slurp("synth_a/truth.toml");
    const auto p0 = tt.find("truth_window_s = [") + 18, p1 = tt.find(", ", p0);
    const double w0 = std::stod(tt.substr(p0)), w1 = std::stod(tt.substr(p1 + 2));
    const auto k = trial::read_storage("synth_a/sprint_kinematics.mot");
    CHECK(k.time[0] == Approx(w0).margin(1e-9));
    CHECK(k.time[k.time.size() - 1] == Approx(w1).margin(1e-9));
    CHECK(std::abs(w1 * 250 - std::round(w1 * 250)) < 1e-6);
    CHECK_THAT(slurp("synth_a/truth/study.toml"), Catch::Contains("\nstart = ") && Catch::Contains("\nend = "));
  }
  // The truth study carries the truth weights of the options.
  CHECK_THAT(slurp("synth_a/truth/study.toml"), Catch::Contains("\n[weights]\n") && Catch::Contains("\ngrf = 1\ncom = 0\n") &&
                                                    Catch::Contains("\njoint_moments = 0\n"));
  // Rates of the lab: kinematics 250 Hz in degrees, GRF 2000 Hz, zero below the 20 N threshold.
  const auto kin = trial::read_storage("synth_a/sprint_kinematics.mot");
  CHECK(kin.in_degrees);
  CHECK(kin.time[1] - kin.time[0] == Approx(1.0 / 250));
  const auto loads = trial::read_external_loads("synth_a/sprint_grf.xml");
  const auto grf = trial::read_storage(loads.datafile);
  CHECK(grf.time[1] - grf.time[0] == Approx(1.0 / 2000));
  const Eigen::VectorXd fy = grf.column("ground_force_r_vy");
  int zero = 0, loaded = 0;
  for (Eigen::Index i = 0; i < fy.size(); ++i) {
    CHECK((fy[i] == 0.0 || fy[i] >= 20.0));
    (fy[i] == 0.0 ? zero : loaded) += 1;
  }
  CHECK(zero > 0);
  CHECK(loaded > 0);
  // The truth file lists every effect of DESIGN.md with its value, none on the tracking default.
  const std::string t = slurp("synth_a/truth.toml");
  for (const char* k : {"[effects.drag]", "drag_coefficient = 0.84", "wind = 0.4", "[effects.mtp_spring]", "stiffness = 58",
                        "[effects.contact]", "stiffness = 2500000", "dissipation = 0.62", "friction_smoothing = 0.05", "[effects.segment_mass]",
                        "torso_mass_scale = 1.03", "[effects.muscle_strength]", "strength_scale = 2.5",
                        "[effects.grf_time_offset]", "seconds = 0.004", "[effects.grf_cutoff]", "lab_lowpass_hz = 120",
                        "seed = 7", "[metrics]", "peak_vertical_bw"}) {
    INFO(k);
    CHECK(t.find(k) != std::string::npos);
  }
  // The --set overrides of the truth solve are recorded (they win over the effect values).
  CHECK_THAT(t, Catch::Contains("truth_study_overrides = [\"solver.max_iterations=40\", \"solver.print_level=0\", "
                                "\"solver.hessian=\\\"gauss-newton\\\"\"]"));
  CHECK(a.contact_time > 0);
  CHECK(a.contacts >= 1);
  CHECK(std::stoi(t.substr(t.find("contacts = ", t.find("[metrics]")) + 11)) == a.contacts);
  if (a.contacts != 1) CHECK_THAT(a.in_range_failures.front(), Catch::Contains("contacts (runs of samples loaded to 20 N), one expected"));
  // The flight time is measured on the truth (its COM's ballistic flight from take-off back to
  // its touchdown height), not copied from the template.
  {
    auto value_after = [&](const std::string& section, const std::string& key) {
      return std::stod(t.substr(t.find(key + " = ", t.find(section)) + key.size() + 3));
    };
    const double measured = value_after("[metrics]", "flight_time"), templ = value_after("[template]", "flight_time");
    CHECK(measured == Approx(a.flight_time));
    CHECK(measured >= 0);  // this 40-iteration truth is far from converged: no physical range here
    CHECK(measured != Approx(templ).epsilon(1e-6));
    // The COM's vertical rates at touchdown and take-off behind it are listed too.
    CHECK(value_after("[metrics]", "com_vertical_rate_touchdown") == Approx(a.com_rate_touchdown));
    CHECK(value_after("[metrics]", "com_vertical_rate_takeoff") == Approx(a.com_rate_takeoff));
    CHECK(a.com_rate_takeoff != 0.0);
  }
  CHECK(a.speed == Approx(b.speed));
  CHECK(c.speed != Approx(a.speed).epsilon(1e-9));
  // The template's stance foot rolls over and slips only as its friction needs (checked over the
  // stance's first 80 %: the demo leg, without toes to roll over, cannot reach its place at the
  // end); its centre of pressure moves along the floor at a constant speed.
  check_template_foot("synth_a", 0.8, false);
  // The truth model differs from the base model by the torso's mass.
  CHECK(slurp("synth_a/truth/model.osim") != slurp(test::source_path("data/models/sprintsim_demo.osim")));
}

TEST_CASE("synth: the acceleration templates' stance leg reaches the ball of the foot late in the stance", "[unit][slow]") {
  // Before the acceleration postures of 2026-12-18 the leg could not reach the ball over the last
  // 64.4 ms of the early-acceleration stance (seed 4, 37 %) and 36.6 ms of the mid-acceleration
  // one (seed 3, 27 %); now it reaches it to the end of the early stance and to the last 14.0 ms
  // (11 %) of the mid one (docs/synthetic.md §1, stance geometry). Checked to 85 and 90 % of the
  // stance; measured 2026-12-18: the slowest point's slip at most 0.39 m/s (mid) and 0.50 m/s
  // (early: the slip bisection can find the friction law's fast branch, μ_d + μ_v v, where the
  // template's horizontal force is half its vertical), the flights' pelvis-tilt row 44 and 256 N m
  // RMS (the early template keeps six of the eight rounds of the tilt offset).
  struct Case {
    std::string phase;
    int seed;
    double fraction, slip_limit, tilt_limit;
  };
  for (const Case& c : {Case{"mid-acceleration", 3, 0.85, 0.5, 200.0}, Case{"early-acceleration", 4, 0.9, 0.55, 300.0}}) {
    const auto o = sprinter_template_options(c.phase, c.seed, "synth_" + c.phase);
    synth::synth_trial(o);
    check_template_foot(o.output, c.fraction, true, c.slip_limit, c.tilt_limit);
  }
}

TEST_CASE("synth: the bundled sprinter's template foot pivots on its ball, its contact force the template's, its joint moments a sprinter's", "[unit][slow]") {
  // The template only: one iteration of each truth stage, six intervals, the bundled polynomials.
  const auto o = sprinter_template_options("max-velocity", 1, "synth_sprinter");
  synth::synth_trial(o);
  check_template_foot("synth_sprinter", 0.9, true);
  // Every coordinate moves over the stance: the tracking problem takes a coordinate the data hold
  // constant for one locked in IK and leaves it free (a constant trunk let the truth swing it by 1 rad).
  model::Multibody mb(model::read_osim("synth_sprinter/truth/model.osim"));
  const auto tk = trial::read_storage("synth_sprinter/truth/template/kinematics.mot");
  const std::string t = slurp("synth_sprinter/truth.toml");
  const double tc = std::stod(t.substr(t.find("contact_time = ", t.find("[template]")) + 15));
  for (const auto& co : mb.spec().coordinates) {
    const Eigen::VectorXd x = tk.column(co.name);
    double lo = 1e9, hi = -1e9;
    for (Eigen::Index k = 0; k < x.size(); ++k)
      if (tk.time[k] >= 0.3 && tk.time[k] <= 0.3 + tc) lo = std::min(lo, x[k]), hi = std::max(hi, x[k]);
    INFO(co.name);
    CHECK(hi - lo > (co.motion == model::MotionType::Rotational ? 0.2 : 1e-3));  // degrees, metres
  }
  CHECK(slurp("synth_sprinter/truth/stage1/truth_rmsd.csv").find("null") == std::string::npos);
  // The template's inverse dynamics (its GRF on the rearfoot at its centre of pressure) asks for
  // stance-leg moments a sprinter's give (docs/synthetic.md §1): plantarflexion peaking at 200–400
  // N m, knee and hip below 500 and 1000 N m — from 6 ms after touchdown to 15 ms before take-off
  // (the stance correction starts with a kink; the foot lets go at the end). Before 2026-12-18
  // the template stood on its toes with the MTP keyframed: ankle -145 N m, hip up to -5 kN m.
  {
    const auto tg = trial::read_storage("synth_sprinter/truth/template/grf.mot");
    const int calcn = mb.spec().find_body("calcn_r");
    const int hip = mb.spec().find_coordinate("hip_flexion_r"), knee = mb.spec().find_coordinate("knee_angle_r"),
              ankle = mb.spec().find_coordinate("ankle_angle_r");
    auto pose = [&](Eigen::Index row) { return template_q(mb, tk, row); };
    const double h = tk.time[1] - tk.time[0];
    double ankle_min = 0, knee_max = 0, hip_max = 0;
    int n = 0;
    for (Eigen::Index k = 1; k + 1 < tk.time.size(); ++k) {
      if (tk.time[k] < 0.3 + 0.006 || tk.time[k] > 0.3 + tc - 0.015) continue;
      const Eigen::Index i = static_cast<Eigen::Index>(std::lround(tk.time[k] * 2000));
      REQUIRE(tg.time[i] == Approx(tk.time[k]).margin(1e-9));
      const Eigen::Vector3d f(tg.column("ground_force_r_vx")[i], tg.column("ground_force_r_vy")[i], tg.column("ground_force_r_vz")[i]),
          p(tg.column("ground_force_r_px")[i], 0.0, tg.column("ground_force_r_pz")[i]);
      const Eigen::VectorXd q = pose(k), qp = pose(k + 1), qm = pose(k - 1);
      const Eigen::VectorXd tau =
          mb.calc_inverse_dynamics(q, (qp - qm) / (2 * h), (qp - 2 * q + qm) / (h * h), {{calcn, p, f, Eigen::Vector3d::Zero()}});
      ankle_min = std::min(ankle_min, tau[ankle]);
      knee_max = std::max(knee_max, std::abs(tau[knee]));
      hip_max = std::max(hip_max, std::abs(tau[hip]));
      ++n;
    }
    CHECK(n > 30);
    CHECK(ankle_min < -200.0);
    CHECK(ankle_min > -400.0);
    CHECK(knee_max < 500.0);
    CHECK(hip_max < 1000.0);
  }
}
