#include "sprintsim/study/study.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <sstream>

#include "sprintsim/analysis/run_folder.hpp"
#include "sprintsim/analysis/solution_file.hpp"
#include "sprintsim/analysis/solver_diagnostics.hpp"
#include "run_checks.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/output_guard.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/trial/external_loads.hpp"

namespace sprintsim::study {

namespace {

bool exists(const std::string& p) {
  struct stat s {};
  return stat(p.c_str(), &s) == 0;
}

void make_output_folder(const std::string& dir, bool force) {
  check_folder_writable(dir, "the run folder");
  struct stat s {};
  if (stat(dir.c_str(), &s) == 0) {
    if (!S_ISDIR(s.st_mode)) throw InputError("output " + dir + " exists and is not a folder");
    if (!force && exists(dir + "/summary.json"))
      throw InputError("output folder " + dir + " already holds a run (summary.json); use --force to replace it");
  } else {
    std::string part;
    for (const auto& p : text::split(dir, '/')) {
      part += (part.empty() && dir[0] != '/' ? "" : "/") + p;
      if (!p.empty()) mkdir(part.c_str(), 0755);
    }
    if (stat(dir.c_str(), &s) != 0) throw InputError("cannot create the output folder " + dir);
  }
  if (access(dir.c_str(), W_OK) != 0) throw InputError("output folder " + dir + " is not writable");
}

/// One progress line: iteration, objective, primal and dual infeasibility, elapsed time.
std::string progress_line(const nlp::IterationInfo& it) {
  std::ostringstream s;
  s << std::setw(5) << it.iteration << "  " << std::scientific << std::setprecision(4) << std::setw(11)
    << it.objective << "  " << std::setw(9) << std::setprecision(2) << it.infeasibility << "  " << std::setw(9)
    << it.dual_infeasibility << "  " << std::fixed << std::setprecision(1) << std::setw(7) << it.elapsed_s << " s";
  return s.str();
}

/// solver_log.txt after the iterations: the status, the largest scaled violation per
/// constraint group (the units of Ipopt's inf_pr) and every series on a bound (eq. 108).
void log_diagnostics(std::ostream& o, const std::string& status, const std::vector<analysis::GroupViolation>& violations,
                     const std::vector<analysis::ActiveBound>& on_bounds) {
  o << "status: " << status << "\n";
  o << "largest scaled constraint violation per group:\n";
  for (const auto& v : violations)
    o << "  " << std::left << std::setw(24) << v.group << std::right << std::scientific << std::setprecision(3) << v.violation
      << "  at " << v.at << "\n";
  o << "variables on a bound (within 1e-4 of the half-range), by series:";
  if (on_bounds.empty()) o << " none";
  o << "\n";
  for (const auto& b : on_bounds) {
    o << "  " << std::left << std::setw(44) << b.series << std::right << (b.upper ? " upper" : " lower");
    if (!b.nodes.empty()) {
      o << " at " << b.nodes.size() << " node" << (b.nodes.size() > 1 ? "s:" : ":");
      for (const int n : b.nodes) o << " " << n;
    }
    o << "\n";
  }
}

/// The folder part of `path` ("." when it has none).
std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
}

const char* mode_name(StudyMode m) {
  return m == StudyMode::Track ? "track" : m == StudyMode::Calibrate ? "calibrate" : "validate";
}

}  // namespace

