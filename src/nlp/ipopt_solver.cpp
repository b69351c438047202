// The only translation unit that includes Ipopt: the TNLP adapter over SparseNlp.
#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <limits>

#include "sprintsim/core/error.hpp"
#include "sprintsim/nlp/sparse_nlp.hpp"

namespace sprintsim::nlp {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class Adapter : public Ipopt::TNLP {
public:
  Adapter(const SparseNlp& nlp, const SolverOptions& o) : nlp_(nlp), o_(o) {
    jac_ = nlp.jacobian_pattern();
    if (nlp.has_hessian() && o.hessian == "exact") hes_ = nlp.hessian_pattern();
    start_ = std::chrono::steady_clock::now();
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = nlp_.num_variables();
    m = nlp_.num_constraints();
    nnz_jac = static_cast<Index>(jac_.size());
    nnz_h = static_cast<Index>(hes_.size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    Eigen::VectorXd a, b, c, d;
    nlp_.bounds(a, b, c, d);
    for (Index i = 0; i < n; ++i) {
      xl[i] = a[i];
      xu[i] = b[i];
    }
    for (Index i = 0; i < m; ++i) {
      gl[i] = c[i];
      gu[i] = d[i];
    }
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) {
      const Eigen::VectorXd x0 = nlp_.initial_guess();
      for (Index i = 0; i < n; ++i) x[i] = x0[i];
    }
    return true;
  }
  template <class F>
  bool guard(F&& f) {
    try {
      f();
      return true;
    } catch (const std::logic_error&) {
      if (!bug_) bug_ = std::current_exception();
      return false;
    } catch (const std::exception&) {
      return false;  // a numerical failure at this trial point: let Ipopt back off
    }
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    return guard([&] { f = nlp_.objective(Eigen::Map<const Eigen::VectorXd>(x, n)); });
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    return guard([&] {
      Eigen::VectorXd grad(n);
      nlp_.gradient(Eigen::Map<const Eigen::VectorXd>(x, n), grad);
      Eigen::Map<Eigen::VectorXd>(g, n) = grad;
    });
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    return guard([&] {
      Eigen::VectorXd c(m);
      nlp_.constraints(Eigen::Map<const Eigen::VectorXd>(x, n), c);
      Eigen::Map<Eigen::VectorXd>(g, m) = c;
    });
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) override {
    if (!values) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = jac_.rows[static_cast<size_t>(k)];
        jCol[k] = jac_.cols[static_cast<size_t>(k)];
      }
      return true;
    }
    return guard([&] {
      Eigen::VectorXd v(nele);
      nlp_.jacobian_values(Eigen::Map<const Eigen::VectorXd>(x, n), v);
      Eigen::Map<Eigen::VectorXd>(values, nele) = v;
    });
  }
  bool eval_h(Index n, const Number* x, bool, Number sigma, Index m, const Number* lambda, bool, Index nele, Index* iRow,
              Index* jCol, Number* values) override {
    if (!values) {
      for (Index k = 0; k < nele; ++k) {
        iRow[k] = hes_.rows[static_cast<size_t>(k)];
        jCol[k] = hes_.cols[static_cast<size_t>(k)];
      }
      return true;
    }
    return guard([&] {
      Eigen::VectorXd v(nele);
      nlp_.hessian_values(Eigen::Map<const Eigen::VectorXd>(x, n), sigma, Eigen::Map<const Eigen::VectorXd>(lambda, m), v);
      Eigen::Map<Eigen::VectorXd>(values, nele) = v;
    });
  }
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Index iter, Number obj, Number inf_pr, Number inf_du, Number mu,
                             Number, Number regularization, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    if (mode == Ipopt::RegularMode) {
      result.objective_history.push_back(obj);
      result.infeasibility_history.push_back(inf_pr);
      if (o_.settle_tolerance > 0 && iter >= o_.settle_after &&
          objective_settled(result.objective_history, result.infeasibility_history, o_.settle_tolerance, o_.settle_window)) {
        settled_ = true;
        return false;
      }
    }
    if (!o_.progress) return true;
    IterationInfo info;
    info.iteration = iter;
    info.objective = obj;
    info.infeasibility = inf_pr;
    info.dual_infeasibility = inf_du;
    info.mu = mu;
    info.regularization = regularization;
    info.restoration = mode == Ipopt::RestorationPhaseMode;
    info.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return o_.progress(info);
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L, const Number* z_U, Index m,
                         const Number*, const Number* lambda, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result.x = Eigen::Map<const Eigen::VectorXd>(x, n);
    result.z_lower = Eigen::Map<const Eigen::VectorXd>(z_L, n);
    result.z_upper = Eigen::Map<const Eigen::VectorXd>(z_U, n);
    result.lambda = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    result.objective = obj;
    result.converged = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT || settled_;
    result.iterations = iterations_;
  }

  SolveResult result;
  std::exception_ptr bug_;
  bool settled_ = false;  ///< stopped by SolverOptions::settle_tolerance

