// track_sprint: parses arguments, calls the library, maps the outcome to an
// exit code. Exit codes: 0 success; 1 a computation did not succeed (e.g. IK
// frames not converged; results are still written); 2 bad input or usage.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/model_info.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/synth/demo_trial.hpp"
#include "sprintsim/preprocess/id_tool.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "sprintsim/analysis/solution_file.hpp"
#include "sprintsim/analysis/solver_diagnostics.hpp"
#include "sprintsim/study/study.hpp"
#include "sprintsim/synth/synth.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

using namespace sprintsim;

namespace {

const char* kUsage = R"(track_sprint — muscle-driven sprint tracking (sprintsim 0.1.0)

usage: track_sprint COMMAND [options]

commands:
  model-info MODEL.osim [--json]
      Coordinates with ranges, bodies, total mass, muscles, markers, warnings.
  ik --model MODEL.osim --markers MARKERS.trc --output IK.mot
     [--lock NAME=DEGREES]... [--weights FILE] [--marker-errors ERRORS.sto]
     [--start T] [--end T] [--json]
      Inverse kinematics, frame by frame (weighted least squares of marker
      errors). --lock fixes a coordinate (degrees; metres for translations).
      --weights: 'MARKER WEIGHT' lines, or an OpenSim IK task set .xml.
  id --model MODEL.osim --kinematics IK.mot --loads EXTERNAL_LOADS.xml
     --cutoff HZ --output ID.sto [--scan-grf-offset MAX[:STEP] [--start T --end T]]
     [--json]
      Inverse dynamics; the kinematics are low-pass filtered at HZ and
      differentiated as OpenSim's ID tool does (--cutoff -1: no filter).
      --scan-grf-offset also delays the GRF by -MAX..MAX s (step 1 ms) and
      prints the pelvis residual RMS for each offset (over --start..--end):
      the offset with the smallest force residual estimates the GRF record's
      lag behind the kinematics (trial.grf_time_offset).
  trial-info --loads EXTERNAL_LOADS.xml [--kinematics IK.mot] [--foot r|l]
     [--threshold N] [--search-frames K] [--json]
      Touchdown and take-off of every stance of each foot (vertical GRF
      threshold, default 20 N), the analysis window of the chosen foot's first
      stance that fits the data (K = 50 GRF frames before and after, snapped to
      the kinematics samples), sample counts and per-channel ranges.
  fit-polynomials --model MODEL.osim --output POLYNOMIALS.txt [--report REPORT.txt]
     [--samples N] [--validation-samples N] [--max-order K] [--seed S]
     [--strength-scale S] [--pose NAME=DEGREES]...
      Fits an MTU length polynomial (moment arms = −∂L/∂q) to the exact path
      geometry of every muscle, the order per MTU the lowest meeting 0.5 mm
      RMS on lengths and moment arms; prints the fit report, then each
      coordinate's maximal isometric moment capacity (full activation,
      Fmax × S, default S = 2) at the pose given by --pose (others zero).
  track STUDY.toml [--output DIR] [--force] [--set KEY=VALUE]... [--no-report]
      The paper's muscle-driven tracking of one trial (contact parameters
      calibrated as contact.calibrate says). Writes the run folder: simulated
      and experimental kinematics (.mot, degrees), GRF (.mot), joint moments,
      activations, tendon forces, actuators (.sto), RMSD tables (CSV and
      summary.json), parameters.toml, contact_layout.xml, solver logs.
      Progress: on a terminal the current iteration is shown in place (one
      line kept every 10 iterations), otherwise a line every 10; then the
      summary table and the report (--no-report skips it). --set overrides a study key
      (TOML value), e.g. --set solver.max_iterations=50 --set trial.0.intervals=20.
  calibrate STUDY.toml [--output DIR] [--force] [--set KEY=VALUE]...
      Several trials at once with one shared set of contact parameters.
  validate STUDY.toml --parameters RUN/parameters.toml [--output DIR] [--force]
      Tracking with every parameter fixed at the calibration's values.
  report RUN [--output DIR]
      The run folder's report (default RUN/report/report.md): Markdown with PNG
      figures of experimental versus simulated coordinates, GRF and joint
      moments (stance shaded), EMG envelopes versus activations, the contact
      sphere layout, and the RMSD tables. Runs the Python module
      sprintsim.report ($SPRINTSIM_PYTHON, else the build's interpreter);
      track, calibrate and validate write it at the end unless --no-report.
  check-derivatives STUDY.toml [--output DIR] [--set KEY=VALUE]... [--entries]
     [--directions K]
      Checks the whole NLP's gradient, Jacobian and Hessian at the initial
      guess against central differences (multipliers seeded in [-1, 1]), on
      the scaled problem the solver sees: entry by entry with --entries (small
      meshes, e.g. --set trial.0.intervals=2), else along K random directions
      (default 3). Exit 0 when the gradient and Jacobian agree within 1e-5
      and the Hessian within 1e-3 (relative), 1 otherwise.
  study-keys [--markdown]
      Every study-file key with its default (docs/study.md).
  synth --phase PHASE --output DIR [--seed N] [--model MODEL.osim]
        [--polynomials FILE] [--intervals N] [--tracking-intervals N] [--force] [--set KEY=VALUE]...
      A synthetic sprint trial with known effects (docs/synthetic.md): PHASE is
      early-acceleration, mid-acceleration or max-velocity; a template of that
      phase is tracked by a truth model (effects at stated values, N = 30 truth
      mesh intervals) and measured as a lab would. Writes sprint_kinematics.mot,
      sprint_grf.mot + .xml, sprint_emg.csv, truth.toml (every effect and its
      value), study files that track it, and truth/ (the truth solve). The model
      defaults to the bundled data/models/sprintsim_sprinter.osim. Exit 1 when
      the truth solve did not converge (files written, truth.toml says so).
  demo [--output DIR] [--model MODEL.osim] [--force]
      The quick-start job on the bundled model: model summary, a synthetic
      trial made here, IK on its markers and ID with its GRF.

options common to all: --help, --version
exit codes: 0 success, 1 computed but not converged (results written and
marked NOT CONVERGED, summary.json "converged": false), 2 bad input or usage
(one message naming the file, line or key), 3 internal error.
)";