/// A run writes its own files into the run folder (with --force over earlier ones): none of
/// them may be a file the study reads. Checked by identity of the folder and the file name the
/// run would write (study.toml, solution.csv, parameters.toml, ..., and each trial's NAME_*).
void check_run_folder_inputs(const Study& s, const std::string& run_folder, const std::string& parameters) {
  FileId folder;
  if (!find_file_id(run_folder, &folder)) return;  // a new folder holds no inputs
  std::vector<std::pair<std::string, std::string>> inputs{
      {s.file, "the study file"},           {s.model, "model.file"},         {s.polynomials, "model.polynomials"},
      {s.contact_layout, "contact.layout"}, {parameters, "--parameters"}};
  for (const auto& w : s.warm_start) inputs.push_back({w, "solver.warm_start"});
  for (size_t i = 0; i < s.trials.size(); ++i) {
    const auto& t = s.trials[i];
    const std::string key = "trial." + std::to_string(i);
    inputs.push_back({t.kinematics, key + ".kinematics"});
    inputs.push_back({t.markers, key + ".markers"});
    inputs.push_back({t.loads, key + ".loads"});
    for (const auto& e : t.emg) inputs.push_back({e, key + ".emg"});
    FileId loads_id;
    if (find_file_id(t.loads, &loads_id)) {
      const auto loads = trial::read_external_loads(t.loads);
      inputs.push_back({loads.datafile, "the GRF data file of " + key + ".loads"});
    }
  }
  static const char* kRunFiles[] = {"study.toml",       "summary.json",       "solution.csv",
                                    "solver_log.txt",   "parameters.toml",    "contact_layout.xml",
                                    "polynomials.txt",  "polynomials_report.txt"};
  for (const auto& [path, what] : inputs) {
    FileId dir;
    if (path.empty() || !find_file_id(folder_of(path), &dir) || !(dir == folder)) continue;
    const std::string name = path.substr(path.find_last_of('/') + 1);
    bool written = false;
    for (const char* f : kRunFiles) written = written || name == f;
    for (const auto& t : s.trials) written = written || text::starts_with(name, t.name + "_");
    if (written)
      throw InputError(path + ": " + what + " is in the run folder " + run_folder +
                       ", where the run writes a file of that name; expected inputs outside the run folder (or "
                       "choose another --output)");
  }
}

/// The study's own checks done at the edge: each trial's name becomes part of the run folder's
/// file names (one plain name, never a path), and every file it names is a regular file (a FIFO
/// or device named as a data file never blocks or floods a reader).
void check_study_inputs(const Study& s) {
  const std::string& file = s.file;
  check_input_file(s.model, "model file (model.file of " + file + ")");
  check_input_file(s.polynomials, "polynomial file (model.polynomials of " + file + ")");
  check_input_file(s.contact_layout, "contact layout file (contact.layout of " + file + ")");
  for (const auto& w : s.warm_start) check_input_file(w, "solution file (solver.warm_start of " + file + ")");
  for (size_t i = 0; i < s.trials.size(); ++i) {
    const auto& t = s.trials[i];
    const std::string key = "trial." + std::to_string(i);
    check_path_component(t.name, file + ": " + key + ".name");
    check_input_file(t.kinematics, "kinematics file (" + key + ".kinematics of " + file + ")");
    check_input_file(t.markers, "marker file (" + key + ".markers of " + file + ")");
    check_input_file(t.loads, "external loads file (" + key + ".loads of " + file + ")");
    for (const auto& e : t.emg) check_input_file(e, "EMG file (" + key + ".emg of " + file + ")");
  }
}

std::vector<SolverStage> solve_stages(const Study& study) {
  if (!study.stages.empty()) return study.stages;
  SolverStage one;
  one.stop_at_infeasibility = study.stop_at_infeasibility;
  if (study.continuation == "auto" && study.warm_start.empty() && study.hessian == "differenced" &&
      study.stop_at_infeasibility <= 0) {
    // δ_w ≥ 1e6 (the default) on the scaled problem, whose objective is of order 1-10: the step
    // is a gradient step shortened a millionfold, and each such iteration costs several
    // factorisations.
    one.stop_at_regularization = study.damped_regularization;
  }
  return {one};
}

std::vector<SolverStage> continuation_stages(const Study& study) {
  SolverStage gn;
  gn.hessian = "gauss-newton";
  gn.max_iterations = 300;
  gn.stop_at_infeasibility = 0.05;
  SolverStage exact;
  exact.hessian = "differenced";
  if (study.solver.mu_strategy == "adaptive") exact.mu_strategy = "monotone";
  for (const auto& [k, v] : {std::pair{"mu_init", "1e-4"}, {"bound_push", "1e-8"}, {"bound_frac", "1e-8"}})
    if (!study.solver.ipopt.count(k)) exact.ipopt[k] = v;
  return {gn, exact};
}

