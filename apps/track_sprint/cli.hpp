#pragma once
// track_sprint's command-line interface: every command's options (CLI11) in one struct, the
// functions that declare them, and the dispatch to commands.hpp.
#include <CLI/CLI.hpp>

#include <tuple>

#include "commands.hpp"

namespace track_sprint {

/// Every command's options and its subcommand, filled by the add_* functions below.
struct Cli {
  ModelInfoArgs mi;
  IkArgs ik;
  IdArgs id;
  TrialInfoArgs ti;
  FitPolynomialsArgs fp;
  StudyArgs st;
  DiagnoseArgs dg;
  ReportArgs rp;
  CheckArgs ck;
  SynthArgs sy;
  sprintsim::synth::DemoOptions dm;
  bool markdown = false;
  CLI::App *help = nullptr, *model_info = nullptr, *ik_cmd = nullptr, *id_cmd = nullptr, *trial_info = nullptr,
           *fit = nullptr, *report = nullptr, *check = nullptr, *keys = nullptr, *synth = nullptr, *demo = nullptr,
           *diagnose = nullptr;
  CLI::App* study_cmd[3] = {nullptr, nullptr, nullptr};
};

extern const std::tuple<const char*, sprintsim::study::StudyMode, const char*> kStudyModes[3];

/// The data commands: model-info, ik, id, trial-info, fit-polynomials.
void add_data_commands(CLI::App& app, Cli& c);
/// The study commands: track, calibrate, validate, report, check-derivatives, study-keys.
void add_study_commands(CLI::App& app, Cli& c);
/// The synthetic data: synth and demo.
void add_synth_commands(CLI::App& app, Cli& c);
/// The chosen command's exit status.
int dispatch(const CLI::App& app, const Cli& c);

}  // namespace track_sprint
