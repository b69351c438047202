#pragma once
/// The sim-to-real gap diagnosis (docs/diagnosis.md, docs/theory.md section 16): where a tracked
/// simulation misses its data (channel × phase), which candidate unmodelled effect explains it
/// (the sensitivity of the optimal objective to each effect's parameter at the baseline's KKT
/// point, then re-solves with the effect set), and how far the gap shrinks with it.
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/study/study.hpp"

namespace sprintsim::diagnosis {

/// One candidate effect: a scalar a study can set, at its null value in the baseline (the
/// baseline study's own value), with a plausible range. `apply` writes a value into a study.
struct Candidate {
  std::string name;  ///< as in every output, e.g. "drag.drag_area"
  std::string unit;
  double null_value = 0, lower = 0, upper = 0;
  double step = 0;  ///< the central-difference step in p of its prediction
  std::function<void(study::Study&, double)> apply;
};

/// The registry: every candidate the baseline study does not already free (docs/diagnosis.md
/// lists them with their ranges). `model_mass` [kg] and the study's height give the drag area;
/// `contact`, the prepared problem's, the contact candidates' null values and ranges (null: the
/// default layout's, for checking names).
std::vector<Candidate> candidate_registry(const study::Study& baseline, double model_mass,
                                          const effects::FootContact* contact = nullptr);

/// The optimal objective V(p) near the baseline, from its KKT point alone (docs/theory.md eq. 160):
/// V' = ∂L/∂p (envelope theorem), V'' = L_pp − rᵀ K⁻¹ r with r = (∂∇ₓL/∂p, ∂g/∂p) and K the
/// barrier KKT matrix; the quadratic model's minimiser within the range and its decrease.
struct Prediction {
  double slope = 0;            ///< dV/dp at the null value
  double curvature = 0;        ///< d²V/dp² (NaN when the KKT matrix could not be factorised)
  double step = 0;             ///< the model's minimiser − null value, within [lower, upper]
  double decrease = 0;         ///< V(null) − model(null + step) ≥ 0
};

/// The Lagrangian's pieces of one prepared problem at a fixed point (inner variables).
struct LagrangianAt {
  double value = 0;            ///< f + λᵀg
  Eigen::VectorXd grad_x;      ///< ∇f + Jᵀλ
  Eigen::VectorXd g;           ///< constraints
};
LagrangianAt lagrangian_at(const nlp::SparseNlp& P, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda);

/// The barrier KKT matrix of a solved problem, factorised once; back-solves per candidate.
class KktSystem {
public:
  /// `solve`: Ipopt's result on nlp::ScaledNlp::from_bounds(P, row_scale).
  KktSystem(const nlp::SparseNlp& P, const Eigen::VectorXd& row_scale, const nlp::SolveResult& solve);
  ~KktSystem();
  KktSystem(const KktSystem&) = delete;
  KktSystem& operator=(const KktSystem&) = delete;
  bool ok() const { return ok_; }
  /// x and λ of the inner (unscaled) problem.
  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::VectorXd& lambda() const { return lambda_; }
  /// ‖∇ₓL − z_L + z_U‖∞ at the point (inner units): how stationary the baseline is.
  double stationarity() const { return stationarity_; }
  /// rᵀ K⁻¹ r for r = (w, c).
  double quadratic_form(const Eigen::VectorXd& w, const Eigen::VectorXd& c) const;

private:
  struct Factor;
  Factor* factor_ = nullptr;
  Eigen::VectorXd x_, lambda_, dropped_;
  double stationarity_ = 0;
  bool ok_ = false;
  int n_ = 0, m_ = 0;
};

/// The same confirmation on a mesh `factor` times finer (docs/theory.md eq. 165a): an effect the
/// data really hold keeps its estimate as the mesh is refined; a parameter that absorbs the
/// transcription's discretisation error moves toward its null value with h.
struct MeshCheck {
  bool done = false;
  int intervals = 0;              ///< of the finer mesh
  double estimate = std::numeric_limits<double>::quiet_NaN();
  double interval_low = std::numeric_limits<double>::quiet_NaN(), interval_high = std::numeric_limits<double>::quiet_NaN();
  double objective_decrease = std::numeric_limits<double>::quiet_NaN(), fit_decrease = std::numeric_limits<double>::quiet_NaN();
  bool accepted_there = false;    ///< every acceptance rule on the finer mesh alone
  /// Richardson's extrapolation to h → 0 for a first-order error: p_f + (p_f − p_c)/(factor − 1).
  double extrapolated = std::numeric_limits<double>::quiet_NaN();
  std::string reference;          ///< the finer mesh's reference folder
  std::string note;
};

struct CandidateResult {
  std::string effect, parameter, unit;
  double null_value = 0, lower = 0, upper = 0;
  Prediction prediction;
  int rank = 0;
  bool resolved = false;
  std::vector<double> resolved_values, resolved_objectives, resolved_slopes;
  double estimate = 0, interval_low = 0, interval_high = 0;
  bool identifiable = false;
  /// The best re-solve's solution re-solved at the null value (NaN when none converged better).
  double null_return_objective = std::numeric_limits<double>::quiet_NaN();
  /// min(reference, null return) − the best re-solve's objective: the effect's own gain.
  double objective_decrease = 0;
  /// The same for the objective's data terms alone (kinematics and GRF, eq. 164c).
  double fit_decrease = 0;
  double gap_closure = 0;         ///< over the tracked channels, floor: the probe's (docs/diagnosis.md)
  /// The where-table's mean relative RMSD of the reference (or the null return) and of the best re-solve.
  double reference_relative = std::numeric_limits<double>::quiet_NaN(), relative = std::numeric_limits<double>::quiet_NaN();
  bool accepted = false;
  std::string note;
  std::string folder;  ///< the best re-solve's run folder (empty: none converged below the reference)
  MeshCheck mesh;
};

/// One tracked channel × phase window of a run.
struct WhereCell {
  std::string channel, unit, phase;
  int samples = 0;
  double rmsd = 0, relative = 0;  ///< RMSD, and RMSD / the channel's data range over the window
};
/// The phases: flight before, impact (first 30 ms of stance), mid-stance, push-off, flight after.
/// `moment_tracked`: per coordinate, whether its joint moment is a tracked channel (not the
/// pelvis's residuals, not the MTPs'; problem/tracking_problem.cpp's rule).
std::vector<WhereCell> where_table(const problem::TrialSolution& s, double touchdown, double takeoff,
                                   const std::vector<std::string>& coordinate_names, const std::vector<bool>& translation,
                                   const std::vector<bool>& moment_tracked);

/// The free-wrench probe's wrench (docs/theory.md eq. 165b): per pelvis coordinate and phase the
/// mean and RMS of its residual (the translations' forces in the ground frame [N], the
/// rotations' moments [N m]); over the translations the RMS force in flight and in stance, and
/// the fraction k of the simulated GRF that fits the residual force best (r ≈ k G) with its R².
struct WrenchCell {
  std::string component, unit, phase;
  int samples = 0;
  double mean = 0, rms = 0;
};
struct WrenchSummary {
  std::vector<WrenchCell> cells;
  double flight_force_rms = 0, stance_force_rms = 0, grf_fraction = 0, grf_fraction_r2 = 0;
};
/// `root_names`, `translation`: the pelvis coordinates in the model's order (the columns of
/// s.pelvis_residuals), the translations in x, y, z order.
WrenchSummary wrench_summary(const problem::TrialSolution& s, double td, double to,
                             const std::vector<std::string>& root_names, const std::vector<bool>& translation);

struct DiagnoseOptions {
  std::string output;                 ///< DIR
  std::string baseline;               ///< an existing run folder to warm-start the baseline from
  std::vector<std::string> candidates;  ///< names; empty: all
  int confirm = 3;                    ///< re-solve at least the top this many
  int resolves = 2;                   ///< re-solves per confirmed candidate (secant steps on V')
  /// An effect is accepted when its re-solved objective decrease is at least this fraction of
  /// the baseline objective (docs/diagnosis.md, "The null threshold").
  double null_threshold = 0.02;
  /// An effect accepted on the study's mesh is confirmed again on a mesh this many times finer
  /// (MeshCheck); 1: not checked.
  int mesh_check = 2;
  /// The free-wrench probe's bound [body weights] (bounds.pelvis_wrench); 0: no probe.
  double probe_wrench = 0.5;
  /// The layer ablation: the reference re-solved with ideal joint torques in place of the muscles.
  bool ablation = true;
  bool force = false;
  std::ostream* progress = nullptr;
  const std::atomic<bool>* interrupt = nullptr;
};

struct DiagnoseResult {
  std::string verdict;  ///< "effect found" | "no effect found"
  std::vector<CandidateResult> candidates;
  std::vector<WhereCell> where;
  double baseline_objective = 0;  ///< the reference's (the baseline re-solved at the null values)
  double reference_fit = 0;       ///< its data terms alone
  double null_threshold_objective = 0;  ///< τ in objective units
  bool baseline_converged = false;
  /// The lowest null return, when below the reference: the null model's better optimum.
  std::string better_reference;
  double better_reference_objective = std::numeric_limits<double>::infinity();
  /// The free-wrench probe: converged or not, its where-table's mean relative RMSD (the floor of
  /// the gap closure), its wrench.
  bool probe_converged = false;
  double floor_relative = std::numeric_limits<double>::quiet_NaN();
  WrenchSummary wrench;
  double wall_seconds = 0, baseline_seconds = 0;  ///< the whole diagnosis's and its baseline track's
  /// The layer ablation's share of the gap held by the muscle layer (NaN: not run or not converged).
  double muscle_share = std::numeric_limits<double>::quiet_NaN();
};

/// A solve the diagnosis may use although Ipopt did not stop at its tolerance (the dual
/// infeasibility of a full-model track can cycle at 1e-3 to 1e-2 while the objective stands still;
/// docs/theory.md eq. 164): over its last `window` regular iterations the objective stayed within
/// 5 % of the null threshold (a fraction of the objective), and its last iterate is feasible to 1e-6.
bool objective_settled(const nlp::SolveResult& s, double null_threshold, int window = 50);

/// The mesh check's rule (docs/theory.md eq. 165a) for one candidate: its estimates on the study's
/// mesh (`coarse`) and on a mesh `factor` times finer (`fine`, with its interval's half-width and
/// whether every acceptance rule held there). Extrapolated to h → 0 for a first-order error,
/// p₀ = p_f + (p_f − p_c)/(factor − 1); the effect persists when it was accepted on the finer
/// mesh and p₀ lies on the same side of the null value as p_f, farther from it than the half-width.
struct MeshVerdict {
  double extrapolated = 0;
  bool persists = false;
};
MeshVerdict mesh_verdict(double null_value, double coarse, double fine, int factor, double fine_half_width,
                         bool accepted_on_fine);

/// Runs the diagnosis of a one-trial study: the baseline track, the where-table, every
/// candidate's prediction, re-solves of the top ones; writes DIR/diagnosis.json, DIR/diagnosis.md
/// and every run folder under DIR.
DiagnoseResult diagnose(const study::Study& study, const DiagnoseOptions& options);

/// The prediction from the Lagrangian's pieces at (x, λ) as a function of p (eqs. 160–163):
/// `at(p)` evaluates them for the problem with the parameter at p.
Prediction predict_from(const std::function<LagrangianAt(double)>& at, double null_value, double lower, double upper,
                        double step, const KktSystem& kkt);

/// The prediction of one candidate at a solved point (exposed for the derivative tests): V' and
/// V'' by central differences of the Lagrangian's pieces in p at fixed (x, λ), exact in x.
Prediction predict(const study::Study& pinned, const Candidate& c, const KktSystem& kkt, const std::string& scratch);

/// dV/dp at a solved point (x, λ of the inner problem) of the study with the candidate at `value`.
double slope_at(const study::Study& pinned, const Candidate& c, double value, const Eigen::VectorXd& x,
                const Eigen::VectorXd& lambda, const std::string& scratch);

/// The study with each trial's window fixed at the tracked one (so that a changed parameter
/// keeps the mesh), the pre-fit off and no stages (re-solves start from a solution).
study::Study pinned_study(const study::Study& s, const std::vector<problem::TrackedTrial>& tracked);

}  // namespace sprintsim::diagnosis