RunResult run_study(const Study& study, StudyMode mode, const RunOptions& ro) {
  const auto t_start = std::chrono::steady_clock::now();
  std::ostream* log = ro.progress;
  const std::string out = ro.output.empty() ? study.output : ro.output;
  // Checked before anything is written: every file the study reads, and the run folder's names.
  check_input_file(ro.parameters, "calibration's parameters file (--parameters)");
  check_study_inputs(study);
  check_run_folder_inputs(study, out, ro.parameters);
  make_output_folder(out, ro.force);
  text::write_file_atomic(out + "/study.toml", study.text);
  PreparedStudy ps = prepare_study(study, mode, ro, out);
  const auto& P = *ps.problem;
  const auto scaled = nlp::ScaledNlp::from_bounds(P, P.row_scale());
  std::ostringstream progress_log;
  const std::string header = " iter    objective     inf_pr     inf_du    elapsed";
  // The stages of a continuation (solver.stage), or one solve with the solver's settings.
  std::vector<SolverStage> stages = solve_stages(study);
  bool interrupted = false;
  nlp::SolveResult res;
  std::vector<analysis::StageRecord> records;
  for (size_t k = 0; k < stages.size() && !interrupted; ++k) {
    const SolverStage stage = stages[k];
    nlp::SolverOptions so = study.solver;
    for (const auto& [key, v] : stage.ipopt) so.ipopt[key] = v;
    // solver.max_iterations caps every stage (so `--set solver.max_iterations=N` limits a staged study too).
    if (stage.max_iterations >= 0) so.max_iterations = std::min(stage.max_iterations, study.solver.max_iterations);
    if (!stage.mu_strategy.empty()) so.mu_strategy = stage.mu_strategy;
    if (!stage.hessian.empty()) {
      so.hessian = "exact";
      ps.problem->set_hessian_mode(stage.hessian);
    }
    const std::string tag = stages.size() > 1 ? "stage " + std::to_string(k + 1) + " of " + std::to_string(stages.size()) : "";
    so.ipopt["output_file"] = out + (stages.size() > 1 ? "/ipopt_log_stage" + std::to_string(k + 1) + ".txt" : "/ipopt_log.txt");
    so.ipopt["file_print_level"] = std::to_string(std::max(0, so.print_level));
    so.print_level = 0;
    if (!tag.empty()) progress_log << tag << " (hessian " << (stage.hessian.empty() ? study.hessian : stage.hessian) << ")\n";
    progress_log << header << "\n";
    bool stopped_early = false;
    int damped = 0;  // regular iterations in a row with δ_w >= stage.stop_at_regularization
    if (log) {
      if (!tag.empty()) *log << tag << " (hessian " << (stage.hessian.empty() ? study.hessian : stage.hessian) << ")\n";
      *log << "solving: " << P.num_variables() << " variables, " << P.num_constraints() << " constraints\n" << header << "\n";
    }
    so.progress = [&](const nlp::IterationInfo& it) {
      const std::string l = progress_line(it);
      progress_log << l << "\n";
      const bool keep = it.iteration % 10 == 0 || it.iteration < 5;
      if (log && ro.live) *log << "\r" << l << "\033[K" << (keep ? "\n" : "") << std::flush;
      else if (log && keep) *log << l << std::endl;
      if (ro.interrupt && ro.interrupt->load()) {
        interrupted = true;
        return false;
      }
      if (stage.stop_at_infeasibility > 0 && !it.restoration && it.iteration > 0 && it.infeasibility <= stage.stop_at_infeasibility) {
        stopped_early = true;
        return false;
      }
      if (stage.stop_at_regularization >= 0 && !it.restoration) {
        damped = it.regularization >= stage.stop_at_regularization ? damped + 1 : 0;
        if (damped >= SolverStage::kDampedIterations) return false;
      }
      return true;
    };
    res = nlp::solve(scaled, so);
    if (interrupted) {
      res.status = "interrupted: the last iterate is written";
    } else if (damped >= SolverStage::kDampedIterations) {
      // Eq. 112a: continue from this iterate in the tool's stages.
      std::ostringstream st;
      st << "the differenced Hessian's steps are damped (Ipopt's inertia correction >= " << stage.stop_at_regularization
         << " in " << damped << " iterations in a row)";
      res.status = st.str();
      for (const auto& s : continuation_stages(study)) stages.push_back(s);
    } else if (stopped_early) {
      std::ostringstream st;
      st << "stopped at inf_pr <= " << stage.stop_at_infeasibility
         << (stages.size() == 1 ? " (solver.stop_at_infeasibility)" : " (the stage's stop_at_infeasibility)");
      res.status = st.str();
    }
    if (log && ro.live) *log << "\r\033[K" << std::flush;  // the last in-place line
    if (!tag.empty() || damped >= SolverStage::kDampedIterations) {
      const std::string name = tag.empty() ? "stage 1" : tag;
      progress_log << name << ": " << res.status << " in " << res.iterations << " iterations\n";
      if (log) *log << name << ": " << res.status << " in " << res.iterations << " iterations\n";
    }
    if (damped >= SolverStage::kDampedIterations) {
      const auto& gn = stages[k + 1];  // the continuation's stages, appended above
      std::ostringstream next;
      next << "continuing from its iterate in the stages the tool chooses (solver.continuation = \"auto\"): the "
           << gn.hessian << " Hessian until inf_pr <= " << gn.stop_at_infeasibility << " (at most " << gn.max_iterations
           << " iterations), then the " << stages[k + 2].hessian << " Hessian\n";
      progress_log << next.str();
      if (log) *log << next.str();
    }
    records.push_back({stage.hessian.empty() ? study.hessian : stage.hessian, res.status, res.iterations});
    if (k + 1 < stages.size()) ps.problem->set_initial_guess(scaled.to_inner(res.x));
  }
  const Eigen::VectorXd x = scaled.to_inner(res.x);
  analysis::write_solution(out + "/solution.csv", P, x);
  const auto violations = analysis::constraint_violations(P, scaled, res.x);
  log_diagnostics(progress_log, res.status, violations, analysis::active_bounds(P, scaled, res.x));
  text::write_file_atomic(out + "/solver_log.txt", progress_log.str());

  analysis::RunInputs in;
  in.problem = &P;
  in.model = ps.model.get();
  in.muscles = ps.muscles.get();
  in.mode = mode_name(mode);
  in.height = study.height;
  in.stages = records;
  for (size_t t = 0; t < ps.trials.size(); ++t)
    in.trials.push_back({&ps.trials[t], study.trials[t].foot, study.trials[t].emg_muscles});
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  const auto results = analysis::write_run_folder(out, in, x, res, violations, wall);
  RunResult rr;
  rr.converged = res.converged;
  rr.status = res.status;
  rr.interrupted = interrupted;
  rr.iterations = res.iterations;
  rr.objective = res.objective;
  rr.output = out;
  rr.max_pelvis_residual_bw = results.max_pelvis_residual_bw;
  rr.tracks_data = res.converged && results.tracks_data;
  rr.solve = res;
  rr.tracked = ps.tracked;
  rr.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  std::ostringstream summary;
  summary << (res.converged ? "converged" : "NOT CONVERGED") << " (" << res.status << ") in " << res.iterations
          << " iterations, " << std::fixed << std::setprecision(1) << rr.wall_seconds << " s; objective "
          << std::scientific << std::setprecision(4) << res.objective << "\n"
          << results.table << "results: " << out << "\n";
  rr.summary_table = summary.str();
  return rr;
}

}  // namespace sprintsim::study
