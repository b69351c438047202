#pragma once
/// The seed paper's data-tracking optimal control problem (Haralabidis et al.
/// 2021; DESIGN.md "The tracking problem"), transcribed by flipped Radau
/// collocation of degree 3: muscle-driven lower limbs and trunk (De Groote
/// 2016 MTUs with polynomial paths, reserves), torque-driven upper limbs,
/// foot–ground contact forces as controls matched to the smooth contact
/// model, pelvis residuals constrained to zero, effects (drag, MTP spring, ...)
/// with calibratable parameters shared by all trials. One or several trials at
/// once (simultaneous calibration). Equations: docs/theory.md section 14;
/// variable and constraint layout: docs/nlp_layout.md.
#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <map>
#include <string>
#include <vector>

#include "sprintsim/effects/builtin.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/transcription/layout.hpp"
#include "sprintsim/transcription/radau.hpp"

namespace sprintsim::problem {

/// The experimental data of one trial, sampled at `time` (any rate that covers
/// [t0, tf]; linearly interpolated onto the collocation points).
struct TrackedTrial {
  std::string name = "trial0";
  double t0 = 0, tf = 0;
  int intervals = 80;           ///< mesh intervals (the paper's 80)
  Eigen::VectorXd time;
  Eigen::MatrixXd q, v, a;      ///< model coordinate order [rad, m, /s, /s²]
  /// Stance-foot GRF: force [N] and moment [N m] about `moment_point` (ground
  /// frame), rows = time. Tracked components n = 1..6 of the paper.
  Eigen::MatrixXd grf_force, grf_moment;
  Eigen::Vector3d moment_point = Eigen::Vector3d::Zero();
  Eigen::MatrixXd joint_moments;  ///< ID of the experimental data, model order [N m, N]
  double touchdown = 0, takeoff = 0;  ///< for the phase tables and figures [s]
  /// Coordinates tracked even where the data hold them constant (by default such a coordinate
  /// counts as locked in IK, unmeasured: free within ±1 rad / ±0.1 m and untracked).
  std::vector<std::string> track_constant;
};

struct TrackingWeights {
  /// w = [0.1, 0.01, 0.001, 0.01, 0.0001] of the paper: tracking of kinematics and
  /// GRF, of joint moments, effort, reserves, implicit-dynamics controls.
  double w[5] = {0.1, 0.01, 0.001, 0.01, 0.0001};
};

struct TrackingOptions {
  TrackingWeights weights;
  /// Multipliers of w₁ (eq. 107a): on the six GRF terms, and per coordinate by name on its
  /// kinematics term (1 where not named; 0 leaves the coordinate untracked but bounded).
  double grf_weight = 1.0;
  std::map<std::string, double> coordinate_weights;
  /// Multiplier of w₁ on the whole-body centre of mass tracking (eq. 107b): the COM of the
  /// solution's q against the COM of the data's q, at the mesh points. 0 (the default): off.
  double com_weight = 0.0;
  /// Multiplier of w₁ on the stance floor (eq. 107c): at each mesh point the one-sided penalty
  /// ((φ Ĝ_y − G_y)₊ / s_y)² of a vertical GRF below the fraction φ = grf_floor_fraction of the
  /// tracked one. It keeps a solve from taking a whole mesh interval off the floor inside the
  /// data's stance (the held u_GRF make that an optimum of the transcription). 0 (the default): off.
  double grf_floor_weight = 0.0;
  double grf_floor_fraction = 0.5;
  /// Multiplier of w₁ on the GRF step (eq. 107d): at each pair of neighbouring mesh points the
  /// squared change of each simulated force component, ((G_a(i+1) − G_a(i)) / s_a)². It damps the
  /// staircase that alternates from mesh point to mesh point (the held u_GRF). 0 (the default): off.
  double grf_step_weight = 0.0;
  double reserve_bound = 10;      ///< [N m] lower-limb and trunk reserves
  /// The free-wrench probe (docs/theory.md eq. 108a): > 0 frees the pelvis's residual forces and
  /// moments within ±this × body weight (forces) and ±this × body weight × height (moments),
  /// penalised like the reserves (w₄ (u/bound)²). 0 (the default): the residuals are zero.
  double pelvis_wrench = 0;
  double mtp_reserve_bound = 40;  ///< [N m]
  double bound_margin = 0.25;     ///< skeletal bounds: this fraction of the range beyond min and max
  /// Coordinate limits [rad or m] the q bounds never exceed, besides the model's
  /// own ranges: e.g. the box the MTU polynomials were fitted over (outside it
  /// they extrapolate, and the optimiser would exploit that).
  std::map<std::string, std::pair<double, double>> coordinate_limits;
  double activation_lower = 0.05, activation_upper = 1.0;
  double tendon_force_upper = 5.0;
  double tendon_force_rate_bound = 100;  ///< |dF̃ᵀ/dt| ≤ this [1/s] (Falisse et al. 2019a)
  double tau_act = 0.015, tau_deact = 0.060;
  double grf_bound_bw = 4.0;      ///< |u_GRF| per sphere ≤ this × body weight (vertical ≥ −0.05 BW)
  double height = 1.80;           ///< [m], for the moment-row scaling BW × height
  /// Initial guess (eq. 115): "paper" (u_GRF = 0, F̃ᵀ = a = 0.1 as Falisse et al. 2019a),
  /// "consistent" (a = 0.1, F̃ᵀ from the isometric equilibrium at the data's pose, u_GRF
  /// = the contact model's force at the data's kinematics, clipped to its bounds) or
  /// "static-optimization" ("consistent" with a and F̃ᵀ by static optimisation of the data's
  /// joint moments at its pose, eq. 115).
  std::string initial_guess = "consistent";
  /// Hessian of the Lagrangian: "differenced" (forward differences of the exact node
  /// gradients, the λ-weighted constraint curvature included, plus exact Gauss–Newton and
  /// constant terms) or "gauss-newton" (only the objective's Gauss–Newton and constant terms:
  /// positive semidefinite, no constraint curvature, one node evaluation per interval).
  std::string hessian = "differenced";
  /// Differenced Hessian: group the q/v columns of different branches and the sphere
  /// positions by axis into shared directions (eq. 110b); false: one direction per column.
  bool hessian_column_groups = true;
  /// Differenced Hessian: each node gradient's inverse dynamics part λ_dynᵀ ∂τ_ID/∂x by one
  /// reverse sweep (eq. 14d); false: from the full first-order block (eq. 14), the reference.
  bool hessian_reverse_gradient = true;
};

/// Per trial, the solution at the mesh points (rows = mesh points t₀ … t_N;
/// controls and contact quantities at the interval starts, the last row
/// repeating the last interval's).
struct TrialSolution {
  std::string name;
  Eigen::VectorXd time;
  Eigen::MatrixXd q, v, vdot;                  ///< model order
  Eigen::MatrixXd activation, tendon_force;    ///< normalised F̃ᵀ
  Eigen::MatrixXd reserves, torques;           ///< columns: reserve_coordinates(), torque_coordinates()
  Eigen::MatrixXd grf_force, grf_moment;       ///< simulated (Σ u_GRF), moment about the trial's moment_point
  Eigen::MatrixXd grf_force_model;             ///< the contact model's force at the solution (should equal grf_force)
  Eigen::MatrixXd joint_moments;               ///< simulated net moments, model order (muscles + reserves + effects)
  Eigen::MatrixXd pelvis_residuals;            ///< ID root rows [N, N m]
  // Experimental, at the same times:
  Eigen::MatrixXd q_exp, grf_force_exp, grf_moment_exp, joint_moments_exp;
  /// Coordinates the data hold constant (locked in IK): free and not tracked,
  /// so they have no tracking error to report.
  std::vector<int> untracked;
};

class TrackingProblem : public nlp::SparseNlp {
public:
  /// `model` and `muscles` (may be null: then every non-root coordinate is
  /// torque-driven) must outlive the problem. `contact`: the stance foot's
  /// spheres (its parameters marked calibrate are shared NLP variables);
  /// `effects`: further effects (drag, MTP spring, ...), the same rule.
  TrackingProblem(const model::Multibody& model, const muscle::MuscleSet* muscles, effects::FootContact contact,
                  std::vector<std::shared_ptr<effects::Effect>> effects, std::vector<TrackedTrial> trials,
                  TrackingOptions options = {});
  ~TrackingProblem() override;

