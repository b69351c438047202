// track_sprint: parses the command line (the commands are declared in cli.cpp, run in commands.cpp) and maps
// errors to the exit codes: 0 success,
// 1 computed but not converged or not tracking the data (results written, marked so), 2 bad input or usage, 3 internal error, 130 interrupted.
#include <CLI/CLI.hpp>

#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "cli.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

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
  cmd::Cli c;
  c.help = app.add_subcommand("help", "This help, or a command's")->group("")->allow_extras();
  cmd::add_data_commands(app, c);
  cmd::add_study_commands(app, c);
  cmd::add_synth_commands(app, c);
  app.set_help_all_flag("--help-all", "Print the help of every command and exit");  // after: not inherited
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::Success& e) {  // --help, --help-all, --version
      return app.exit(e);
    } catch (const CLI::ParseError& e) {
      throw sprintsim::InputError(cmd::describe_parse_error(app, e));
    }
    return cmd::dispatch(app, c);
  } catch (const sprintsim::InputError& e) {
    std::cerr << "track_sprint: error: " << sprintsim::text::error_line(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "track_sprint: internal error: " << sprintsim::text::error_line(e.what()) << "\n";
    return 3;
  }
}