private:
  const SparseNlp& nlp_;
  const SolverOptions& o_;
  SparsityPattern jac_, hes_;
  int iterations_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

bool objective_settled(const std::vector<double>& f, const std::vector<double>& c, double relative, int window) {
  if (window < 2 || static_cast<int>(f.size()) < window || c.empty() || !(c.back() <= 1e-6)) return false;
  const auto [lo, hi] = std::minmax_element(f.end() - window, f.end());
  return std::isfinite(*lo) && std::isfinite(*hi) && *hi - *lo <= relative * std::abs(f.back());
}

namespace {

const char* status_text(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible problem detected";
    case Ipopt::Maximum_Iterations_Exceeded: return "maximum iterations exceeded";
    case Ipopt::User_Requested_Stop: return "stopped by the progress callback";
    case Ipopt::Restoration_Failed: return "restoration failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Invalid_Number_Detected: return "invalid number detected";
    case Ipopt::Maximum_CpuTime_Exceeded: return "maximum CPU time exceeded";
    default: return "failed";
  }
}

}  // namespace

namespace {
// The sequential MUMPS factorisations are small dense fronts: a multithreaded
// OpenBLAS spends its time in sched_yield there (measured: a third of a
// tracking solve). Set its thread count at run time when it is the BLAS in use.
void set_blas_threads(int n) {
  if (n <= 0) return;
  using SetThreads = void (*)(int);
  if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(n);
}

// SCOTCH 7 (MUMPS' ordering 3) orders with several threads unless SCOTCH_PTHREAD_NUMBER says
// otherwise, and then its ordering, and with it every iterate, changes from run to run. With one
// thread it repeats itself (docs/benchmarks.md). A value the user set is kept.
void set_scotch_single_threaded() { setenv("SCOTCH_PTHREAD_NUMBER", "1", 0); }
}  // namespace

namespace {
// Ipopt's pass-through options: integers, then numbers, then strings, as the value reads.
void set_ipopt_options(Ipopt::OptionsList& opt, const std::map<std::string, std::string>& options) {
  using Ipopt::Index;
  for (const auto& [k, v] : options) {
    char* end = nullptr;
    const long iv = std::strtol(v.c_str(), &end, 10);
    bool ok;
    if (end && *end == '\0' && !v.empty()) {
      if (iv > std::numeric_limits<Index>::max() || iv < std::numeric_limits<Index>::min())
        throw InputError("Ipopt option '" + k + "' = '" + v + "': an integer out of Ipopt's range");
      ok = opt.SetIntegerValue(k, static_cast<Index>(iv)) || opt.SetNumericValue(k, static_cast<double>(iv));
    }
    else {
      const double dv = std::strtod(v.c_str(), &end);
      ok = (end && *end == '\0' && !v.empty()) ? opt.SetNumericValue(k, dv) : opt.SetStringValue(k, v);
    }
    if (!ok) throw InputError("Ipopt option '" + k + "' = '" + v + "' was refused (unknown name or bad value)");
  }
}

/// Values that need a library this Ipopt is not built with (HSL, Pardiso, WSMP, SPRAL): Ipopt
/// accepts them when set and crashes or aborts when the solve loads them (Debian's Ipopt has
/// MUMPS only, BUILD_NOTES.md).
void check_available_values(const std::map<std::string, std::string>& options) {
  const std::pair<const char*, std::vector<std::string>> kAvailable[] = {
      {"linear_solver", {"mumps"}},
      {"linear_system_scaling", {"none", "slack-based"}},
      {"nlp_scaling_method", {"none", "user-scaling", "gradient-based"}},
      {"dependency_detector", {"none", "mumps"}},
  };
  for (const auto& [k, allowed] : kAvailable)
    if (const auto it = options.find(k); it != options.end() &&
                                         std::find(allowed.begin(), allowed.end(), it->second) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "'" : ", '") + a + "'";
      throw InputError(std::string("Ipopt option '") + k + "' = '" + it->second + "' needs a library this Ipopt is not " +
                       "built with, expected " + list);
    }
}
}  // namespace