struct Args {
  std::string command;
  std::vector<std::string> positional;
  std::multimap<std::string, std::string> options;
  std::vector<std::string> flags;

  bool flag(const std::string& f) const {
    for (const auto& x : flags)
      if (x == f) return true;
    return false;
  }
  std::string get(const std::string& k, const std::string& fallback = "") const {
    auto it = options.find(k);
    return it == options.end() ? fallback : it->second;
  }
  bool has(const std::string& k) const { return options.count(k) > 0; }
  std::string need(const std::string& k) const {
    auto it = options.find(k);
    if (it == options.end()) throw InputError(command + ": option --" + k + " is required (see track_sprint --help)");
    return it->second;
  }
};

Args parse(int argc, char** argv, const std::map<std::string, std::vector<std::string>>& valid) {
  Args a;
  if (argc < 2) throw InputError("no command given (try track_sprint --help)");
  a.command = argv[1];
  auto it = valid.find(a.command);
  if (it == valid.end()) {
    std::vector<std::string> names;
    for (const auto& [k, v] : valid) names.push_back(k);
    const auto hint = text::nearest(a.command, names);
    throw InputError("unknown command '" + a.command + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
                     "; expected one of model-info, ik, id, trial-info, fit-polynomials, track, calibrate, validate, report, check-derivatives, study-keys, synth, demo");
  }
  const auto& keys = it->second;
  static const std::vector<std::string> bool_flags{"json", "force", "entries", "markdown", "no-report"};
  if (a.command == "track" || a.command == "calibrate" || a.command == "validate") {
    if (argc < 3 || std::string(argv[2]).rfind("--", 0) == 0)
      throw InputError(a.command + ": the study file is required: track_sprint " + a.command + " STUDY.toml");
  }
  for (int i = 2; i < argc; ++i) {
    std::string s = argv[i];
    if (text::starts_with(s, "--")) {
      std::string k = s.substr(2), v;
      const auto eq = k.find('=');
      bool has_value = false;
      if (eq != std::string::npos && k.rfind("lock", 0) != 0 && k.rfind("pose", 0) != 0) {
        v = k.substr(eq + 1);
        k = k.substr(0, eq);
        has_value = true;
      }
      bool known = false;
      for (const auto& kk : keys) known |= kk == k;
      if (!known) {
        const auto hint = text::nearest(k, keys);
        throw InputError(a.command + ": unknown option --" + k + (hint.empty() ? "" : " (did you mean --" + hint + "?)"));
      }
      bool is_flag = false;
      for (const auto& f : bool_flags) is_flag |= f == k;
      if (is_flag) {
        a.flags.push_back(k);
        continue;
      }
      if (!has_value) {
        if (i + 1 >= argc) throw InputError(a.command + ": option --" + k + " needs a value");
        v = argv[++i];
      }
      a.options.emplace(k, v);
    } else {
      a.positional.push_back(s);
    }
  }
  return a;
}

bool exists(const std::string& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0;
}

