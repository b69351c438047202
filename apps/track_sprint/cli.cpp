// track_sprint's commands and their options (CLI11), and the dispatch to commands.cpp.
#include "cli.hpp"

#include <cmath>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

namespace track_sprint {

using sprintsim::study::StudyMode;
namespace cmd = track_sprint;

const std::tuple<const char*, StudyMode, const char*> kStudyModes[3] = {
    {"track", StudyMode::Track,
     "The paper's muscle-driven tracking of one trial (contact parameters calibrated as\ncontact.calibrate says). "
     "Writes the run folder: simulated and experimental kinematics (.mot,\ndegrees), GRF (.mot), joint moments, "
     "activations, tendon forces, actuators (.sto), RMSD\ntables (CSV and summary.json), parameters.toml, "
     "contact_layout.xml, solver logs. Progress: on\na terminal the current iteration in place (a line kept every "
     "10), otherwise a line every 10;\nthen the summary table, the verdict and the report."},
    {"calibrate", StudyMode::Calibrate, "Several trials at once with one shared set of contact parameters."},
    {"validate", StudyMode::Validate, "Tracking with every parameter fixed at the calibration's values."}};

namespace {

/// An option of TYPE bound to a variable, most of them members of the library's option structs.
/// A path or name given as an empty string ('--output ""') is refused: it names nothing.
const CLI::Validator kNotEmpty([](std::string& s) { return s.empty() ? std::string("expected a value, found ''") : std::string(); },
                               "");

/// An option given once (a second --output is an error, not a silent choice of one of them);
/// strings must not be empty.
template <class V>
CLI::Option* add(CLI::App* s, const char* name, V& v, const char* type, const std::string& what) {
  CLI::Option* o = s->add_option(name, v, what)->type_name(type);
  if constexpr (std::is_same_v<V, std::string>) o->check(kNotEmpty);
  return o->multi_option_policy(CLI::MultiOptionPolicy::Throw);
}
CLI::Option* many(CLI::App* s, const char* name, std::vector<std::string>& v, const char* type, const char* what) {
  return s->add_option(name, v, what)->type_name(type)->check(kNotEmpty)->allow_extra_args(false);  // repeatable, one value each time
}
/// A flag takes no value ('--json=yes' is refused).
CLI::Option* flag(CLI::App* s, const char* name, bool& v, const char* what) {
  return s->add_flag(name, v, what)->disable_flag_override();
}
/// A number that must be finite where NaN would mean "not given" (the option's default).
const CLI::Validator kFinite(
    [](std::string& s) {
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      return end && *end == '\0' && !s.empty() && std::isfinite(v)
                 ? std::string()
                 : "expected a finite number, found '" + s.substr(0, 24) + "'";
    },
    "FINITE");

const char* const kSetStudy =
    "Overrides a study key (TOML value), e.g.\n--set solver.max_iterations=50 --set trial.0.intervals=20";

}  // namespace

void add_data_commands(CLI::App& app, Cli& c) {

  c.model_info =
      app.add_subcommand("model-info", "Coordinates with ranges, bodies, total mass, muscles, markers, warnings.");
  add(c.model_info, "MODEL.osim", c.mi.model, "", "model file")->required();
  flag(c.model_info, "--json", c.mi.json, "One JSON object");

  c.ik_cmd = app.add_subcommand("ik", "Inverse kinematics per frame (weighted least squares of marker errors).");
  add(c.ik_cmd, "--model", c.ik.model, "MODEL.osim", "The model")->required();
  add(c.ik_cmd, "--markers", c.ik.markers, "MARKERS.trc", "Marker trajectories")->required();
  add(c.ik_cmd, "--output", c.ik.output, "IK.mot", "The coordinates (degrees; metres for translations)")->required();
  many(c.ik_cmd, "--lock", c.ik.locks, "NAME=DEGREES", "Fixes a coordinate (metres for translations)");
  add(c.ik_cmd, "--weights", c.ik.weights, "FILE", "'MARKER WEIGHT' lines, or an OpenSim IK task set .xml");
  add(c.ik_cmd, "--marker-errors", c.ik.marker_errors, "ERRORS.sto", "Also writes the marker errors of each frame");
  add(c.ik_cmd, "--start", c.ik.tool.start_time, "T", "First time solved [s] (default: the file's first)");
  add(c.ik_cmd, "--end", c.ik.tool.end_time, "T", "Last time solved [s] (default: the file's last)");
  flag(c.ik_cmd, "--json", c.ik.json, "One JSON object");

  c.id_cmd = app.add_subcommand("id", "Inverse dynamics; the kinematics are low-pass filtered and differentiated "
                                          "as OpenSim's ID tool does.");
  add(c.id_cmd, "--model", c.id.model, "MODEL.osim", "The model")->required();
  add(c.id_cmd, "--kinematics", c.id.kinematics, "IK.mot", "The coordinates")->required();
  add(c.id_cmd, "--loads", c.id.loads, "EXTERNAL_LOADS.xml", "The GRF (OpenSim ExternalLoads and its .mot)");
  add(c.id_cmd, "--cutoff", c.id.cutoff, "HZ", "Low-pass cut-off of the kinematics [Hz] (-1: no filter)")->required();
  add(c.id_cmd, "--output", c.id.output, "ID.sto", "The generalized forces")->required();
  add(c.id_cmd, "--scan-grf-offset", c.id.scan_grf_offset, "MAX[:STEP]",
      "Also delays the GRF by -MAX..MAX s (STEP default 1 ms) and prints the pelvis residual RMS\nfor each offset "
      "(over --start..--end): the offset with the smallest force residual estimates\nthe GRF record's lag behind the "
      "kinematics (trial.grf_time_offset)");
  add(c.id_cmd, "--start", c.id.start, "T", "Start of the offset scan's window [s] (with --end)")->check(kFinite);
  add(c.id_cmd, "--end", c.id.end, "T", "End of the offset scan's window [s] (with --start)")->check(kFinite);
  flag(c.id_cmd, "--json", c.id.json, "One JSON object");

  c.trial_info = app.add_subcommand(
      "trial-info", "Touchdown and take-off of every stance of each foot (vertical GRF threshold), the analysis\n"
                    "window of the chosen foot's first stance that fits the data (search frames before and\nafter, "
                    "snapped to the kinematics samples), sample counts and per-channel ranges.");
  add(c.trial_info, "--loads", c.ti.loads, "EXTERNAL_LOADS.xml", "The GRF (ExternalLoads and its .mot)")->required();
  add(c.trial_info, "--kinematics", c.ti.kinematics, "IK.mot", "The coordinates");
  add(c.trial_info, "--foot", c.ti.foot, "r|l", "The foot whose first stance is the window")->capture_default_str();
  add(c.trial_info, "--threshold", c.ti.threshold, "N", "Vertical GRF of a contact [N]")->capture_default_str();
  add(c.trial_info, "--search-frames", c.ti.search_frames, "K", "GRF frames around the stance")->capture_default_str();
  flag(c.trial_info, "--json", c.ti.json, "One JSON object");

  c.fit = app.add_subcommand(
      "fit-polynomials", "Fits an MTU length polynomial (moment arms = -dL/dq) to the exact path geometry of every\n"
                         "muscle, the order per MTU the lowest meeting 0.5 mm RMS on lengths and moment arms;\nprints "
                         "the fit report, then each coordinate's maximal isometric moment capacity (full\nactivation, "
                         "Fmax x S) at the pose given by --pose (others zero).");
  add(c.fit, "--model", c.fp.model, "MODEL.osim", "The model")->required();
  add(c.fit, "--output", c.fp.output, "POLYNOMIALS.txt", "The polynomials")->required();
  add(c.fit, "--report", c.fp.report, "REPORT.txt", "Also writes the fit report here");
  add(c.fit, "--samples", c.fp.fit.samples, "N", "Training poses")->capture_default_str();
  add(c.fit, "--validation-samples", c.fp.fit.validation_samples, "N", "Held-out poses")->capture_default_str();
  add(c.fit, "--max-order", c.fp.fit.max_order, "K", "Highest polynomial order")->capture_default_str();
  add(c.fit, "--seed", c.fp.fit.seed, "S", "Seed of the sampled poses")->capture_default_str();
  add(c.fit, "--strength-scale", c.fp.strength_scale, "S", "Fmax multiplier of the capacity")->capture_default_str();
  many(c.fit, "--pose", c.fp.poses, "NAME=DEGREES", "The capacity's pose (metres for translations)");
}

void add_study_commands(CLI::App& app, Cli& c) {
  for (int m = 0; m < 3; ++m) {
    c.study_cmd[m] = app.add_subcommand(std::get<0>(kStudyModes[m]), std::get<2>(kStudyModes[m]));
    add(c.study_cmd[m], "STUDY.toml", c.st.study, "", "study file")->required();
    if (m == 2)
      add(c.study_cmd[m], "--parameters", c.st.run.parameters, "RUN/parameters.toml", "The calibration's")->required();
    add(c.study_cmd[m], "--output", c.st.run.output, "DIR", "The run folder (default: the study's output folder)");
    flag(c.study_cmd[m], "--force", c.st.run.force, "Replace an existing run folder's files");
    many(c.study_cmd[m], "--set", c.st.overrides, "KEY=VALUE", kSetStudy);
    flag(c.study_cmd[m], "--no-report", c.st.no_report, "No report (Markdown and PNG figures) at the end");
  }

  c.diagnose = app.add_subcommand(
      "diagnose", "Where the track of a one-trial study misses its data (channel x phase), which candidate\n"
                  "effect explains it (predicted from the baseline's KKT point, confirmed by re-solving), and\n"
                  "how far the gap shrinks (docs/diagnosis.md). Writes DIR/diagnosis.json, DIR/diagnosis.md,\n"
                  "DIR/baseline and DIR/resolves/*. Exit 0 when the baseline converged, 1 otherwise, 130 when\n"
                  "interrupted (diagnosis.json then says so).");
  add(c.diagnose, "STUDY.toml", c.dg.study, "", "study file")->required();
  add(c.diagnose, "--output", c.dg.options.output, "DIR", "The diagnosis folder")->required();
  add(c.diagnose, "--baseline", c.dg.options.baseline, "RUN", "A run folder of this study to start the baseline from");
  add(c.diagnose, "--candidates", c.dg.candidates, "NAME,...", "Only these candidates (default: all)")->delimiter(',');
  add(c.diagnose, "--confirm", c.dg.options.confirm, "K", "Re-solve at least the top K")->capture_default_str();
  add(c.diagnose, "--resolves", c.dg.options.resolves, "K", "Re-solves per confirmed candidate")->capture_default_str();
  add(c.diagnose, "--null-threshold", c.dg.options.null_threshold, "F",
      "Accept an effect whose objective decrease is at least F x the baseline's")->capture_default_str();
  add(c.diagnose, "--probe-wrench", c.dg.options.probe_wrench, "B",
      "The free-wrench probe: pelvis residuals freed within +-B body weights (0: no probe)")->capture_default_str();
  c.diagnose->add_flag("--no-ablation{false}", c.dg.options.ablation,
                       "Skip the layer ablation (ideal joint torques in place of the muscles)");
  add(c.diagnose, "--mesh-check", c.dg.options.mesh_check, "M",
      "Confirm accepted effects again on M times the study's intervals (1: no check)")->capture_default_str();
  flag(c.diagnose, "--force", c.dg.options.force, "Replace an existing diagnosis folder's files");
  many(c.diagnose, "--set", c.dg.overrides, "KEY=VALUE", kSetStudy);

  c.report = app.add_subcommand(
      "report", "The run folder's report: Markdown with PNG figures of experimental versus simulated\ncoordinates, GRF "
                "and joint moments (stance shaded), EMG envelopes versus activations, the\ncontact sphere layout, and "
                "the RMSD tables. Runs the Python module sprintsim.report\n($SPRINTSIM_PYTHON, else the build's "
                "interpreter); track, calibrate and validate write it\nat the end unless --no-report.");
  add(c.report, "RUN", c.rp.run, "", "run folder")->required();
  add(c.report, "--output", c.rp.output, "DIR", "Where the report goes (default RUN/report)");

  c.check = app.add_subcommand("check-derivatives",
                                   "Checks the whole NLP's gradient, Jacobian and Hessian at the initial guess against "
                                   "central\ndifferences (multipliers seeded in [-1, 1]), on the scaled problem the "
                                   "solver sees. Exit 0\nwhen the gradient and Jacobian agree within 1e-5 and the "
                                   "Hessian within 1e-3 (relative).");
  add(c.check, "STUDY.toml", c.ck.study, "", "study file")->required();
  add(c.check, "--output", c.ck.check.output, "DIR", "IK results and polynomials (default: the study's output + _check)");
  many(c.check, "--set", c.ck.overrides, "KEY=VALUE", kSetStudy);
  flag(c.check, "--entries", c.ck.check.entries, "Entry by entry (small meshes: --set trial.0.intervals=2)");
  add(c.check, "--directions", c.ck.check.directions, "K", "Else along K random directions")->capture_default_str();

  c.keys = app.add_subcommand("study-keys", "Every study-file key with its default (docs/study.md).");
  flag(c.keys, "--markdown", c.markdown, "The Markdown table of docs/study.md");
}

void add_synth_commands(CLI::App& app, Cli& c) {
  c.synth = app.add_subcommand(
      "synth", "A synthetic sprint trial with known effects (docs/synthetic.md): a template of the phase is\ntracked "
               "by a truth model (effects at stated values) and measured as a lab would. Writes\n"
               "sprint_kinematics.mot, sprint_grf.mot + .xml, sprint_emg.csv, truth.toml (every effect and\nits "
               "value), study files that track it, and truth/ (the truth solve). Exit 1 when the truth\nsolve did "
               "not converge (files written, truth.toml says so).");
  add(c.synth, "--phase", c.sy.synth.phase, "PHASE", "early-acceleration, mid-acceleration or max-velocity")->required();
  add(c.synth, "--output", c.sy.synth.output, "DIR", "The trial's folder")->required();
  add(c.synth, "--seed", c.sy.seed, "N", "Seed of the measurement noise (an integer >= 0)")->capture_default_str();
  add(c.synth, "--model", c.sy.synth.model, "MODEL.osim", "The model (default: data/models/sprintsim_sprinter.osim)");
  add(c.synth, "--polynomials", c.sy.synth.polynomials, "FILE", "The model's MTU polynomials (default: fitted)");
  add(c.synth, "--intervals", c.sy.synth.intervals, "N", "Truth mesh intervals")->capture_default_str();
  add(c.synth, "--tracking-intervals", c.sy.synth.tracking_intervals, "N", "The study files' mesh")->capture_default_str();
  add(c.synth, "--effects", c.sy.effects, "FILE.toml",
      "The truth's effects from a file ([effects.*] tables as truth.toml's); the others at study.toml's values");
  flag(c.synth, "--force", c.sy.synth.force, "Replace an existing folder's files");
  many(c.synth, "--set", c.sy.synth.overrides, "KEY=VALUE", "Overrides a key of the truth study (TOML value)");

  c.demo = app.add_subcommand("demo", "The quick-start job on the bundled model: model summary, a synthetic "
                                          "trial made here,\nIK on its markers and ID with its GRF.");
  add(c.demo, "--output", c.dm.output, "DIR", "The folder")->capture_default_str();
  add(c.demo, "--model", c.dm.model, "MODEL.osim", "The model (default: data/models/sprintsim_demo.osim)");
  flag(c.demo, "--force", c.dm.force, "Replace the folder's demo files");
}

int dispatch(const CLI::App& app, const Cli& c) {
  if (*c.help) return cmd::print_help(app, c.help->remaining());
  if (*c.model_info) return cmd::model_info(c.mi);
  if (*c.ik_cmd) return cmd::ik(c.ik);
  if (*c.id_cmd) return cmd::id(c.id);
  if (*c.trial_info) return cmd::trial_info(c.ti);
  if (*c.fit) return cmd::fit_polynomials(c.fp);
  for (int m = 0; m < 3; ++m)
    if (*c.study_cmd[m]) return cmd::run_study(c.st, std::get<1>(kStudyModes[m]));
  if (*c.report) return cmd::report(c.rp);
  if (*c.diagnose) return cmd::diagnose(c.dg);
  if (*c.check) return cmd::check_derivatives(c.ck);
  if (*c.keys) return cmd::study_keys(c.markdown);
  if (*c.synth) return cmd::synth(c.sy);
  if (*c.demo) return cmd::demo(c.dm);
  return 3;
}

}  // namespace track_sprint
