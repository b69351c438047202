#include "sprintsim/study/report_runner.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <vector>

#include "sprintsim/core/error.hpp"

extern char** environ;

// Given by CMakeLists.txt for this file only: the interpreter found at configure time and the
// source and build trees' Python module folders (':'-separated).
#ifndef SPRINTSIM_REPORT_PYTHON
#define SPRINTSIM_REPORT_PYTHON "python3"
#endif
#ifndef SPRINTSIM_REPORT_PYTHONPATH
#define SPRINTSIM_REPORT_PYTHONPATH ""
#endif

namespace sprintsim::study {

ReportResult run_report(const std::string& run, const std::string& output) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(std::filesystem::path(run) / "summary.json", ec))
    throw InputError("report: " + run + " is not a run folder (no summary.json)");
  std::vector<std::string> args{run};
  if (!output.empty()) args.insert(args.end(), {"--output", output});
  return run_python_module("sprintsim.report", args);
}

ReportResult run_python_module(const std::string& module, const std::vector<std::string>& module_args) {
  ReportResult r;
  const char* python = std::getenv("SPRINTSIM_PYTHON");
  r.python = python && *python ? python : SPRINTSIM_REPORT_PYTHON;
  std::vector<std::string> args{r.python, "-m", module};
  args.insert(args.end(), module_args.begin(), module_args.end());
  // The child's environment: ours with the module path in front of PYTHONPATH and no display.
  std::string path = SPRINTSIM_REPORT_PYTHONPATH;
  const char* old = std::getenv("PYTHONPATH");
  if (old && *old) path += (path.empty() ? "" : ":") + std::string(old);
  std::vector<std::string> env{"PYTHONPATH=" + path, "MPLBACKEND=Agg"};
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "PYTHONPATH=", 11) != 0 && std::strncmp(*e, "MPLBACKEND=", 11) != 0) env.emplace_back(*e);
  std::vector<char*> argv, envp;
  for (auto& a : args) argv.push_back(a.data());
  for (auto& e : env) envp.push_back(e.data());
  argv.push_back(nullptr);
  envp.push_back(nullptr);
  std::cout.flush();  // the module writes to the same stdout and stderr: keep the order
  std::cerr.flush();
  std::fflush(nullptr);
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), envp.data());
  if (err != 0) {
    r.message = "report: cannot run " + r.python + " (" + std::strerror(err) +
                "): the report needs Python 3 with sprintsim, pandas and matplotlib (scripts/setup.sh installs "
                "them into .venv; set SPRINTSIM_PYTHON to another interpreter)";
    return r;
  }
  r.started = true;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      r.exit_status = 3;
      return r;
    }
  r.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 3;
  return r;
}

}  // namespace sprintsim::study
