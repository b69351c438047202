#pragma once
/// The run folder's report (Markdown with PNG figures, python/sprintsim/report.py), made by
/// running the Python module `sprintsim.report` in a child process: the figures need pandas and
/// matplotlib, which the C++ library does not link.
#include <string>
#include <vector>

namespace sprintsim::study {

struct ReportResult {
  bool started = false;  ///< false: the interpreter could not be started; `message` says what is needed
  /// The module's exit status: 0 written, 2 bad input (it printed why), anything else a failure;
  /// 3 when it ended on a signal.
  int exit_status = 0;
  std::string python;   ///< the interpreter run
  std::string message;  ///< why it was not started (empty otherwise)
};

/// Runs `PYTHON -m sprintsim.report RUN [--output DIR]` and waits for it. PYTHON is
/// $SPRINTSIM_PYTHON, else the interpreter the build was configured with; the build tree's module
/// path is put before $PYTHONPATH and matplotlib draws without a display (MPLBACKEND=Agg). The
/// module writes to this process's stdout and stderr (flushed first, so the order is kept).
/// Throws InputError "report: RUN is not a run folder (no summary.json)" before starting anything.
ReportResult run_report(const std::string& run, const std::string& output = "");

/// Runs `PYTHON -m MODULE ARGS...` the same way (e.g. sprintsim.diagnosis_figures DIR).
ReportResult run_python_module(const std::string& module, const std::vector<std::string>& args);

}  // namespace sprintsim::study
