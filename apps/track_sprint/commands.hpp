#pragma once
// track_sprint's commands: main.cpp parses the options into these structs (into the library's own
// option structs where there is one) and calls the function of the command, which calls the
// library and prints the results. Each returns the exit status (0 success, 1 computed but not
// converged, 2 bad input reported by a child, 3 failure, 130 interrupted) and throws
// sprintsim::InputError for bad input.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "sprintsim/study/check_study.hpp"
#include "sprintsim/diagnosis/diagnosis.hpp"
#include "sprintsim/study/study.hpp"
#include "sprintsim/synth/demo_run.hpp"
#include "sprintsim/synth/synth.hpp"

namespace CLI {
class App;
class Formatter;
class ParseError;
}  // namespace CLI

namespace track_sprint {

constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

struct ModelInfoArgs {
  std::string model;
  bool json = false;
};
int model_info(const ModelInfoArgs& args);

struct IkArgs {
  std::string model, markers, output, weights, marker_errors;
  std::vector<std::string> locks;     ///< NAME=DEGREES (metres for translations)
  sprintsim::preprocess::IkToolOptions tool;  ///< start_time and end_time from the options
  bool json = false;
};
int ik(const IkArgs& args);

struct IdArgs {
  std::string model, kinematics, loads, output;
  std::string scan_grf_offset;       ///< MAX[:STEP] [s]; "" : no scan
  double cutoff = -1;                ///< [Hz]
  double start = kUnset, end = kUnset;  ///< the scan's window [s]
  bool json = false;
};
int id(const IdArgs& args);

struct TrialInfoArgs {
  std::string loads, kinematics, foot = "r";
  double threshold = 20;  ///< [N]
  int search_frames = 50;
  bool json = false;
};
int trial_info(const TrialInfoArgs& args);

struct FitPolynomialsArgs {
  std::string model, output, report;
  sprintsim::preprocess::PolynomialFitOptions fit;
  double strength_scale = 2;
  std::vector<std::string> poses;  ///< NAME=DEGREES
};
int fit_polynomials(const FitPolynomialsArgs& args);

/// track, calibrate and validate.
struct StudyArgs {
  std::string study;
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
  sprintsim::study::RunOptions run;    ///< output, force, parameters from the options
  bool no_report = false;
};
int run_study(const StudyArgs& args, sprintsim::study::StudyMode mode);

/// diagnose: the gap diagnosis of a one-trial study.
struct DiagnoseArgs {
  std::string study;
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
  std::vector<std::string> candidates;  ///< --candidates NAME,...
  sprintsim::diagnosis::DiagnoseOptions options;
};
int diagnose(const DiagnoseArgs& args);

struct ReportArgs {
  std::string run, output;
};
int report(const ReportArgs& args);

struct CheckArgs {
  std::string study;
  std::vector<std::string> overrides;
  sprintsim::study::CheckOptions check;
};
int check_derivatives(const CheckArgs& args);

int study_keys(bool markdown);

struct SynthArgs {
  sprintsim::synth::SynthOptions synth;
  std::string effects;  ///< --effects FILE.toml
  double seed = 1;  ///< checked to be an integer ≥ 0
};
int synth(const SynthArgs& args);

int demo(const sprintsim::synth::DemoOptions& options);

/// The help's wording: lower-case labels, and each command listed with its synopsis (required
/// options bare, others in brackets, "..." where repeatable) above its description.
std::shared_ptr<CLI::Formatter> make_help_formatter();
/// `track_sprint help [COMMAND]`: the top-level help, or the command's, on stdout; 0.
int print_help(const CLI::App& app, const std::vector<std::string>& topic);
/// A CLI11 parse error as one line in the library's style ("ik: unknown option --modle (did you
/// mean --model?)", "ik: option --markers is required ..."), with "did you mean" hints.
std::string describe_parse_error(const CLI::App& app, const CLI::ParseError& error);

}  // namespace track_sprint
