// The files a synthetic trial writes (docs/synthetic.md §4): kinematics (.mot, degrees) and GRF
// (.mot with OpenSim names + ExternalLoads .xml), the study files that track the trial, and the
// truth file with every effect and its value.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "sprintsim/trial/storage.hpp"
#include "synth_internal.hpp"

namespace fs = std::filesystem;

namespace sprintsim::synth {

std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(10) << v;
  return o.str();
}

std::string toml_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += (c == '\\' || c == '"') ? std::string("\\") + c : std::string(1, c);
  return o + "\"";
}

void write_grf(const std::string& mot, const std::string& xml, const Eigen::VectorXd& t, const Eigen::MatrixXd& g,
               const std::string& title) {
  trial::Table tb;
  tb.name = title;
  tb.labels = {"ground_force_r_vx", "ground_force_r_vy", "ground_force_r_vz", "ground_force_r_px",
               "ground_force_r_py", "ground_force_r_pz", "ground_torque_r_x", "ground_torque_r_y",
               "ground_torque_r_z"};
  tb.time = t;
  tb.data = g;
  trial::write_storage(mot, tb);
  trial::write_file_atomic(
      xml, "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n  <ExternalLoads>\n"
           "    <objects>\n      <ExternalForce name=\"RightGRF\">\n        <applied_to_body>calcn_r</applied_to_body>\n"
           "        <force_expressed_in_body>ground</force_expressed_in_body>\n"
           "        <point_expressed_in_body>ground</point_expressed_in_body>\n"
           "        <force_identifier>ground_force_r_v</force_identifier>\n"
           "        <point_identifier>ground_force_r_p</point_identifier>\n"
           "        <torque_identifier>ground_torque_r_</torque_identifier>\n      </ExternalForce>\n"
           "    </objects>\n    <datafile>" +
               fs::path(mot).filename().string() + "</datafile>\n  </ExternalLoads>\n</OpenSimDocument>\n");
}

void write_kinematics(const std::string& path, const model::ModelSpec& spec, const Eigen::VectorXd& t,
                      const Eigen::MatrixXd& q, const std::string& title) {
  trial::Table tb;
  tb.name = title;
  tb.labels = spec.coordinate_names();
  tb.time = t;
  tb.data = q;
  tb.in_degrees = true;
  for (size_t c = 0; c < spec.coordinates.size(); ++c)
    if (spec.coordinates[c].motion == model::MotionType::Rotational) tb.data.col(static_cast<Eigen::Index>(c)) /= kDeg;
  trial::write_storage(path, tb);
}

namespace {

/// The text of a study file that tracks the trial: with the truth model (every effect at its
/// truth value, drag as given) or with the bundled model as a user would.
std::string study_text(const SynthOptions& o, const TrialFacts& facts, const std::string& file, const std::string& title,
                       bool truth, bool drag) {
  const std::string name = "sprint";
  const fs::path out = facts.folder;
  const int frames = static_cast<int>(std::lround(0.75 * facts.margin * kGrfRate));
  std::ostringstream s;
  s << "# " << title << "\n#   track_sprint track " << fs::path(file).filename().string() << " --output RUN\n[model]\nfile = "
    << toml_string(truth ? "truth/model.osim" : fs::relative(fs::absolute(facts.base_model), out).string()) << "\n";
  if (!facts.polynomials.empty()) s << "polynomials = \"polynomials.txt\"\n";
  if (!o.muscles) s << "muscles = false\n";
  s << "strength_scale = " << (truth ? num(o.strength_scale) : std::string("2.0")) << "\nheight = 1.79\n\n[contact]\n";
  if (truth) s << "layout = \"truth/contact_layout.xml\"\ncalibrate = []\n";
  // A trial made from an effects file differs from its study by the file's effects only: the
  // friction law's smoothing is the truth's too.
  if (!o.effects_file.empty()) s << "friction_smoothing = " << num(o.friction_smoothing) << "\n";
  s << "transition_velocity = " << num(o.transition_velocity) << "\n\n[effects.drag]\nenabled = " << (drag ? "true" : "false")
    << "\n";
  if (drag) s << "wind = " << num(o.wind) << "\ndrag_coefficient = " << num(o.drag_coefficient) << "\n";
  s << "\n[effects.mtp_spring]\nenabled = true\nstiffness = " << (truth ? num(o.mtp_stiffness) : std::string("65.0"))
    << "\n\n[[trial]]\nname = \"" << name << "\"\nkinematics = \"" << name << "_kinematics.mot\"\nloads = \"" << name
    << "_grf.xml\"\nintervals = " << o.tracking_intervals << "\nsearch_frames = " << frames << "\n";
  if (truth)  // nothing withheld: the record's delay is known, and the lab's low-pass is its only filter;
              // the truth's window, so that the mesh points fall on the truth's (every k-th for a coarser mesh)
    s << "grf_time_offset = " << num(o.grf_time_offset) << "\ngrf_cutoff = 0\nstart = " << num(facts.w0)
      << "\nend = " << num(facts.w1) << "\n";
  if (o.muscles) s << "emg = [\"" << name << "_emg.csv\"]\nemg_muscles = " << facts.emg_muscles << "\n";
  s << "\n[solver]\nmax_iterations = 3000\n";
  return s.str();
}

}  // namespace

