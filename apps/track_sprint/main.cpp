// track_sprint: the commands and their options (CLI11), the dispatch to commands.cpp, and the exit codes: 0 success,
// 1 computed but not converged or not tracking the data (results written, marked so), 2 bad input or usage, 3 internal error, 130 interrupted.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "commands.hpp"
#include "sprintsim/core/error.hpp"

namespace cmd = track_sprint;

int main(int argc, char** argv) {
  CLI::App app{"track_sprint — muscle-driven sprint tracking (sprintsim 0.1.0)", "track_sprint"};
  app.formatter(cmd::make_help_formatter());
  app.require_subcommand(1);
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.set_version_flag("--version", "track_sprint (sprintsim) 0.1.0");
  app.footer("track_sprint COMMAND --help: a command's options.\nexit codes: 0 success, 1 not converged (results "
             "written, marked NOT CONVERGED,\nsummary.json \"converged\": false) or converged without tracking the "
             "data (the verdict's\nfailing checks named, \"tracks_data\": false), 2 bad input or usage (one line "
             "naming the\nfile, line, key or option), 3 internal error, 130 interrupted (last iterate written).");
  auto* help = app.add_subcommand("help", "This help, or a command's")->group("")->allow_extras();
  // An option of TYPE bound to a variable, most of them members of the library's option structs.
  auto add = [](CLI::App* s, const char* name, auto& v, const char* type, const std::string& what) {
    return s->add_option(name, v, what)->type_name(type);
  };
  auto many = [&](CLI::App* s, const char* name, std::vector<std::string>& v, const char* type, const char* what) {
    return add(s, name, v, type, what)->allow_extra_args(false);  // repeatable, one value each time
  };
  const char* set_study =
      "Overrides a study key (TOML value), e.g.\n--set solver.max_iterations=50 --set trial.0.intervals=20";

  cmd::ModelInfoArgs mi;
  auto* model_info =
      app.add_subcommand("model-info", "Coordinates with ranges, bodies, total mass, muscles, markers, warnings.");
  add(model_info, "MODEL.osim", mi.model, "", "model file")->required();
  model_info->add_flag("--json", mi.json, "One JSON object");

  cmd::IkArgs ik;
  auto* ik_cmd = app.add_subcommand("ik", "Inverse kinematics per frame (weighted least squares of marker errors).");
  add(ik_cmd, "--model", ik.model, "MODEL.osim", "The model")->required();
  add(ik_cmd, "--markers", ik.markers, "MARKERS.trc", "Marker trajectories")->required();
  add(ik_cmd, "--output", ik.output, "IK.mot", "The coordinates (degrees; metres for translations)")->required();
  many(ik_cmd, "--lock", ik.locks, "NAME=DEGREES", "Fixes a coordinate (metres for translations)");
  add(ik_cmd, "--weights", ik.weights, "FILE", "'MARKER WEIGHT' lines, or an OpenSim IK task set .xml");
  add(ik_cmd, "--marker-errors", ik.marker_errors, "ERRORS.sto", "Also writes the marker errors of each frame");
  add(ik_cmd, "--start", ik.tool.start_time, "T", "First time solved [s] (default: the file's first)");
  add(ik_cmd, "--end", ik.tool.end_time, "T", "Last time solved [s] (default: the file's last)");
  ik_cmd->add_flag("--json", ik.json, "One JSON object");

  cmd::IdArgs id;
  auto* id_cmd = app.add_subcommand("id", "Inverse dynamics; the kinematics are low-pass filtered and differentiated "
                                          "as OpenSim's ID tool does.");
  add(id_cmd, "--model", id.model, "MODEL.osim", "The model")->required();
  add(id_cmd, "--kinematics", id.kinematics, "IK.mot", "The coordinates")->required();
  add(id_cmd, "--loads", id.loads, "EXTERNAL_LOADS.xml", "The GRF (OpenSim ExternalLoads and its .mot)");
  add(id_cmd, "--cutoff", id.cutoff, "HZ", "Low-pass cut-off of the kinematics [Hz] (-1: no filter)")->required();
  add(id_cmd, "--output", id.output, "ID.sto", "The generalized forces")->required();
  add(id_cmd, "--scan-grf-offset", id.scan_grf_offset, "MAX[:STEP]",
      "Also delays the GRF by -MAX..MAX s (STEP default 1 ms) and prints the pelvis residual RMS\nfor each offset "
      "(over --start..--end): the offset with the smallest force residual estimates\nthe GRF record's lag behind the "
      "kinematics (trial.grf_time_offset)");
  add(id_cmd, "--start", id.start, "T", "Start of the offset scan's window [s] (with --end)");
  add(id_cmd, "--end", id.end, "T", "End of the offset scan's window [s] (with --start)");
  id_cmd->add_flag("--json", id.json, "One JSON object");

  cmd::TrialInfoArgs ti;
  auto* trial_info = app.add_subcommand(
      "trial-info", "Touchdown and take-off of every stance of each foot (vertical GRF threshold), the analysis\n"
                    "window of the chosen foot's first stance that fits the data (search frames before and\nafter, "
                    "snapped to the kinematics samples), sample counts and per-channel ranges.");
  add(trial_info, "--loads", ti.loads, "EXTERNAL_LOADS.xml", "The GRF (ExternalLoads and its .mot)")->required();
  add(trial_info, "--kinematics", ti.kinematics, "IK.mot", "The coordinates");
  add(trial_info, "--foot", ti.foot, "r|l", "The foot whose first stance is the window")->capture_default_str();
  add(trial_info, "--threshold", ti.threshold, "N", "Vertical GRF of a contact [N]")->capture_default_str();
  add(trial_info, "--search-frames", ti.search_frames, "K", "GRF frames around the stance")->capture_default_str();
  trial_info->add_flag("--json", ti.json, "One JSON object");

  cmd::FitPolynomialsArgs fp;
  auto* fit = app.add_subcommand(
      "fit-polynomials", "Fits an MTU length polynomial (moment arms = -dL/dq) to the exact path geometry of every\n"
                         "muscle, the order per MTU the lowest meeting 0.5 mm RMS on lengths and moment arms;\nprints "
                         "the fit report, then each coordinate's maximal isometric moment capacity (full\nactivation, "
                         "Fmax x S) at the pose given by --pose (others zero).");
  add(fit, "--model", fp.model, "MODEL.osim", "The model")->required();
  add(fit, "--output", fp.output, "POLYNOMIALS.txt", "The polynomials")->required();
  add(fit, "--report", fp.report, "REPORT.txt", "Also writes the fit report here");
  add(fit, "--samples", fp.fit.samples, "N", "Training poses")->capture_default_str();
  add(fit, "--validation-samples", fp.fit.validation_samples, "N", "Held-out poses")->capture_default_str();
  add(fit, "--max-order", fp.fit.max_order, "K", "Highest polynomial order")->capture_default_str();
  add(fit, "--seed", fp.fit.seed, "S", "Seed of the sampled poses")->capture_default_str();
  add(fit, "--strength-scale", fp.strength_scale, "S", "Fmax multiplier of the capacity")->capture_default_str();
  many(fit, "--pose", fp.poses, "NAME=DEGREES", "The capacity's pose (metres for translations)");

  cmd::StudyArgs st;
  using sprintsim::study::StudyMode;
  const std::tuple<const char*, StudyMode, const char*> modes[] = {
      {"track", StudyMode::Track,
        "The paper's muscle-driven tracking of one trial (contact parameters calibrated as\ncontact.calibrate says). "
       "Writes the run folder: simulated and experimental kinematics (.mot,\ndegrees), GRF (.mot), joint moments, "
       "activations, tendon forces, actuators (.sto), RMSD\ntables (CSV and summary.json), parameters.toml, "
       "contact_layout.xml, solver logs. Progress: on\na terminal the current iteration in place (a line kept every "
       "10), otherwise a line every 10;\nthen the summary table and the report."},
      {"calibrate", StudyMode::Calibrate, "Several trials at once with one shared set of contact parameters."},
      {"validate", StudyMode::Validate, "Tracking with every parameter fixed at the calibration's values."}};
  CLI::App* study_cmd[3];
  for (int m = 0; m < 3; ++m) {
    study_cmd[m] = app.add_subcommand(std::get<0>(modes[m]), std::get<2>(modes[m]));
    add(study_cmd[m], "STUDY.toml", st.study, "", "study file")->required();
    if (m == 2)
      add(study_cmd[m], "--parameters", st.run.parameters, "RUN/parameters.toml", "The calibration's")->required();
    add(study_cmd[m], "--output", st.run.output, "DIR", "The run folder (default: the study's output folder)");
    study_cmd[m]->add_flag("--force", st.run.force, "Replace an existing run folder's files");
    many(study_cmd[m], "--set", st.overrides, "KEY=VALUE", set_study);
    study_cmd[m]->add_flag("--no-report", st.no_report, "No report (Markdown and PNG figures) at the end");
  }

  cmd::ReportArgs rp;
  auto* report = app.add_subcommand(
      "report", "The run folder's report: Markdown with PNG figures of experimental versus simulated\ncoordinates, GRF "
                "and joint moments (stance shaded), EMG envelopes versus activations, the\ncontact sphere layout, and "
                "the RMSD tables. Runs the Python module sprintsim.report\n($SPRINTSIM_PYTHON, else the build's "
                "interpreter); track, calibrate and validate write it\nat the end unless --no-report.");
  add(report, "RUN", rp.run, "", "run folder")->required();
  add(report, "--output", rp.output, "DIR", "Where the report goes (default RUN/report)");

  cmd::CheckArgs ck;
  auto* check = app.add_subcommand("check-derivatives",
                                   "Checks the whole NLP's gradient, Jacobian and Hessian at the initial guess against "
                                   "central\ndifferences (multipliers seeded in [-1, 1]), on the scaled problem the "
                                   "solver sees. Exit 0\nwhen the gradient and Jacobian agree within 1e-5 and the "
                                   "Hessian within 1e-3 (relative).");
  add(check, "STUDY.toml", ck.study, "", "study file")->required();
  add(check, "--output", ck.check.output, "DIR", "IK results and polynomials (default: the study's output + _check)");
  many(check, "--set", ck.overrides, "KEY=VALUE", set_study);
  check->add_flag("--entries", ck.check.entries, "Entry by entry (small meshes: --set trial.0.intervals=2)");
  add(check, "--directions", ck.check.directions, "K", "Else along K random directions")->capture_default_str();

  bool markdown = false;
  auto* keys = app.add_subcommand("study-keys", "Every study-file key with its default (docs/study.md).");
  keys->add_flag("--markdown", markdown, "The Markdown table of docs/study.md");

  cmd::SynthArgs sy;
  auto* synth = app.add_subcommand(
      "synth", "A synthetic sprint trial with known effects (docs/synthetic.md): a template of the phase is\ntracked "
               "by a truth model (effects at stated values) and measured as a lab would. Writes\n"
               "sprint_kinematics.mot, sprint_grf.mot + .xml, sprint_emg.csv, truth.toml (every effect and\nits "
               "value), study files that track it, and truth/ (the truth solve). Exit 1 when the truth\nsolve did "
               "not converge (files written, truth.toml says so).");
  add(synth, "--phase", sy.synth.phase, "PHASE", "early-acceleration, mid-acceleration or max-velocity")->required();
  add(synth, "--output", sy.synth.output, "DIR", "The trial's folder")->required();
  add(synth, "--seed", sy.seed, "N", "Seed of the measurement noise (an integer >= 0)")->capture_default_str();
  add(synth, "--model", sy.synth.model, "MODEL.osim", "The model (default: data/models/sprintsim_sprinter.osim)");
  add(synth, "--polynomials", sy.synth.polynomials, "FILE", "The model's MTU polynomials (default: fitted)");
  add(synth, "--intervals", sy.synth.intervals, "N", "Truth mesh intervals")->capture_default_str();
  add(synth, "--tracking-intervals", sy.synth.tracking_intervals, "N", "The study files' mesh")->capture_default_str();
  synth->add_flag("--force", sy.synth.force, "Replace an existing folder's files");
  many(synth, "--set", sy.synth.overrides, "KEY=VALUE", "Overrides a key of the truth study (TOML value)");

  sprintsim::synth::DemoOptions dm;
  auto* demo = app.add_subcommand("demo", "The quick-start job on the bundled model: model summary, a synthetic "
                                          "trial made here,\nIK on its markers and ID with its GRF.");
  add(demo, "--output", dm.output, "DIR", "The folder")->capture_default_str();
  add(demo, "--model", dm.model, "MODEL.osim", "The model (default: data/models/sprintsim_demo.osim)");
  demo->add_flag("--force", dm.force, "Replace the folder's demo files");

  app.set_help_all_flag("--help-all", "Print the help of every command and exit");  // after: not inherited
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::Success& e) {  // --help, --help-all, --version
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      throw sprintsim::InputError(cmd::describe_parse_error(app, e));
    }
    if (*help) return cmd::print_help(app, help->remaining());
    if (*model_info) return cmd::model_info(mi);
    if (*ik_cmd) return cmd::ik(ik);
    if (*id_cmd) return cmd::id(id);
    if (*trial_info) return cmd::trial_info(ti);
    if (*fit) return cmd::fit_polynomials(fp);
    for (int m = 0; m < 3; ++m)
      if (*study_cmd[m]) return cmd::run_study(st, std::get<1>(modes[m]));
    if (*report) return cmd::report(rp);
    if (*check) return cmd::check_derivatives(ck);
    if (*keys) return cmd::study_keys(markdown);
    if (*synth) return cmd::synth(sy);
    if (*demo) return cmd::demo(dm);
  } catch (const sprintsim::InputError& e) {
    std::cerr << "track_sprint: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "track_sprint: internal error: " << e.what() << "\n";
    return 3;
  }
  return 3;
}