  int num_variables() const override { return layout_.num_variables(); }
  int num_constraints() const override { return layout_.num_constraints(); }
  void bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl, Eigen::VectorXd& gu) const override;
  /// The start point: `warm_start` when set (set_initial_guess), else the
  /// guess TrackingOptions::initial_guess names.
  Eigen::VectorXd initial_guess() const override;
  /// Replaces the start point (size num_variables(); e.g. a previous solution
  /// interpolated onto this mesh by analysis::warm_start_guess). Empty: back to the default.
  void set_initial_guess(Eigen::VectorXd x);
  /// The problem's own Hessian, TrackingOptions::hessian: "differenced" or "gauss-newton"
  /// (the same pattern; a continuation's stages switch between them).
  void set_hessian_mode(const std::string& mode);
  /// The time of every variable [s]: its collocation point for states, its
  /// interval start for controls; NaN for the shared parameters.
  Eigen::VectorXd variable_times() const;
  double objective(const Eigen::VectorXd& x) const override;
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override;
  nlp::SparsityPattern jacobian_pattern() const override { return jac_; }
  void jacobian_values(const Eigen::VectorXd& x, Eigen::VectorXd& values) const override;
  /// The Hessian of the Lagrangian from forward differences of the exact node
  /// gradients (q, v and parameter directions one by one, the muscle variables
  /// in three grouped directions), plus the exact Gauss–Newton and constant
  /// parts of the objective (docs/theory.md section 14.6). Sparse, lower triangle.
  bool has_hessian() const override { return true; }
  nlp::SparsityPattern hessian_pattern() const override { return hes_; }
  /// Node evaluations per interval start of one differenced Hessian: its q/v groups, solo v̇,
  /// parameter and muscle-group directions (eq. 110b), plus the base point.
  int hessian_directions() const {
    return static_cast<int>(hes_members_.size()) + hes_vd_count_ + static_cast<int>(hes_pmembers_.size()) + 3 + 1;
  }
  void hessian_values(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda,
                      Eigen::VectorXd& values) const override;