void write_study_files(const SynthOptions& o, const TrialFacts& facts, SynthResult& res) {
  const fs::path out = facts.folder;
  auto study = [&](const std::string& file, const std::string& title, bool truth, bool drag) {
    trial::write_file_atomic((out / file).string(), study_text(o, facts, file, title, truth, drag));
    res.files.push_back((out / file).string());
  };
  study("study.toml", "Tracking the synthetic sprint with the bundled model, contact calibrated (what a user would do).", false, false);
  study("study_truth.toml", "Tracking with the truth model, nothing withheld (every effect at its truth value).", true, o.drag);
  study("study_no_drag.toml", "Tracking with the truth model, drag withheld.", true, false);
}

void write_truth_file(const SynthOptions& o, const SprintPhase& ph, const StepTiming& T,
                      const contact::FootLayout& layout, const TrialFacts& facts, SynthResult& res) {
  const fs::path out = facts.folder;
  std::ostringstream t;
  t << std::setprecision(10);
  t << "# Truth of a synthetic sprint trial (track_sprint synth). Every effect of the truth model and its value.\n"
    << "phase = \"" << ph.name << "\"\nseed = " << o.seed << "\nconverged = " << (res.converged ? "true" : "false")
    << "\nstatus = \"" << res.status << "\"\ntruth_mesh_intervals = " << o.intervals << "\ntruth_window_s = [" << num(facts.w0)
    << ", " << num(facts.w1) << "]\nmodel = \"truth/model.osim\"\n"
    << "base_model = " << toml_string(fs::relative(fs::absolute(facts.base_model), out).string())
    << "\nbody_mass_kg = " << facts.mass;
  if (!o.effects_file.empty())  // the effects the file names differ from study.toml's model; the others equal it
    t << "\neffects_file = " << toml_string(fs::absolute(o.effects_file).string());
  if (!o.overrides.empty()) {  // --set on the truth solve: they win over the effect values listed below
    t << "\ntruth_study_overrides = [";
    for (std::size_t i = 0; i < o.overrides.size(); ++i) t << (i ? ", " : "") << toml_string(o.overrides[i]);
    t << "]  # --set on the truth solve; they win over the values below";
  }
  t << "\n\n[template]\nspeed = " << ph.speed << "\ncontact_time = " << T.tc << "\nflight_time = " << T.tf
    << "\nacceleration = " << ph.acceleration << "\nbraking_bw = " << ph.braking_bw << "\ntrunk_lean_deg = " << ph.trunk_lean_deg
    << "\ntouchdown_time = " << kTouchdown << "\n\n[effects.drag]\nenabled = " << (o.drag ? "true" : "false")
    << "\ndrag_coefficient = " << o.drag_coefficient << "\nwind = " << o.wind << "\nfrontal_area_m2 = " << facts.area
    << "\n\n[effects.mtp_spring]\nstiffness = " << o.mtp_stiffness << "\n\n[effects.contact]\nlayout = \"truth/contact_layout.xml\"\n"
    << "stiffness = " << layout.stiffness.value << "\ndissipation = " << layout.dissipation.value
    << "\ntransition_velocity = " << o.transition_velocity << "\nfriction_smoothing = " << o.friction_smoothing << "\n";
  for (const auto& s : layout.spheres)
    t << s.name << " = [" << s.location.x() << ", " << s.location.y() << ", " << s.location.z() << "]  # in " << s.body << "\n";
  t << "\n[effects.segment_mass]\ntorso_mass_scale = " << o.torso_mass_scale << "\ntorso_com_shift_m = " << o.torso_com_shift
    << "\n\n[effects.muscle_strength]\nstrength_scale = " << o.strength_scale << "\n\n[effects.grf_time_offset]\nseconds = "
    << o.grf_time_offset << "  # the GRF record lags the kinematics\n\n[effects.grf_cutoff]\nlab_lowpass_hz = " << o.lab_grf_cutoff
    << "\n\n[lab]\nkinematics_rate_hz = " << kMocapRate << "\ngrf_rate_hz = " << kGrfRate << "\nnoise_angle_deg = "
    << o.noise_angle_deg << "\nnoise_translation_m = " << o.noise_translation << "\nnoise_force_n = " << o.noise_force
    << "\nforce_threshold_n = 20\nemg = \"activation x white noise x gain (0.8-1.2 mV), 1 % baseline noise\"\n\n[metrics]\n"
    << "speed = " << res.speed << "\ncontacts = " << res.contacts << "\ncontact_time = " << res.contact_time
    << "\nflight_time = " << res.flight_time << "\nstep_length = " << res.step_length
    << "\ncom_vertical_rate_touchdown = " << res.com_rate_touchdown << "\ncom_vertical_rate_takeoff = " << res.com_rate_takeoff
    << "  # m/s; the template's " << -kG * T.tf / 2 << " and " << kG * T.tf / 2 << "\npeak_vertical_bw = " << res.peak_vertical_bw
    << "\npeak_braking_bw = " << res.peak_braking_bw << "\npeak_propulsive_bw = " << res.peak_propulsive_bw
    << "\nin_published_ranges = " << (res.in_range_failures.empty() ? "true" : "false") << "\n";
  trial::write_file_atomic((out / "truth.toml").string(), t.str());
  res.files.push_back((out / "truth.toml").string());
}

}  // namespace sprintsim::synth