void check_output(const std::string& out, const std::vector<std::string>& inputs) {
  for (const auto& in : inputs)
    if (!in.empty() && in == out) throw InputError(out + ": output would overwrite an input file; choose another --output");
}

std::string exe_dir(const char* argv0) {
  std::string p = argv0;
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n > 0) p.assign(buf, static_cast<size_t>(n));
  const auto s = p.find_last_of('/');
  return s == std::string::npos ? "." : p.substr(0, s);
}

std::string find_bundled_model(const char* argv0) {
  const std::string d = exe_dir(argv0);
  for (const std::string& c : {d + "/../data/models/sprintsim_demo.osim", d + "/../../data/models/sprintsim_demo.osim",
                              d + "/../share/sprintsim/models/sprintsim_demo.osim", std::string("data/models/sprintsim_demo.osim")})
    if (exists(c)) return c;
  throw InputError("the bundled model data/models/sprintsim_demo.osim was not found; pass --model");
}

std::string find_bundled_sprinter(const char* argv0) {
  const std::string d = exe_dir(argv0), f = "sprintsim_sprinter.osim";
  for (const std::string& c : {d + "/../data/models/" + f, d + "/../../data/models/" + f, d + "/../share/sprintsim/models/" + f,
                              "data/models/" + f})
    if (exists(c)) return c;
  throw InputError("the bundled model data/models/" + f + " was not found; pass --model");
}

int cmd_synth(const Args& a, const char* argv0) {
  if (!a.positional.empty()) throw InputError("synth: unexpected argument '" + a.positional[0] + "' (options only)");
  synth::SynthOptions o;
  o.phase = a.need("phase");
  synth::sprint_phase(o.phase);  // a bad phase fails before anything is written
  o.output = a.need("output");
  o.model = a.options.count("model") ? a.get("model") : find_bundled_sprinter(argv0);
  o.polynomials = a.get("polynomials");
  o.force = a.flag("force");
  if (a.options.count("seed")) {
    const double s = text::parse_double(a.get("seed"), "--seed", "value");
    if (s < 0 || s != std::floor(s)) throw InputError("synth: --seed must be a non-negative integer, found " + a.get("seed"));
    o.seed = static_cast<std::uint64_t>(s);
  }
  auto integer = [&](const char* k, int& v) {
    if (!a.options.count(k)) return;
    const double x = text::parse_double(a.get(k), std::string("--") + k, "value");
    if (x < 1 || x != std::floor(x)) throw InputError(std::string("synth: --") + k + " must be a positive integer, found " + a.get(k));
    v = static_cast<int>(x);
  };
  integer("intervals", o.intervals);
  integer("tracking-intervals", o.tracking_intervals);
  for (auto [it, end] = a.options.equal_range("set"); it != end; ++it) o.overrides.push_back(it->second);
  const auto r = synth::synth_trial(o, &std::cerr);
  std::cout << "synthetic " << o.phase << " trial in " << r.folder << (r.converged ? "" : "  (truth solve NOT CONVERGED: " + r.status + ")")
            << "\n  speed " << r.speed << " m/s, contact " << r.contact_time << " s, flight " << r.flight_time
            << " s, step " << r.step_length << " m\n  COM vertical rate at touchdown " << r.com_rate_touchdown << " m/s, at take-off "
            << r.com_rate_takeoff << " m/s\n  peak vertical GRF " << r.peak_vertical_bw << " BW, braking "
            << r.peak_braking_bw << " BW, propulsive " << r.peak_propulsive_bw << " BW\n";
  for (const auto& f : r.in_range_failures) std::cout << "  outside the published range: " << f << "\n";
  for (const auto& f : r.files) std::cout << "  wrote " << f << "\n";
  return r.converged ? 0 : 1;
}

int cmd_model_info(const Args& a) {
  if (a.positional.size() != 1) throw InputError("model-info: expected one MODEL.osim argument");
  const auto spec = model::read_osim(a.positional[0]);
  if (a.flag("json")) std::cout << model::model_summary_json(spec) << "\n";
  else std::cout << model::model_summary_text(spec);
  return 0;
}

