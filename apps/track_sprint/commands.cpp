#include "commands.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <map>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/output_guard.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/model_info.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/muscle/polynomial.hpp"
#include "sprintsim/preprocess/id_tool.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/study/report_runner.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

namespace track_sprint {

using namespace sprintsim;
using Json = nlohmann::ordered_json;  // keys in the order written

namespace {

/// A number given on the command line (or parsed from one): finite, else "OPTION: found nan,
/// expected a finite number".
double check_finite(double v, const std::string& option, const std::string& expected = "a finite number") {
  if (!std::isfinite(v)) throw InputError(option + ": found " + text::format_number(v) + ", expected " + expected);
  return v;
}

/// An optional time option (NaN: not given, as kUnset); when given, finite.
void check_optional_time(double v, const std::string& option) {
  if (!std::isnan(v)) check_finite(v, option, "a finite time [s]");
}

/// NAME=DEGREES options (metres for translations) as coordinate values [rad or m], by name.
std::map<std::string, double> coordinate_values(const model::ModelSpec& spec, const std::string& model_path,
                                                const std::vector<std::string>& values, const std::string& option) {
  std::map<std::string, double> out;
  for (const auto& s : values) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw InputError(option + " " + s + ": expected NAME=DEGREES");
    const std::string name = s.substr(0, eq);
    const double v = text::parse_finite(s.substr(eq + 1), option + " " + s, "value");
    const int c = spec.find_coordinate(name);
    if (c < 0) {
      const auto hint = text::nearest(name, spec.coordinate_names());
      throw InputError(option + " names coordinate '" + name + "', which " + model_path + " does not have" +
                       (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    if (out.count(name)) throw InputError(option + " names coordinate '" + name + "' twice, expected each once");
    out[name] = spec.coordinates[c].motion == model::MotionType::Translational ? v : v * M_PI / 180.0;
  }
  return out;
}

// Ctrl-C (or SIGTERM) during a solve: stop at the next iteration and write the run folder from
// the last iterate; a second signal ends the program at once (the default action), and so does
// the first when no iteration comes within 60 s (preparation, a long factorisation).
std::atomic<bool> g_interrupt{false};
extern "C" void on_interrupt_timeout(int) {
  static const char msg[] = "track_sprint: interrupted: no iteration within 60 s; quitting without the run folder\n";
  [[maybe_unused]] const auto n = write(2, msg, sizeof msg - 1);
  _exit(130);
}
extern "C" void on_interrupt(int sig) {
  g_interrupt.store(true);
  static const char msg[] =
      "\ntrack_sprint: interrupted: stopping at the next iteration to write the run folder (again to quit now)\n";
  [[maybe_unused]] const auto n = write(2, msg, sizeof msg - 1);
  std::signal(sig, SIG_DFL);
  std::signal(SIGALRM, on_interrupt_timeout);
  alarm(60);
}

class HelpFormatter : public CLI::Formatter {
 public:
  std::string make_subcommand(const CLI::App* sub) const override {
    std::string out, line = "  " + sub->get_name();
    for (const CLI::Option* o : sub->get_options()) {
      if (o == sub->get_help_ptr() || o == sub->get_help_all_ptr()) continue;
      const std::string type = o->get_positional() ? "" : o->get_type_name();
      std::string u = o->get_name() + (type.empty() ? "" : " " + type);
      u = (o->get_required() ? u : "[" + u + "]") + (o->get_items_expected_max() > 1 ? "..." : "");
      if (line.size() + u.size() > 96) out += line + "\n", line = "    ";
      line += " " + u;
    }
    std::string text = "      ";
    for (char ch : sub->get_description()) text += ch == '\n' ? std::string("\n      ") : std::string(1, ch);
    return out + line + "\n" + text + "\n";
  }
};

}  // namespace

std::shared_ptr<CLI::Formatter> make_help_formatter() {
  auto f = std::make_shared<HelpFormatter>();
  for (const auto& [k, v] : {std::pair{"Usage", "usage"}, {"SUBCOMMAND", "COMMAND"}, {"OPTIONS", "options"}})
    f->label(k, v);
  f->column_width(40);
  return f;
}

int print_help(const CLI::App& app, const std::vector<std::string>& topic) {
  const CLI::App* sub = nullptr;
  for (const CLI::App* s : app.get_subcommands({}))
    if (!topic.empty() && s->get_name() == topic[0] && !s->get_group().empty()) sub = s;
  if (!topic.empty() && !sub)
    throw InputError("help: unknown command '" + topic[0] + "' (track_sprint --help lists them)");
  const CLI::App& of = sub ? *sub : app;
  std::cout << of.get_formatter()->make_help(&of, sub ? "track_sprint " + of.get_name() : of.get_name(),
                                             CLI::AppFormatMode::Normal);
  return 0;
}

std::string describe_parse_error(const CLI::App& app, const CLI::ParseError& e) {
  std::vector<std::string> names;
  for (const CLI::App* s : app.get_subcommands({}))
    if (!s->get_group().empty()) names.push_back(s->get_name());
  if (app.get_subcommands().empty()) {
    const auto rest = app.remaining();
    if (rest.empty()) return "no command given (try track_sprint --help)";
    const auto hint = text::nearest(rest[0], names);
    return "unknown command '" + rest[0] + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
           "; expected one of " + CLI::detail::join(names, ", ");
  }
  const CLI::App& sub = *app.get_subcommands().front();
  const std::string c = sub.get_name(), what = e.what();
  std::vector<std::string> longs;
  for (const CLI::Option* o : sub.get_options())
    for (const auto& n : o->get_lnames()) longs.push_back(n);
  // An unknown option first: a misspelt option is likely the one reported missing.
  for (const auto& arg : app.remaining(true)) {
    if (arg.size() < 2 || arg[0] != '-') return c + ": unexpected argument '" + arg + "'";
    const std::string opt = arg.substr(0, arg.find('='));
    const auto k = opt.find_first_not_of('-');
    const auto hint = k == std::string::npos ? "" : text::nearest(opt.substr(k), longs);
    return c + ": unknown option " + opt + (hint.empty() ? "" : " (did you mean --" + hint + "?)");
  }
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && what.find(" missing") != std::string::npos)
    return c + ": option " + what.substr(0, what.find(':')) + " needs a value";
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && what.find("At Most 1 required") != std::string::npos)
    return c + ": option " + what.substr(0, what.find(':')) + " given more than once, expected it once";
  if (what.find("disallowed flag override") != std::string::npos)
    return c + ": option --" + what.substr(0, what.find(' ')) + " takes no value (a flag: give it or leave it out)";
  if (dynamic_cast<const CLI::RequiredError*>(&e))
    for (const CLI::Option* o : sub.get_options())
      if (o->get_required() && o->count() == 0)
        return o->get_positional()
                   ? c + ": expected one " + o->get_description() + " (track_sprint " + c + " " + o->get_name() + ")"
                   : c + ": option " + o->get_name() + " is required (see track_sprint " + c + " --help)";
  return c + ": " + what + " (see track_sprint " + c + " --help)";  // a value CLI11 cannot convert, ...
}

int model_info(const ModelInfoArgs& a) {
  const auto spec = model::read_osim(a.model);
  std::cout << (a.json ? model::model_summary_json(spec) + "\n" : model::model_summary_text(spec));
  return 0;
}

int ik(const IkArgs& a) {
  OutputGuard guard;
  guard.add_input(a.model, "--model");
  guard.add_input(a.markers, "--markers");
  guard.add_input(a.weights, "--weights");
  guard.check_output(a.output, "--output");
  guard.check_output(a.marker_errors, "--marker-errors");
  check_finite(a.tool.start_time, "ik: --start", "a finite time [s]");
  check_finite(a.tool.end_time, "ik: --end", "a finite time [s]");
  const model::Multibody mb(model::read_osim(a.model));
  const auto data = trial::read_trc(a.markers);
  auto o = a.tool;
  o.locks = coordinate_values(mb.spec(), a.model, a.locks, "ik: --lock");
  if (!a.weights.empty()) o.weights = preprocess::read_marker_weights(a.weights, &o.weights_exclusive);
  o.progress = &std::cerr;
  auto r = preprocess::run_inverse_kinematics(mb, data, o);
  const int frames = static_cast<int>(r.motion.time.size());
  if (r.frames_not_converged)
    r.motion.name = "Coordinates (NOT CONVERGED in " + std::to_string(r.frames_not_converged) + " frames)";
  trial::write_storage(a.output, r.motion);
  if (!a.marker_errors.empty()) trial::write_storage(a.marker_errors, r.marker_errors);
  const double mean_rms = r.marker_errors.data.col(1).mean(), max_err = r.marker_errors.data.col(2).maxCoeff();
  if (a.json)
    std::cout << Json{{"output", a.output},
                      {"frames", frames},
                      {"markers_used", r.markers_used.size()},
                      {"marker_error_rms_mean", mean_rms},
                      {"marker_error_max", max_err},
                      {"frames_not_converged", r.frames_not_converged}}
                     .dump()
              << "\n";
  else
    std::printf("ik: %d frames, %zu markers, marker RMS error mean %.1f mm, max %.1f mm -> %s\n", frames,
                r.markers_used.size(), 1000 * mean_rms, 1000 * max_err, a.output.c_str());
  if (r.frames_not_converged)
    std::cerr << "ik: " << r.frames_not_converged << " of " << frames
              << " frames did not converge (still moving after the solver's iteration limit); their poses are the "
                 "last iterate and the motion file's name says NOT CONVERGED\n";
  return r.frames_not_converged ? 1 : 0;
}

int id(const IdArgs& a) {
  if (!(a.cutoff == -1 || (std::isfinite(a.cutoff) && a.cutoff > 0)))
    throw InputError("id: --cutoff " + text::format_number(a.cutoff) +
                     ", expected a finite cut-off > 0 [Hz] or -1 (no filter)");
  check_optional_time(a.start, "id: --start");
  check_optional_time(a.end, "id: --end");
  OutputGuard guard;
  guard.add_input(a.model, "--model");
  guard.add_input(a.kinematics, "--kinematics");
  guard.add_input(a.loads, "--loads");
  trial::ExternalLoadsSpec loads;
  if (!a.loads.empty()) {
    loads = trial::read_external_loads(a.loads);
    if (loads.datafile.empty()) throw InputError(a.loads + ": <datafile> is empty, expected the GRF .mot");
    guard.add_input(loads.datafile, "the GRF data file of " + a.loads);
  }
  guard.check_output(a.output, "--output");
  preprocess::IdToolOptions o;
  o.cutoff_hz = a.cutoff;
  const model::Multibody mb(model::read_osim(a.model));
  const auto k = trial::read_storage(a.kinematics);
  trial::Table grf;
  if (!a.loads.empty()) grf = trial::read_storage(loads.datafile);
  const bool have_loads = !a.loads.empty();
  const auto tau =
      preprocess::run_inverse_dynamics(mb, k, have_loads ? &loads : nullptr, have_loads ? &grf : nullptr, o);
  if (!tau.data.allFinite())  // no NaN reaches a result file, whatever the data did to the ID
    throw InputError(a.kinematics + ": the inverse dynamics of these data is not finite (missing values in the "
                     "kinematics or GRF inside the window?); nothing written");
  trial::write_storage(a.output, tau);
  preprocess::GrfOffsetScan scan;
  if (a.scan_grf_offset.empty() && (!std::isnan(a.start) || !std::isnan(a.end)))
    throw InputError("id: --start and --end set the window of --scan-grf-offset, which is not given (the ID runs "
                     "over the whole file)");
  if (!a.scan_grf_offset.empty()) {
    if (!have_loads) throw InputError("id --scan-grf-offset: needs --loads (the GRF to shift)");
    const std::string& v = a.scan_grf_offset;
    const auto colon = v.find(':');
    const double mx =
        text::parse_finite(v.substr(0, colon), "--scan-grf-offset", "largest offset [s] (MAX or MAX:STEP)");
    const double step = colon == std::string::npos
                            ? 0.001
                            : text::parse_finite(v.substr(colon + 1), "--scan-grf-offset", "step [s] (MAX:STEP)");
    if (std::isnan(a.start) != std::isnan(a.end) || (!std::isnan(a.end) && !(a.end > a.start)))
      throw InputError("id --scan-grf-offset: --start and --end go together, with end > start; found start " +
                       (std::isnan(a.start) ? "-" : text::format_number(a.start)) + ", end " +
                       (std::isnan(a.end) ? "-" : text::format_number(a.end)));
    scan = preprocess::scan_grf_offset(mb, k, loads, grf, o, mx, step, std::isnan(a.start) ? 0.0 : a.start,
                                       std::isnan(a.end) ? 0.0 : a.end);
  }
  if (a.json) {
    Json j{{"output", a.output}, {"rows", tau.time.size()}, {"columns", tau.labels.size()}};
    if (scan.best >= 0) {
      Json rows = Json::array();
      for (const auto& row : scan.rows)
        rows.push_back({{"offset_s", row.offset},
                        {"force_rms_n", row.force_rms},
                        {"moment_rms_nm", row.moment_rms},
                        {"frames", row.frames}});
      j["grf_offset_scan"] = {{"best_offset_s", scan.rows[static_cast<size_t>(scan.best)].offset},
                              {"body_weight_n", scan.body_weight},
                              {"rows", rows}};
    }
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::printf("id: %d rows x %zu generalized forces -> %s\n", static_cast<int>(tau.time.size()), tau.labels.size(),
              a.output.c_str());
  if (scan.best < 0) return 0;
  std::printf("GRF time offset scan (the GRF record delayed by the offset; pelvis residual RMS):\n");
  std::printf("  %10s %12s %10s %14s %7s\n", "offset [s]", "force [N]", "[BW]", "moment [N m]", "frames");
  for (size_t r = 0; r < scan.rows.size(); ++r) {
    const auto& row = scan.rows[r];
    std::printf("  %10.4f %12.1f %10.3f %14.1f %7d%s\n", row.offset, row.force_rms, row.force_rms / scan.body_weight,
                row.moment_rms, row.frames, static_cast<int>(r) == scan.best ? "  <- smallest force residual" : "");
  }
  const double best = scan.rows[static_cast<size_t>(scan.best)].offset;
  std::printf("smallest pelvis force residual at offset %.4f s: in a study, trial.grf_time_offset = %.4f\n", best,
              best);
  return 0;
}

int trial_info(const TrialInfoArgs& a) {
  if (a.foot != "r" && a.foot != "l") throw InputError("trial-info: --foot " + a.foot + ", expected r or l");
  check_finite(a.threshold, "trial-info: --threshold", "a finite force [N]");
  if (a.search_frames < 0 || a.search_frames > 1000000)
    throw InputError("trial-info: --search-frames " + std::to_string(a.search_frames) +
                     ", expected an integer in [0, 1000000]");
  std::cout << preprocess::trial_info(a.loads, a.kinematics, a.foot, a.json, a.threshold, a.search_frames);
  return 0;
}

int fit_polynomials(const FitPolynomialsArgs& a) {
  preprocess::check_polynomial_fit_options(a.fit, "fit-polynomials: --", true);
  if (!(std::isfinite(a.strength_scale) && a.strength_scale > 0))
    throw InputError("fit-polynomials: --strength-scale " + text::format_number(a.strength_scale) +
                     ", expected a finite multiplier > 0");
  OutputGuard guard;
  guard.add_input(a.model, "--model");
  guard.check_output(a.output, "--output");
  guard.check_output(a.report, "--report");
  const model::Multibody mb(model::read_osim(a.model));
  if (mb.spec().muscles.empty()) throw InputError(a.model + ": the model has no muscles to fit");
  const auto pose = coordinate_values(mb.spec(), a.model, a.poses, "fit-polynomials: --pose");
  std::cerr << "fit-polynomials: sampling " << a.fit.samples + a.fit.validation_samples << " poses of "
            << mb.spec().muscles.size() << " muscles...\n";
  const auto r = [&] {
    try {
      return preprocess::fit_muscle_polynomials(mb, a.fit);
    } catch (const InputError& e) {  // a muscle path the fit cannot use: name the model
      if (std::string(e.what()).find(a.model) != std::string::npos) throw;
      throw InputError(a.model + ": " + e.what());
    }
  }();
  muscle::write_polynomials(a.output, r.polynomials);
  if (!a.report.empty()) text::write_file_atomic(a.report, r.report);
  std::cout << r.report << "written: " << a.output << "\n";
  const auto set = preprocess::make_muscle_set(mb.spec(), r.polynomials, a.strength_scale);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(mb.nq());
  for (const auto& [name, v] : pose) q[mb.spec().find_coordinate(name)] = v;
  const auto cap = muscle::calc_moment_capacity(set, q);
  std::printf("maximal isometric moment capacity (a = 1, strength scale %.3g) [N m]:\n", a.strength_scale);
  for (int c = 0; c < mb.nq(); ++c)
    if (cap(c, 0) != 0 || cap(c, 1) != 0)
      std::printf("  %-20s %+9.1f  %+9.1f\n", mb.spec().coordinates[c].name.c_str(), cap(c, 0), cap(c, 1));
  return 0;
}

int run_study(const StudyArgs& a, study::StudyMode mode) {
  const auto s = study::read_study(a.study, a.overrides);
  auto o = a.run;
  o.progress = &std::cerr;
  o.live = isatty(fileno(stderr)) != 0;
  o.interrupt = &g_interrupt;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto r = study::run_study(s, mode, o);
  alarm(0);  // the run folder is written
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::cout << r.summary_table;
  if (!a.no_report) {
    // The figures are a convenience on top of the written results: a report that cannot be
    // made is a warning, not a failed run.
    const auto rep = study::run_report(r.output);
    if (!rep.started || rep.exit_status != 0)
      std::cerr << "track_sprint: warning: the report was not written ("
                << (rep.started ? "exit " + std::to_string(rep.exit_status) : rep.message) << "); the results are in "
                << r.output << "; retry with: track_sprint report " << r.output << "\n";
  }
  if (r.converged && !r.tracks_data)
    std::cerr << "track_sprint: the solve converged but does not track the data (the failing checks above, "
                 "summary.json \"verdict\"); exit 1\n";
  return r.interrupted ? 130 : r.tracks_data ? 0 : 1;
}

int diagnose(const DiagnoseArgs& a) {
  const auto s = study::read_study(a.study, a.overrides);
  auto o = a.options;
  o.candidates = a.candidates;  // the options are checked by diagnosis::diagnose
  o.progress = &std::cerr;
  o.interrupt = &g_interrupt;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto r = diagnosis::diagnose(s, o);
  alarm(0);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::cout << "diagnosis: " << r.verdict << "\n";
  for (const auto& c : r.candidates)
    std::cout << "  " << c.rank << ". " << c.effect << "." << c.parameter << ": predicted decrease " << c.prediction.decrease
              << (c.resolved ? ", estimate " + std::to_string(c.estimate) + " " + c.unit : std::string())
              << (c.accepted ? " (accepted)" : "") << "\n";
  if (r.verdict != "baseline not converged" && r.verdict != "interrupted") {
    const auto fig = study::run_python_module("sprintsim.diagnosis_figures", {o.output});
    if (!fig.started || fig.exit_status != 0)
      std::cerr << "track_sprint: warning: the diagnosis figures were not drawn ("
                << (fig.started ? "exit " + std::to_string(fig.exit_status) : fig.message) << "); the tables are in "
                << o.output << "/diagnosis.md\n";
  }
  std::cout << "details: " << o.output << "/diagnosis.md\n";
  return r.verdict == "interrupted" ? 130 : r.baseline_converged ? 0 : 1;
}

int report(const ReportArgs& a) {
  const auto r = study::run_report(a.run, a.output);
  if (!r.started) throw InputError(r.message);
  return r.exit_status == 0 ? 0 : r.exit_status == 2 ? 2 : 3;
}

int check_derivatives(const CheckArgs& a) {
  auto o = a.check;
  o.progress = &std::cerr;
  const auto s = study::read_study(a.study, a.overrides);
  study::check_study_inputs(s);
  const auto r = study::check_study_derivatives(s, o);
  std::printf("NLP: %d variables, %d constraints, %zu Jacobian and %zu Hessian entries\n", r.variables, r.constraints,
              r.jacobian_entries, r.hessian_entries);
  std::printf("initial guess, largest scaled constraint violation per group:\n");
  for (const auto& v : r.violations) std::printf("  %-24s %10.3e  at %s\n", v.group.c_str(), v.violation, v.at.c_str());
  if (r.entries) {
    std::printf("entry by entry: gradient %.2e, Jacobian %.2e, Hessian %.2e, entries outside the patterns %d\n",
                r.gradient_error, r.jacobian_error, r.hessian_error, r.structure_violations);
    if (!r.worst_name.empty()) std::printf("largest error at %s: %s\n", r.worst.c_str(), r.worst_name.c_str());
  } else {
    std::printf("along %d random directions: gradient %.2e, Jacobian %.2e (worst row %s), "
                "Hessian %.2e (worst row %s)\n",
                r.directions, r.gradient_error, r.jacobian_error, r.worst_jacobian_row.c_str(), r.hessian_error,
                r.worst_hessian_row.c_str());
  }
  return r.passed ? 0 : 1;
}

int study_keys(bool markdown) {
  std::cout << study::study_keys_help(markdown);
  return 0;
}

int synth(const SynthArgs& a) {
  auto o = a.synth;
  synth::sprint_phase(o.phase);  // a bad phase fails before anything is written
  if (!(a.seed >= 0 && a.seed == std::floor(a.seed) && a.seed < 1.8e19))
    throw InputError("synth: --seed must be a non-negative integer, found " + text::format_number(a.seed));
  o.seed = static_cast<std::uint64_t>(a.seed);
  for (const auto& [name, v] : {std::pair{"--intervals", o.intervals}, {"--tracking-intervals", o.tracking_intervals}})
    if (v < 1)
      throw InputError(std::string("synth: ") + name + " must be a positive integer, found " + std::to_string(v));
  if (o.model.empty()) o.model = synth::find_bundled_model("sprintsim_sprinter.osim");
  if (!a.effects.empty()) synth::read_effects_file(a.effects, o);
  const auto r = synth::synth_trial(o, &std::cerr);
  std::cout << "synthetic " << o.phase << " trial in " << r.folder
            << (r.converged ? "" : "  (truth solve NOT CONVERGED: " + r.status + ")") << "\n  speed " << r.speed
            << " m/s, contact " << r.contact_time << " s, flight " << r.flight_time << " s, step " << r.step_length
            << " m\n  COM vertical rate at touchdown " << r.com_rate_touchdown << " m/s, at take-off "
            << r.com_rate_takeoff << " m/s\n  peak vertical GRF " << r.peak_vertical_bw << " BW, braking "
            << r.peak_braking_bw << " BW, propulsive " << r.peak_propulsive_bw << " BW\n";
  for (const auto& f : r.in_range_failures) std::cout << "  outside the published range: " << f << "\n";
  for (const auto& f : r.files) std::cout << "  wrote " << f << "\n";
  return r.converged ? 0 : 1;
}

int demo(const synth::DemoOptions& options) {
  const auto r = synth::run_demo(options);
  std::cout << r.model_summary;
  std::cout << "demo trial written: " << r.trial.markers << ", " << r.trial.grf_mot << ", " << r.trial.grf_xml << "\n";
  std::printf("ik: %d frames, marker RMS error mean %.3f mm; largest difference from the true motion %.2e (deg or m)\n",
              r.ik_frames, 1000 * r.marker_error_rms_mean, r.truth_max_difference);
  std::printf("id: %d rows x %zu generalized forces -> %s\n", r.id_rows, r.force_labels.size(), r.id_forces.c_str());
  for (size_t c = 0; c < r.force_labels.size(); ++c)
    std::printf("  %-22s peak |tau| %9.1f\n", r.force_labels[c].c_str(), r.peak_forces[c]);
  return r.ik_frames_not_converged ? 1 : 0;
}

}  // namespace track_sprint
