#pragma once
/// A sparse nonlinear program min f(x) s.t. g_l ≤ g(x) ≤ g_u, x_l ≤ x ≤ x_u,
/// with exact sparse derivatives, and its solver (Ipopt behind one adapter,
/// the only file that includes IpTNLP.hpp), plus a derivative checker users
/// can run on any NLP (docs/nlp_layout.md).
#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sprintsim::nlp {

/// Triplet structure: entry k is at (rows[k], cols[k]); for the Hessian, the
/// lower triangle only (row ≥ col).
struct SparsityPattern {
  std::vector<int> rows, cols;
  size_t size() const { return rows.size(); }
};

class SparseNlp {
public:
  virtual ~SparseNlp() = default;
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void bounds(Eigen::VectorXd& x_lower, Eigen::VectorXd& x_upper, Eigen::VectorXd& g_lower,
                      Eigen::VectorXd& g_upper) const = 0;
  virtual Eigen::VectorXd initial_guess() const = 0;
  virtual double objective(const Eigen::VectorXd& x) const = 0;
  virtual void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& grad) const = 0;
  virtual void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) const = 0;
  virtual SparsityPattern jacobian_pattern() const = 0;
  virtual void jacobian_values(const Eigen::VectorXd& x, Eigen::VectorXd& values) const = 0;
  /// Exact Hessian of the Lagrangian σ ∇²f + Σ λᵢ ∇²gᵢ (lower triangle).
  virtual bool has_hessian() const { return false; }
  virtual SparsityPattern hessian_pattern() const { return {}; }
  virtual void hessian_values(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda,
                              Eigen::VectorXd& values) const {
    (void)x, (void)sigma, (void)lambda, (void)values;
  }
};

struct IterationInfo {
  int iteration = 0;
  double objective = 0, infeasibility = 0, dual_infeasibility = 0, mu = 0, elapsed_s = 0;
  double regularization = 0;  ///< δ_w, the inertia correction Ipopt added to the Hessian's diagonal (0: none)
  bool restoration = false;  ///< an iteration of Ipopt's feasibility restoration phase
};

struct SolverOptions {
  double tolerance = 1e-4;               ///< Ipopt `tol` (the paper's 1e-4)
  std::string mu_strategy = "adaptive";  ///< the paper's adaptive barrier
  std::string hessian = "exact";         ///< "exact" or "limited-memory"
  int max_iterations = 3000;
  int print_level = 0;
  int blas_threads = 1;                  ///< OpenBLAS threads during the solve (≤ 0: leave as is)
  int mumps_pivot_order = 3;             ///< SCOTCH, single-threaded so that runs repeat (docs/benchmarks.md: a third of AMD's factorisation time at 20 intervals; QAMD, 6, 4-10x slower than AMD)
  /// Any other Ipopt option, passed through as given ("name" → value; numbers
  /// are recognised and set as such).
  std::map<std::string, std::string> ipopt;
  /// Called every iteration; return false to stop the solve.
  std::function<bool(const IterationInfo&)> progress;
  /// > 0: after `settle_after` iterations, stop (converged, status "objective settled") once
  /// objective_settled(…, settle_tolerance, settle_window) holds: for solves whose dual
  /// infeasibility cycles while the objective stands still (the diagnosis's re-solves).
  double settle_tolerance = 0;
  int settle_window = 50, settle_after = 300;
};

struct SolveResult {
  Eigen::VectorXd x, lambda;   ///< solution and constraint multipliers
  Eigen::VectorXd z_lower, z_upper;  ///< the bounds' multipliers (≥ 0), Ipopt's z_L and z_U
  double objective = 0;
  int iterations = 0;
  bool converged = false;
  std::string status;          ///< Ipopt's status in words
  double elapsed_s = 0;
  /// Per regular iteration (the restoration phase's left out): objective and constraint violation.
  std::vector<double> objective_history, infeasibility_history;
};

/// Whether a solve's objective has settled: over the last `window` regular iterations it stayed
/// within `relative` × |its last value|, and the last iterate is feasible to 1e-6.
bool objective_settled(const std::vector<double>& objective, const std::vector<double>& infeasibility, double relative,
                       int window);

/// Throws InputError naming the first pass-through Ipopt option (SolverOptions::ipopt) that Ipopt
/// refuses, before any solve; prints nothing.
void check_ipopt_options(const std::map<std::string, std::string>& options);

/// Solves with Ipopt. A numerical failure inside an evaluation (an exception)
/// makes Ipopt back off; a logic error is kept and rethrown after the solve.
SolveResult solve(const SparseNlp& nlp, const SolverOptions& options = {});

struct DerivativeCheckResult {
  double gradient_error = 0;   ///< max |analytic − central difference| / max(1, |value|)
  double jacobian_error = 0;
  double hessian_error = 0;    ///< of the Lagrangian, by differencing the analytic gradient/Jacobian
  int structure_violations = 0;  ///< non-zero FD entries outside the declared patterns
  std::string worst;           ///< where the largest error sits
};

/// Central differences (step ∛ε·max(1, |x|)) of the whole NLP at x, with the
/// given multipliers for the Hessian check.
DerivativeCheckResult check_derivatives(const SparseNlp& nlp, const Eigen::VectorXd& x, double sigma,
                                        const Eigen::VectorXd& lambda);

struct DirectionalCheckResult {
  /// Worst over the directions of ‖analytic − central difference‖∞ / max(1, ‖analytic‖∞):
  double gradient_error = 0, jacobian_error = 0, hessian_error = 0;
  int worst_jacobian_row = -1, worst_hessian_row = -1;  ///< where the largest entry error of the worst direction sits
};

/// For NLPs too large for the entry-by-entry check: `directions` random
/// directions d (seeded; entry j scaled by max(1, |x_j|)) compare ∇f·d, J·d
/// and H·d with central differences of f, g and of the analytic Lagrangian
/// gradient.
DirectionalCheckResult check_derivatives_directional(const SparseNlp& nlp, const Eigen::VectorXd& x, double sigma,
                                                     const Eigen::VectorXd& lambda, int directions = 3,
                                                     unsigned seed = 1);

}  // namespace sprintsim::nlp