  /// Row scales for nlp::ScaledNlp: body weight for forces, body weight × height
  /// for moments, the variables' scales for the defects (docs/nlp_layout.md).
  Eigen::VectorXd row_scale() const;
  const transcription::Layout& layout() const { return layout_; }
  /// The shared parameters: "effect.parameter" names and their values in x.
  std::vector<std::string> parameter_names() const;
  Eigen::VectorXd parameter_values(const Eigen::VectorXd& x) const;
  /// Sets x's parameter block (a validation run with calibrated values keeps
  /// them fixed by giving the parameters calibrate = false instead).
  const std::vector<TrackedTrial>& trials() const { return trials_; }
  std::vector<std::string> reserve_coordinates() const;
  std::vector<std::string> torque_coordinates() const;
  TrialSolution solution(const Eigen::VectorXd& x, int trial) const;
  double body_weight() const { return weight_; }
  const TrackingOptions& options() const { return o_; }
  /// The effects with the parameter values of x written into them.
  const effects::FootContact& contact_with(const Eigen::VectorXd& x) const;
  const std::vector<std::shared_ptr<effects::Effect>>& effects_with(const Eigen::VectorXd& x) const;

private:
  Eigen::VectorXd default_guess() const;
  void static_optimization_guess(Eigen::VectorXd& x) const;
  Eigen::VectorXd warm_start_;
  struct TrialBlock {
    int N = 0;
    double h = 0, T = 0;
    int q0, v0, F0, act0, vd0, dF0, da0, res0, tq0, u0;  // variable offsets (node-major)
    int rq0, rv0, rF0, ra0, rdyn0, req0, racts0, rcon0;   // constraint offsets
    Eigen::MatrixXd q_pts;                 ///< experimental q at the 3N + 1 points
    Eigen::MatrixXd q_mesh, v_mesh, a_mesh, f_mesh, m_mesh, tau_mesh;  ///< at mesh points
    Eigen::VectorXd q_scale, a_scale, f_scale, m_scale, tau_scale;
    Eigen::VectorXd q_weight;  ///< w₁ multiplier per coordinate (TrackingOptions::coordinate_weights)
    Eigen::MatrixXd com_mesh;  ///< (N + 1) × 3: the COM of the data's q at the mesh points (eq. 107b)
    Eigen::Vector3d com_scale = Eigen::Vector3d::Ones();
    Eigen::VectorXd q_lo, q_hi, v_lo, v_hi, a_lo, a_hi, torque_bound;
    Eigen::VectorXd res_cost;  ///< per reserve: c in its objective term (h/T) c u² (eqs. 107, 108a)
    std::vector<int> jac_start;            ///< per interval: first Jacobian entry of the node block
    std::vector<int> untracked;            ///< coordinates the data hold constant (not measured)
    bool is_untracked(int c) const { return std::find(untracked.begin(), untracked.end(), c) != untracked.end(); }
  };
  struct NodeEval;  // defined in the .cpp
  struct Cache;     // the node evaluations at the last x (Ipopt asks f, g, ∇f, J at one x)
  const NodeEval& cached(const Eigen::VectorXd& x, int t, int i, bool derivatives) const;
  mutable std::unique_ptr<Cache> cache_;
  /// One node. With `lambda_dyn` (and derivatives) projected: the inverse dynamics' part of the
  /// dynamics rows' Jacobian only as λ_dynᵀ · (NodeEval::g_id), for a Lagrangian gradient.
  void node(const Eigen::VectorXd& x, int t, int i, bool derivatives, NodeEval& e,
            const Eigen::VectorXd* lambda_dyn = nullptr) const;
  void apply_parameters(const Eigen::VectorXd& x) const;
  std::vector<int> node_columns(int t, int i) const;
  double trial_objective(const Eigen::VectorXd& x, int t, Eigen::VectorXd* grad) const;