int cmd_ik(const Args& a) {
  const std::string model_path = a.need("model"), trc = a.need("markers"), out = a.need("output");
  check_output(out, {model_path, trc});
  model::Multibody mb(model::read_osim(model_path));
  const auto data = trial::read_trc(trc);
  preprocess::IkToolOptions o;
  for (auto [it, end] = a.options.equal_range("lock"); it != end; ++it) {
    const auto eq = it->second.find('=');
    if (eq == std::string::npos) throw InputError("ik: --lock " + it->second + ": expected NAME=DEGREES");
    const std::string name = it->second.substr(0, eq);
    const double v = text::parse_double(it->second.substr(eq + 1), "--lock " + it->second, "value");
    const int c = mb.spec().find_coordinate(name);
    if (c < 0) {
      const auto hint = text::nearest(name, mb.spec().coordinate_names());
      throw InputError("ik: --lock names coordinate '" + name + "', which " + model_path + " does not have" +
                       (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    o.locks[name] = mb.spec().coordinates[c].motion == model::MotionType::Translational ? v : v * M_PI / 180.0;
  }
  if (a.options.count("weights")) o.weights = preprocess::read_marker_weights(a.get("weights"), &o.weights_exclusive);
  if (a.options.count("start")) o.start_time = text::parse_double(a.get("start"), "--start", "time");
  if (a.options.count("end")) o.end_time = text::parse_double(a.get("end"), "--end", "time");
  std::cerr << "ik: " << data.frames.size() << " frames, " << mb.nq() << " coordinates\n";
  auto res = preprocess::run_inverse_kinematics(mb, data, o);
  if (res.frames_not_converged) res.motion.name = "Coordinates (NOT CONVERGED in " + std::to_string(res.frames_not_converged) + " frames)";
  trial::write_storage(out, res.motion);
  const std::string err_path = a.get("marker-errors");
  if (!err_path.empty()) trial::write_storage(err_path, res.marker_errors);
  const double mean_rms = res.marker_errors.data.col(1).mean(), max_err = res.marker_errors.data.col(2).maxCoeff();
  if (a.flag("json")) {
    std::cout << "{\"output\":" << model::json_escape(out) << ",\"frames\":" << res.motion.time.size()
              << ",\"markers_used\":" << res.markers_used.size() << ",\"marker_error_rms_mean\":" << mean_rms
              << ",\"marker_error_max\":" << max_err << ",\"frames_not_converged\":" << res.frames_not_converged
              << "}\n";
  } else {
    std::printf("ik: %d frames, %zu markers, marker RMS error mean %.1f mm, max %.1f mm -> %s\n",
                static_cast<int>(res.motion.time.size()), res.markers_used.size(), 1000 * mean_rms, 1000 * max_err,
                out.c_str());
  }
  if (res.frames_not_converged)
    std::cerr << "ik: " << res.frames_not_converged << " of " << res.motion.time.size()
              << " frames did not converge (still moving after the solver's iteration limit); their poses are the "
                 "last iterate and the motion file's name says NOT CONVERGED\n";
  return res.frames_not_converged ? 1 : 0;
}

int cmd_id(const Args& a) {
  const std::string model_path = a.need("model"), kin = a.need("kinematics"), out = a.need("output");
  const std::string loads_path = a.get("loads");
  check_output(out, {model_path, kin, loads_path});
  preprocess::IdToolOptions o;
  o.cutoff_hz = text::parse_double(a.need("cutoff"), "--cutoff", "cut-off frequency [Hz]");
  model::Multibody mb(model::read_osim(model_path));
  const auto k = trial::read_storage(kin);
  trial::ExternalLoadsSpec loads;
  trial::Table grf;
  if (!loads_path.empty()) {
    loads = trial::read_external_loads(loads_path);
    if (loads.datafile.empty()) throw InputError(loads_path + ": <datafile> is empty, expected the GRF .mot");
    grf = trial::read_storage(loads.datafile);
  }
  const auto tau = preprocess::run_inverse_dynamics(mb, k, loads_path.empty() ? nullptr : &loads,
                                               loads_path.empty() ? nullptr : &grf, o);
  trial::write_storage(out, tau);
  preprocess::GrfOffsetScan scan;
  if (a.has("scan-grf-offset")) {
    if (loads_path.empty()) throw InputError("id --scan-grf-offset: needs --loads (the GRF to shift)");
    const std::string v = a.get("scan-grf-offset");
    const auto colon = v.find(':');
    const double mx = text::parse_double(v.substr(0, colon), "--scan-grf-offset", "largest offset [s] (MAX or MAX:STEP)");
    const double st = colon == std::string::npos
                          ? 0.001
                          : text::parse_double(v.substr(colon + 1), "--scan-grf-offset", "step [s] (MAX:STEP)");
    const double t0 = a.has("start") ? text::parse_double(a.get("start"), "--start", "time [s]") : 0.0;
    const double t1 = a.has("end") ? text::parse_double(a.get("end"), "--end", "time [s]") : 0.0;
    if (a.has("start") != a.has("end") || (a.has("end") && !(t1 > t0)))
      throw InputError("id --scan-grf-offset: --start and --end go together, with end > start; found start " +
                       a.get("start", "-") + ", end " + a.get("end", "-"));
    scan = preprocess::scan_grf_offset(mb, k, loads, grf, o, mx, st, t0, t1);
  }
  if (a.flag("json")) {
    std::cout << "{\"output\":" << model::json_escape(out) << ",\"rows\":" << tau.time.size()
              << ",\"columns\":" << tau.labels.size();
    if (scan.best >= 0) {
      std::cout << ",\"grf_offset_scan\":{\"best_offset_s\":" << scan.rows[static_cast<size_t>(scan.best)].offset
                << ",\"body_weight_n\":" << scan.body_weight << ",\"rows\":[";
      for (size_t r = 0; r < scan.rows.size(); ++r)
        std::cout << (r ? "," : "") << "{\"offset_s\":" << scan.rows[r].offset << ",\"force_rms_n\":" << scan.rows[r].force_rms
                  << ",\"moment_rms_nm\":" << scan.rows[r].moment_rms << ",\"frames\":" << scan.rows[r].frames << "}";
      std::cout << "]}";
    }
    std::cout << "}\n";
  } else {
    std::printf("id: %d rows x %zu generalized forces -> %s\n", static_cast<int>(tau.time.size()), tau.labels.size(),
                out.c_str());
    if (scan.best >= 0) {
      std::printf("GRF time offset scan (the GRF record delayed by the offset; pelvis residual RMS):\n");
      std::printf("  %10s %12s %10s %14s %7s\n", "offset [s]", "force [N]", "[BW]", "moment [N m]", "frames");
      for (size_t r = 0; r < scan.rows.size(); ++r) {
        const auto& row = scan.rows[r];
        std::printf("  %10.4f %12.1f %10.3f %14.1f %7d%s\n", row.offset, row.force_rms, row.force_rms / scan.body_weight,
                    row.moment_rms, row.frames, static_cast<int>(r) == scan.best ? "  <- smallest force residual" : "");
      }
      const double best = scan.rows[static_cast<size_t>(scan.best)].offset;
      std::printf("smallest pelvis force residual at offset %.4f s: in a study, trial.grf_time_offset = %.4f\n", best, best);
    }
  }
  return 0;
}

int cmd_trial_info(const Args& a) {
  const std::string foot = a.get("foot", "r");
  if (foot != "r" && foot != "l") throw InputError("trial-info: --foot " + foot + ", expected r or l");
  const double threshold = text::parse_double(a.get("threshold", "20"), "--threshold", "vertical force [N]");
  const int frames = static_cast<int>(text::parse_double(a.get("search-frames", "50"), "--search-frames", "GRF frames"));
  std::cout << preprocess::trial_info(a.need("loads"), a.get("kinematics"), foot, a.flag("json"), threshold, frames);
  return 0;
}

int cmd_fit_polynomials(const Args& a) {
  const std::string model_path = a.need("model"), out = a.need("output");
  check_output(out, {model_path});
  model::Multibody mb(model::read_osim(model_path));
  if (mb.spec().muscles.empty()) throw InputError(model_path + ": the model has no muscles to fit");
  preprocess::PolynomialFitOptions o;
  if (a.options.count("samples")) o.samples = static_cast<int>(text::parse_double(a.get("samples"), "--samples", "count"));
  if (a.options.count("validation-samples"))
    o.validation_samples = static_cast<int>(text::parse_double(a.get("validation-samples"), "--validation-samples", "count"));
  if (a.options.count("max-order")) o.max_order = static_cast<int>(text::parse_double(a.get("max-order"), "--max-order", "order"));
  if (a.options.count("seed")) o.seed = static_cast<unsigned>(text::parse_double(a.get("seed"), "--seed", "seed"));
  std::cerr << "fit-polynomials: sampling " << o.samples + o.validation_samples << " poses of " << mb.spec().muscles.size()
            << " muscles...\n";
  const auto r = preprocess::fit_muscle_polynomials(mb, o);
  muscle::write_polynomials(out, r.polynomials);
  const std::string rep = a.get("report");
  if (!rep.empty()) trial::write_file_atomic(rep, r.report);
  std::cout << r.report << "written: " << out << "\n";
  const double scale = text::parse_double(a.get("strength-scale", "2"), "--strength-scale", "factor");
  const auto set = preprocess::make_muscle_set(mb.spec(), r.polynomials, scale);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(mb.nq());
  for (auto [it, end] = a.options.equal_range("pose"); it != end; ++it) {
    const auto eq = it->second.find('=');
    const int c = eq == std::string::npos ? -1 : mb.spec().find_coordinate(it->second.substr(0, eq));
    if (c < 0) throw InputError("fit-polynomials: --pose " + it->second + ": expected NAME=DEGREES with a model coordinate");
    const double v = text::parse_double(it->second.substr(eq + 1), "--pose " + it->second, "value");
    q[c] = mb.spec().coordinates[c].motion == model::MotionType::Translational ? v : v * M_PI / 180.0;
  }
  const auto cap = muscle::calc_moment_capacity(set, q);
  std::printf("maximal isometric moment capacity (a = 1, strength scale %.3g) [N m]:\n", scale);
  for (int c = 0; c < mb.nq(); ++c)
    if (cap(c, 0) != 0 || cap(c, 1) != 0)
      std::printf("  %-20s %+9.1f  %+9.1f\n", mb.spec().coordinates[c].name.c_str(), cap(c, 0), cap(c, 1));
  return 0;
}

int cmd_demo(const Args& a, const char* argv0) {
  const std::string dir = a.get("output", "demo_output");
  const std::string model_path = a.options.count("model") ? a.get("model") : find_bundled_model(argv0);
  if (exists(dir) && !a.flag("force"))
    throw InputError(dir + ": output folder exists; pass --force to replace its demo files or choose --output");
  if (!exists(dir) && mkdir(dir.c_str(), 0755) != 0) throw InputError(dir + ": cannot create the output folder");
  const auto spec = model::read_osim(model_path);
  std::cout << model::model_summary_text(spec);
  model::Multibody mb(spec);
  const auto files = synth::make_demo_trial(mb, dir);
  std::cout << "demo trial written: " << files.markers << ", " << files.grf_mot << ", " << files.grf_xml << "\n";
  const auto data = trial::read_trc(files.markers);
  const auto ik = preprocess::run_inverse_kinematics(mb, data, {});
  trial::write_storage(dir + "/demo_ik.mot", ik.motion);
  trial::write_storage(dir + "/demo_ik_marker_errors.sto", ik.marker_errors);
  const auto truth = trial::read_storage(files.truth_mot);
  double worst = 0;
  for (Eigen::Index c = 0; c < truth.data.cols(); ++c)
    worst = std::max(worst, (truth.data.col(c) - ik.motion.data.col(c)).cwiseAbs().maxCoeff());
  std::printf("ik: %d frames, marker RMS error mean %.3f mm; largest difference from the true motion %.2e (deg or m)\n",
              static_cast<int>(ik.motion.time.size()), 1000 * ik.marker_errors.data.col(1).mean(), worst);
  const auto loads = trial::read_external_loads(files.grf_xml);
  const auto grf = trial::read_storage(loads.datafile);
  preprocess::IdToolOptions o;
  o.cutoff_hz = 12;
  const auto tau = preprocess::run_inverse_dynamics(mb, trial::read_storage(dir + "/demo_ik.mot"), &loads, &grf, o);
  trial::write_storage(dir + "/demo_id.sto", tau);
  std::printf("id: %d rows x %zu generalized forces -> %s/demo_id.sto\n", static_cast<int>(tau.time.size()),
              tau.labels.size(), dir.c_str());
  for (size_t c = 0; c < tau.labels.size(); ++c)
    std::printf("  %-22s peak |tau| %9.1f\n", tau.labels[c].c_str(), tau.data.col(static_cast<Eigen::Index>(c)).cwiseAbs().maxCoeff());
  return ik.frames_not_converged ? 1 : 0;
}

int cmd_check_derivatives(const Args& a) {
  if (a.positional.size() != 1) throw InputError("check-derivatives: expected one study file");
  std::vector<std::string> overrides;
  for (auto [it, end] = a.options.equal_range("set"); it != end; ++it) overrides.push_back(it->second);
  const auto study = study::read_study(a.positional[0], overrides);
  study::RunOptions ro;
  ro.progress = &std::cerr;
  const std::string out = a.get("output", study.output + "_check");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError("check-derivatives: cannot create the folder " + out + ": " + ec.message());
  const auto mode = study.trials.size() > 1 ? study::StudyMode::Calibrate : study::StudyMode::Track;
  const auto ps = study::prepare_study(study, mode, ro, out);
  const auto& P = *ps.problem;
  const auto S = nlp::ScaledNlp::from_bounds(P, P.row_scale());
  const Eigen::VectorXd y = S.initial_guess();
  Eigen::VectorXd lambda(P.num_constraints());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  for (Eigen::Index k = 0; k < lambda.size(); ++k) lambda[k] = U(rng);
  std::printf("NLP: %d variables, %d constraints, %zu Jacobian and %zu Hessian entries\n", P.num_variables(),
              P.num_constraints(), P.jacobian_pattern().size(), P.hessian_pattern().size());
  // Where the initial guess is infeasible: the largest scaled violation per constraint group.
  std::printf("initial guess, largest scaled constraint violation per group:\n");
  for (const auto& v : analysis::constraint_violations(P, S, y))
    std::printf("  %-24s %10.3e  at %s\n", v.group.c_str(), v.violation, v.at.c_str());
  double eg = 0, ej = 0, eh = 0;
  if (a.flag("entries")) {
    if (P.num_variables() > 20000)
      throw InputError("check-derivatives --entries: " + std::to_string(P.num_variables()) +
                       " variables is too many for the dense check; use fewer intervals (--set trial.0.intervals=2)");
    const auto r = nlp::check_derivatives(S, y, 1.0, lambda);
    eg = r.gradient_error, ej = r.jacobian_error, eh = r.hessian_error;
    std::printf("entry by entry: gradient %.2e, Jacobian %.2e, Hessian %.2e, entries outside the patterns %d\n", eg, ej,
                eh, r.structure_violations);
    std::string w = r.worst;  // "jacobian(row,col)" / "hessian(i,j)" / "gradient[i]": name the indices
    const auto o = w.find_first_of("(["), c = w.find(','), e = w.find_first_of(")]");
    if (o != std::string::npos && e != std::string::npos) {
      const int i = std::stoi(w.substr(o + 1));
      const bool jac = w.rfind("jacobian", 0) == 0;
      std::string name = jac ? P.layout().constraint_name(i) : P.layout().variable_name(i);
      if (c != std::string::npos) name += " / " + P.layout().variable_name(std::stoi(w.substr(c + 1)));
      std::printf("largest error at %s: %s\n", w.c_str(), name.c_str());
    }
    if (r.structure_violations > 0) ej = std::max(ej, 1.0);
  } else {
    const int k = std::stoi(a.get("directions", "3"));
    const auto r = nlp::check_derivatives_directional(S, y, 1.0, lambda, k);
    eg = r.gradient_error, ej = r.jacobian_error, eh = r.hessian_error;
    std::printf("along %d random directions: gradient %.2e, Jacobian %.2e (worst row %s), Hessian %.2e (worst row %s)\n",
                k, eg, ej, r.worst_jacobian_row >= 0 ? P.layout().constraint_name(r.worst_jacobian_row).c_str() : "-", eh,
                r.worst_hessian_row >= 0 ? P.layout().variable_name(r.worst_hessian_row).c_str() : "-");
  }
  return eg <= 1e-5 && ej <= 1e-5 && eh <= 1e-3 ? 0 : 1;
}

/// Runs `python -m sprintsim.report RUN [--output DIR]` (Markdown + PNG figures,
/// python/sprintsim/report.py) and returns its exit status; 127 when Python
/// could not be started. The interpreter is $SPRINTSIM_PYTHON, else the one the
/// build was configured with; the build tree's module path is prepended.
int run_python_report(const std::string& run, const std::string& output) {
  const char* env = std::getenv("SPRINTSIM_PYTHON");
  const std::string python = env && *env ? env : SPRINTSIM_REPORT_PYTHON;
  std::vector<std::string> args{python, "-m", "sprintsim.report", run};
  if (!output.empty()) {
    args.push_back("--output");
    args.push_back(output);
  }
  std::cout.flush();
  const pid_t pid = fork();
  if (pid < 0) return 127;
  if (pid == 0) {
    const char* old = std::getenv("PYTHONPATH");
    const std::string path = std::string(SPRINTSIM_REPORT_PYTHONPATH) + (old && *old ? ":" + std::string(old) : "");
    setenv("PYTHONPATH", path.c_str(), 1);
    setenv("MPLBACKEND", "Agg", 1);
    std::vector<char*> argv;
    for (auto& x : args) argv.push_back(x.data());
    argv.push_back(nullptr);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "track_sprint: report: cannot run %s: %s\n", python.c_str(), std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 3;
}

int cmd_report(const Args& a) {
  if (a.positional.size() != 1) throw InputError("report: expected one run folder (track_sprint report RUN)");
  const std::string run = a.positional[0];
  struct stat st {};
  if (stat((run + "/summary.json").c_str(), &st) != 0)
    throw InputError("report: " + run + " is not a run folder (no summary.json)");
  const int rc = run_python_report(run, a.get("output"));
  if (rc == 127)
    throw InputError("report: needs Python 3 with sprintsim, pandas and matplotlib (scripts/setup.sh installs them into "
                     ".venv; set SPRINTSIM_PYTHON to another interpreter)");
  return rc == 0 ? 0 : (rc == 2 ? 2 : 3);
}

// Ctrl-C (or SIGTERM) during a solve: stop at the next iteration and write the run folder from
// the last iterate; a second signal ends the program at once (the default action).
std::atomic<bool> g_interrupt{false};
extern "C" void on_interrupt(int sig) {
  g_interrupt.store(true);
  static const char msg[] = "\ntrack_sprint: interrupted: stopping at the next iteration to write the run folder (again to quit now)\n";
  [[maybe_unused]] const auto n = write(2, msg, sizeof msg - 1);
  std::signal(sig, SIG_DFL);
}

int cmd_study(const Args& a, study::StudyMode mode) {
  if (a.positional.size() != 1) throw InputError(a.command + ": expected one study file, got " + std::to_string(a.positional.size()));
  std::vector<std::string> overrides;
  for (auto [it, end] = a.options.equal_range("set"); it != end; ++it) overrides.push_back(it->second);
  const auto study = study::read_study(a.positional[0], overrides);
  study::RunOptions ro;
  ro.output = a.get("output");
  ro.force = a.flag("force");
  ro.parameters = a.get("parameters");
  if (mode == study::StudyMode::Validate && ro.parameters.empty())
    throw InputError("validate: option --parameters CALIBRATION_RUN/parameters.toml is required");
  ro.progress = &std::cerr;
  ro.live = isatty(fileno(stderr)) != 0;
  ro.interrupt = &g_interrupt;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto r = study::run_study(study, mode, ro);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::cout << r.summary_table;
  if (!a.flag("no-report")) {
    // The figures are a convenience on top of the written results: a report that cannot be
    // made is a warning, not a failed run.
    const int rc = run_python_report(r.output, "");
    if (rc != 0)
      std::cerr << "track_sprint: warning: the report was not written (exit " << rc << "); the results are in " << r.output
                << "; retry with: track_sprint report " << r.output << "\n";
  }
  return r.interrupted ? 130 : r.converged ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, std::vector<std::string>> valid{
      {"model-info", {"json"}},
      {"ik", {"model", "markers", "output", "lock", "weights", "marker-errors", "start", "end", "json"}},
      {"id", {"model", "kinematics", "loads", "cutoff", "output", "json", "scan-grf-offset", "start", "end"}},
      {"trial-info", {"loads", "kinematics", "foot", "threshold", "search-frames", "json"}},
      {"fit-polynomials",
       {"model", "output", "report", "samples", "validation-samples", "max-order", "seed", "strength-scale", "pose"}},
      {"demo", {"output", "model", "force"}},
      {"synth", {"phase", "output", "seed", "model", "polynomials", "intervals", "tracking-intervals", "force", "set"}},
      {"track", {"output", "force", "set", "no-report"}},
      {"calibrate", {"output", "force", "set", "no-report"}},
      {"validate", {"output", "force", "set", "parameters", "no-report"}},
      {"report", {"output"}},
      {"check-derivatives", {"output", "set", "entries", "directions"}},
      {"study-keys", {"markdown"}}};
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" || std::string(argv[1]) == "help")) {
    std::cout << kUsage;
    return 0;
  }
  if (argc >= 2 && std::string(argv[1]) == "--version") {
    std::cout << "track_sprint (sprintsim) 0.1.0\n";
    return 0;
  }
  for (int i = 2; i < argc; ++i)
    if (std::string(argv[i]) == "--help") {
      std::cout << kUsage;
      return 0;
    }
  try {
    const Args a = parse(argc, argv, valid);
    if (a.command == "model-info") return cmd_model_info(a);
    if (a.command == "ik") return cmd_ik(a);
    if (a.command == "id") return cmd_id(a);
    if (a.command == "trial-info") return cmd_trial_info(a);
    if (a.command == "fit-polynomials") return cmd_fit_polynomials(a);
    if (a.command == "demo") return cmd_demo(a, argv[0]);
    if (a.command == "synth") return cmd_synth(a, argv[0]);
    if (a.command == "track") return cmd_study(a, study::StudyMode::Track);
    if (a.command == "calibrate") return cmd_study(a, study::StudyMode::Calibrate);
    if (a.command == "validate") return cmd_study(a, study::StudyMode::Validate);
    if (a.command == "report") return cmd_report(a);
    if (a.command == "check-derivatives") return cmd_check_derivatives(a);
    if (a.command == "study-keys") {
      std::cout << study::study_keys_help(a.flag("markdown"));
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << "track_sprint: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "track_sprint: internal error: " << e.what() << "\n";
    return 3;
  }
  return 2;
}