void check_ipopt_options(const std::map<std::string, std::string>& options) {
  if (options.empty()) return;
  // Options that name files: the run folder's ipopt_log.txt is the log, and the study the options;
  // a file Ipopt would write or read by itself escapes the output guard.
  for (const char* k : {"output_file", "option_file_name", "hsllib", "pardisolib"})
    if (options.count(k))
      throw InputError(std::string("Ipopt option '") + k + "' names a file, which a study may not set (the log is the run "
                       "folder's ipopt_log.txt; the options are the study's)");
  check_available_values(options);
  if (options.count("print_options_documentation"))
    throw InputError("Ipopt option 'print_options_documentation' prints Ipopt's manual into the run's log, which a study "
                     "may not set (see Ipopt's documentation)");
  if (const auto it = options.find("derivative_test"); it != options.end() && it->second != "none")
    throw InputError("Ipopt option 'derivative_test' = '" + it->second + "': Ipopt's checker differences every entry and "
                     "takes hours on a tracking problem; use track_sprint check-derivatives");
  // An application without console output: Ipopt's own "Tried to set Option" lines stay unprinted.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false);
  set_ipopt_options(*app->Options(), options);
}

SolveResult solve(const SparseNlp& nlp, const SolverOptions& o) {
  set_blas_threads(o.blas_threads);
  set_scotch_single_threaded();
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto& opt = *app->Options();
  opt.SetNumericValue("tol", o.tolerance);
  opt.SetStringValue("mu_strategy", o.mu_strategy);
  opt.SetIntegerValue("max_iter", o.max_iterations);
  opt.SetIntegerValue("print_level", o.print_level);
  opt.SetStringValue("sb", "yes");
  opt.SetIntegerValue("mumps_pivot_order", o.mumps_pivot_order);
  if (o.hessian == "limited-memory" || !nlp.has_hessian()) opt.SetStringValue("hessian_approximation", "limited-memory");
  else if (o.hessian != "exact")
    throw InputError("solver option hessian = '" + o.hessian + "', expected 'exact' or 'limited-memory'");
  check_available_values(o.ipopt);
  set_ipopt_options(opt, o.ipopt);
  if (app->Initialize() != Ipopt::Solve_Succeeded) throw InputError("Ipopt could not be initialised with these options");
  Ipopt::SmartPtr<Adapter> adapter = new Adapter(nlp, o);
  const auto t0 = std::chrono::steady_clock::now();
  const auto status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(adapter)));
  if (adapter->bug_) std::rethrow_exception(adapter->bug_);
  SolveResult r = adapter->result;
  r.status = status_text(status);
  r.converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (adapter->settled_) {
    r.converged = true;
    r.status = "objective settled";
  }
  r.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (Ipopt::IsValid(app->Statistics())) r.iterations = app->Statistics()->IterationCount();
  return r;
}

}  // namespace sprintsim::nlp