  const model::Multibody& model_;
  const muscle::MuscleSet* muscles_;
  mutable effects::FootContact contact_;
  std::vector<std::shared_ptr<effects::Effect>> effects_;
  std::vector<TrackedTrial> trials_;
  TrackingOptions o_;
  transcription::RadauCollocation rc_;
  transcription::Layout layout_;
  int n_ = 0, nm_ = 0, ns_ = 0, np_ = 0;
  std::vector<int> root_, reserve_, torque_, tracked_moment_;
  std::vector<bool> mtp_;  ///< per coordinate: an MTP joint of the model's tree
  std::vector<double> reserve_scale_;  ///< per reserve: its bound and the scale of its penalty
  std::vector<std::vector<int>> spanned_;          ///< per MTU: coordinates
  std::vector<double> max_force_;                  ///< per MTU, for the effort weights
  double weight_ = 0;
  // Shared parameters: (effect index, parameter index); effect −1 = contact.
  std::vector<std::pair<int, int>> param_;
  int p0_ = 0, rplane0_ = -1;
  std::vector<TrialBlock> blocks_;
  nlp::SparsityPattern jac_;
  std::vector<double> jac_constant_;
  std::vector<std::vector<std::pair<int, int>>> node_pattern_;  ///< per trial: (local row, local col) of a node block
  int plane_entry_ = -1;
  // Structure (docs/nlp_layout.md "Sparsity"): coordinate pairs the node functions couple,
  // the coordinates on each sphere's path to the root.
  void build_coupling();
  void build_jacobian_pattern();
  void fill_trial_data(const TrackedTrial& tr, TrialBlock& b) const;
  bool on_sphere_path(int sphere, int c) const;
  std::vector<int> joint_of_;                   ///< per coordinate: its joint, −1 when it reaches every joint
  std::vector<std::vector<char>> coupled_;      ///< n × n
  std::vector<std::vector<int>> sphere_coords_; ///< per sphere
  bool known_effects_ = true;                   ///< only the built-in effects (their structure is known)
  // Hessian: local pairs (a ≥ b) of a node's columns, their slot per (trial, node), constant diagonal terms.
  void build_hessian_pattern();
  struct HessianTask;  // one node's share of a Hessian evaluation (tracking_internal.hpp)
  void hessian_base(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda, HessianTask& T) const;
  void hessian_node_directions(const Eigen::VectorXd& x, HessianTask& T) const;
  void scatter_hessian(const std::vector<HessianTask>& tasks, Eigen::VectorXd& values) const;
  Eigen::VectorXd node_lagrangian_gradient(const NodeEval& e, const Eigen::VectorXd& lambda_local,
                                           const Eigen::VectorXd& mu_tau, const Eigen::VectorXd& mu_grf,
                                           const Eigen::Vector3d& mu_com) const;
  nlp::SparsityPattern hes_;
  // Differenced Hessian directions (docs/theory.md eq. 110b): the q and v columns of a node
  // grouped so that columns of one group touch disjoint rows except rows recovered from
  // another direction; solo v̇ directions for the coordinates every branch shares.
  void build_hessian_groups();
  std::vector<int> hes_group_;                 ///< per local q/v column (0..2n−1): its group
  std::vector<std::vector<int>> hes_members_;  ///< per group: its local q/v columns
  std::vector<std::vector<int>> hes_owner_;    ///< per group, per local row: the member it belongs to, −1 none, −2 several
  std::vector<int> hes_vd_dir_;                ///< per coordinate: its v̇ direction (0..), −1 none
  int hes_vd_count_ = 0;
  std::vector<int> hes_pgroup_;                ///< per parameter: its direction (0..)
  std::vector<std::vector<int>> hes_pmembers_; ///< per parameter direction: its parameters
  std::vector<std::vector<int>> hes_powner_;   ///< per parameter direction, per local row: as hes_owner_
  std::vector<std::pair<int, int>> hes_local_;
  std::vector<std::vector<std::vector<int>>> hes_slot_;
  std::vector<std::pair<int, double>> hes_diag_;  ///< (slot, ∂²J/∂x² of the separable quadratic terms)
};

}  // namespace sprintsim::problem
