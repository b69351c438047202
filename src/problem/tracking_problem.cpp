#include "sprintsim/problem/tracking_problem.hpp"

#include "sprintsim/model/coordinate_groups.hpp"

#include "sprintsim/core/interpolate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <numeric>
#include <set>
#include <unordered_map>

#include "sprintsim/core/error.hpp"
#include "hessian_slots.hpp"

namespace sprintsim::problem {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {
constexpr double kInf = 2e19;

Eigen::Matrix3d skew(const Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// Linear interpolation of the rows of M (sampled at t) at time s (clamped).
VectorXd interpolate(const VectorXd& t, const MatrixXd& M, double s) {
  VectorXd out(M.cols());
  for (Eigen::Index c = 0; c < M.cols(); ++c) out[c] = interpolate_linear(t, M.col(c), s);
  return out;
}

double range_of(const MatrixXd& M, Eigen::Index c) { return M.col(c).maxCoeff() - M.col(c).minCoeff(); }
}  // namespace

/// Everything one path-constraint node computes: residuals, the dense local
/// Jacobian over the node's columns (TrackingProblem::node_columns), and the
/// simulated GRF and joint moments the objective tracks, with their partials.
struct TrackingProblem::NodeEval {
  VectorXd dyn, eq, con;  ///< n, nm, 3 ns
  MatrixXd J;             ///< (n + nm + 3 ns) × columns
  Vector3d force = Vector3d::Zero(), moment = Vector3d::Zero();
  MatrixXd dgrf;          ///< 6 × columns (force rows, then moment rows)
  VectorXd tau_sim;       ///< n (rows of the root: 0)
  MatrixXd dtau_sim;      ///< n × columns
  Vector3d com = Vector3d::Zero();  ///< whole-body COM (only where TrackingOptions::com_weight > 0)
  MatrixXd dcom;          ///< 3 × columns (q columns only)
  Eigen::Matrix<double, 3, Eigen::Dynamic> force_model;  ///< contact model force per sphere
};

struct TrackingProblem::Cache {
  Eigen::VectorXd x;
  bool derivatives = false;
  std::vector<std::vector<NodeEval>> nodes;  ///< per trial, per interval
};

TrackingProblem::~TrackingProblem() = default;

const TrackingProblem::NodeEval& TrackingProblem::cached(const VectorXd& x, int t, int i, bool derivatives) const {
  if (!cache_) cache_ = std::make_unique<Cache>();
  Cache& c = *cache_;
  const bool same = c.x.size() == x.size() && c.x == x;
  if (!same || (derivatives && !c.derivatives)) {
    apply_parameters(x);
    c.nodes.resize(blocks_.size());
    std::vector<std::pair<int, int>> work;
    for (size_t tt = 0; tt < blocks_.size(); ++tt) {
      c.nodes[tt].resize(static_cast<size_t>(blocks_[tt].N));
      for (int ii = 0; ii < blocks_[tt].N; ++ii) work.emplace_back(static_cast<int>(tt), ii);
    }
    // Nodes are independent: evaluated in parallel (the effects only read their parameters here).
#pragma omp parallel for schedule(dynamic)
    for (size_t k = 0; k < work.size(); ++k)
      node(x, work[k].first, work[k].second, derivatives, c.nodes[static_cast<size_t>(work[k].first)][static_cast<size_t>(work[k].second)]);
    c.x = x;
    c.derivatives = derivatives;
  }
  return c.nodes[static_cast<size_t>(t)][static_cast<size_t>(i)];
}

TrackingProblem::TrackingProblem(const model::Multibody& model, const muscle::MuscleSet* muscles,
                                 effects::FootContact contact, std::vector<std::shared_ptr<effects::Effect>> effects,
                                 std::vector<TrackedTrial> trials, TrackingOptions options)
    : model_(model),
      muscles_(muscles),
      contact_(std::move(contact)),
      effects_(std::move(effects)),
      trials_(std::move(trials)),
      o_(options),
      rc_(transcription::make_flipped_radau(3)) {
  const auto& spec = model.spec();
  n_ = model.nq();
  nm_ = muscles_ ? static_cast<int>(muscles_->names.size()) : 0;
  ns_ = static_cast<int>(contact_.layout().spheres.size());
  weight_ = spec.total_mass() * spec.gravity.norm();
  if (!(weight_ > 0)) throw InputError("tracking: the model " + spec.file + " has no weight (mass or gravity zero)");
  if (trials_.empty()) throw InputError("tracking: no trials given");
  if (muscles_ && muscles_->nq != n_) throw std::logic_error("tracking: muscle set bound to another model");
  const auto names = spec.coordinate_names();
  if (!(o_.com_weight >= 0)) throw InputError("tracking: the COM weight multiplier must be >= 0, found " + std::to_string(o_.com_weight));
  if (!(o_.grf_floor_weight >= 0))
    throw InputError("tracking: the GRF floor weight multiplier must be >= 0, found " + std::to_string(o_.grf_floor_weight));
  if (!(o_.grf_floor_fraction >= 0 && o_.grf_floor_fraction <= 1))
    throw InputError("tracking: the GRF floor fraction must be in [0, 1], found " + std::to_string(o_.grf_floor_fraction));
  if (!(o_.grf_step_weight >= 0))
    throw InputError("tracking: the GRF step weight multiplier must be >= 0, found " + std::to_string(o_.grf_step_weight));
  if (!(o_.grf_weight >= 0)) throw InputError("tracking: the GRF weight multiplier must be >= 0, found " + std::to_string(o_.grf_weight));
  for (const auto& [name, f] : o_.coordinate_weights) {
    if (spec.find_coordinate(name) < 0)
      throw InputError("tracking: a coordinate weight names '" + name + "', which the model " + spec.file + " does not have");
    if (!(f >= 0)) throw InputError("tracking: the weight multiplier of coordinate '" + name + "' must be >= 0, found " + std::to_string(f));
  }

  // Coordinates: root (pelvis residuals = 0), muscle-driven (reserves), torque-driven (upper limbs).
  for (int c : spec.joints.front().coordinates) root_.push_back(c);
  std::vector<bool> spanned(static_cast<size_t>(n_), false);
  for (int k = 0; k < nm_; ++k) {
    spanned_.push_back(muscles_->paths[static_cast<size_t>(k)].coordinate_index);
    for (int c : spanned_.back()) {
      if (c < 0 || c >= n_) throw std::logic_error("tracking: muscle polynomial not bound to the model");
      spanned[static_cast<size_t>(c)] = true;
    }
    max_force_.push_back(muscles_->parameters[static_cast<size_t>(k)].max_isometric_force);
  }
  // The MTP joints from the model's tree (docs/theory.md, "Coordinate groups"): their moments
  // are not tracked and their reserves have their own bound.
  mtp_ = model::find_coordinate_groups(model).mtp;
  for (int c = 0; c < n_; ++c) {
    if (std::find(root_.begin(), root_.end(), c) != root_.end()) continue;
    (spanned[static_cast<size_t>(c)] ? reserve_ : torque_).push_back(c);
    if (!mtp_[static_cast<size_t>(c)]) tracked_moment_.push_back(c);
  }

  // Shared parameters: the calibrated ones of the contact, then of each effect.
  for (size_t k = 0; k < contact_.parameters().size(); ++k)
    if (contact_.parameters()[k].calibrate) param_.emplace_back(-1, static_cast<int>(k));
  for (size_t e = 0; e < effects_.size(); ++e)
    for (size_t k = 0; k < effects_[e]->parameters().size(); ++k)
      if (effects_[e]->parameters()[k].calibrate && effects_[e]->enabled())
        param_.emplace_back(static_cast<int>(e), static_cast<int>(k));
  np_ = static_cast<int>(param_.size());

  std::vector<std::string> mus = muscles_ ? muscles_->names : std::vector<std::string>{};
  std::vector<std::string> res_names, tq_names, u_names;
  for (int c : reserve_) res_names.push_back(names[static_cast<size_t>(c)]);
  for (int c : torque_) tq_names.push_back(names[static_cast<size_t>(c)]);
  for (const auto& s : contact_.layout().spheres)
    for (const char* ax : {"_x", "_y", "_z"}) u_names.push_back(s.name + ax);
  auto var = [&](const std::string& g, const std::vector<std::string>& e, const std::string& t, int nodes) {
    const int off = layout_.num_variables();
    if (!e.empty()) layout_.add_variables(g, e, t, nodes);
    return off;
  };
  auto con = [&](const std::string& g, const std::vector<std::string>& e, const std::string& t, int nodes) {
    const int off = layout_.num_constraints();
    if (!e.empty()) layout_.add_constraints(g, e, t, nodes);
    return off;
  };
  std::vector<std::string> act_rows;
  for (const auto& m : mus) {
    act_rows.push_back(m + ".deactivation");
    act_rows.push_back(m + ".activation");
  }
  for (auto& tr : trials_) {
    if (tr.intervals < 1) throw InputError("trial '" + tr.name + "': intervals must be ≥ 1");
    if (!(tr.tf > tr.t0)) throw InputError("trial '" + tr.name + "': the window end must follow its start");
    const auto nt = tr.time.size();
    if (nt < 2 || tr.q.rows() != nt || tr.q.cols() != n_ || tr.v.rows() != nt || tr.a.rows() != nt ||
        tr.grf_force.rows() != nt || tr.grf_moment.rows() != nt || tr.joint_moments.rows() != nt ||
        tr.joint_moments.cols() != n_)
      throw InputError("trial '" + tr.name + "': experimental tables must have one row per time and the model's " +
                       std::to_string(n_) + " coordinates");
    if (tr.time[0] > tr.t0 + 1e-9 || tr.time[nt - 1] < tr.tf - 1e-9)
      throw InputError("trial '" + tr.name + "': the data (" + std::to_string(tr.time[0]) + "–" +
                       std::to_string(tr.time[nt - 1]) + " s) do not cover the window " + std::to_string(tr.t0) + "–" +
                       std::to_string(tr.tf) + " s");
    TrialBlock b;
    b.N = tr.intervals;
    b.T = tr.tf - tr.t0;
    b.h = b.T / b.N;
    const int P = 3 * b.N + 1;
    b.q0 = var("q", names, tr.name, P);
    b.v0 = var("v", names, tr.name, P);
    b.F0 = var("tendon_force", mus, tr.name, P);
    b.act0 = var("activation", mus, tr.name, P);
    b.vd0 = var("vdot", names, tr.name, b.N);
    b.dF0 = var("tendon_force_rate", mus, tr.name, b.N);
    b.da0 = var("activation_rate", mus, tr.name, b.N);
    b.res0 = var("reserve", res_names, tr.name, b.N);
    b.tq0 = var("torque", tq_names, tr.name, b.N);
    b.u0 = var("grf", u_names, tr.name, b.N);
    b.rq0 = con("defect_q", names, tr.name, 3 * b.N);
    b.rv0 = con("defect_v", names, tr.name, 3 * b.N);
    b.rF0 = con("defect_tendon_force", mus, tr.name, 3 * b.N);
    b.ra0 = con("defect_activation", mus, tr.name, 3 * b.N);
    b.rdyn0 = con("dynamics", names, tr.name, b.N);
    b.req0 = con("equilibrium", mus, tr.name, b.N);
    b.racts0 = con("activation_dynamics", act_rows, tr.name, b.N);
    b.rcon0 = con("contact", u_names, tr.name, b.N);
    // Experimental data on the grid, scales and bounds (DESIGN.md "Bounds").
    b.q_pts.resize(P, n_);
    for (int p = 0; p < P; ++p) {
      const int i = std::min(p / 3, b.N - 1), j = p - 3 * i;
      b.q_pts.row(p) = interpolate(tr.time, tr.q, tr.t0 + (i + rc_.tau[j]) * b.h).transpose();
    }
    b.q_mesh.resize(b.N + 1, n_);
    b.v_mesh.resize(b.N + 1, n_);
    b.a_mesh.resize(b.N + 1, n_);
    b.f_mesh.resize(b.N + 1, 3);
    b.m_mesh.resize(b.N + 1, 3);
    b.tau_mesh.resize(b.N + 1, n_);
    for (int i = 0; i <= b.N; ++i) {
      const double t = tr.t0 + i * b.h;
      b.q_mesh.row(i) = interpolate(tr.time, tr.q, t).transpose();
      b.v_mesh.row(i) = interpolate(tr.time, tr.v, t).transpose();
      b.a_mesh.row(i) = interpolate(tr.time, tr.a, t).transpose();
      b.f_mesh.row(i) = interpolate(tr.time, tr.grf_force, t).transpose();
      b.m_mesh.row(i) = interpolate(tr.time, tr.grf_moment, t).transpose();
      b.tau_mesh.row(i) = interpolate(tr.time, tr.joint_moments, t).transpose();
    }
    b.q_scale.resize(n_);
    b.q_weight = VectorXd::Ones(n_);
    for (const auto& [name, f] : o_.coordinate_weights) b.q_weight[spec.find_coordinate(name)] = f;
    b.a_scale.resize(n_);
    b.tau_scale.resize(n_);
    b.q_lo.resize(n_), b.q_hi.resize(n_), b.v_lo.resize(n_), b.v_hi.resize(n_), b.a_lo.resize(n_), b.a_hi.resize(n_);
    for (int c = 0; c < n_; ++c) {
      const bool tr_c = spec.coordinates[static_cast<size_t>(c)].motion == model::MotionType::Translational;
      b.q_scale[c] = std::max(0.1 * range_of(b.q_pts, c), tr_c ? 1e-3 : 1.745e-2);
      if (names[static_cast<size_t>(c)] == "pelvis_tx") b.q_scale[c] = 0.01;  // the paper's 0.01 m
      b.a_scale[c] = std::max(0.1 * range_of(b.a_mesh, c), 1.0);
      b.tau_scale[c] = std::max(0.1 * range_of(b.tau_mesh, c), 1.0);
      auto box = [&](const MatrixXd& M, double floor, double& lo, double& hi) {
        const double mn = M.col(c).minCoeff(), mx = M.col(c).maxCoeff(), pad = std::max(o_.bound_margin * (mx - mn), floor);
        lo = mn - pad;
        hi = mx + pad;
      };
      box(b.q_pts, tr_c ? 0.02 : 0.05, b.q_lo[c], b.q_hi[c]);
      {  // Never beyond the model's range, nor the limits given (the polynomials' box), yet always
         // containing the data themselves.
        const auto& cs = spec.coordinates[static_cast<size_t>(c)];
        double lo = cs.range_min, hi = cs.range_max;
        if (auto it = o_.coordinate_limits.find(cs.name); it != o_.coordinate_limits.end())
          lo = std::max(lo, it->second.first), hi = std::min(hi, it->second.second);
        if (hi > lo) {
          const double mn = b.q_pts.col(c).minCoeff(), mx = b.q_pts.col(c).maxCoeff();
          b.q_lo[c] = std::min(std::max(b.q_lo[c], lo), mn);
          b.q_hi[c] = std::max(std::min(b.q_hi[c], hi), mx);
        }
      }
      box(tr.v, tr_c ? 0.2 : 0.5, b.v_lo[c], b.v_hi[c]);
      box(tr.a, 5.0, b.a_lo[c], b.a_hi[c]);
      // A coordinate the data hold constant (locked in IK: MTPs, wrists in the Dorn data) was not
      // measured: it is free within the model's range and not tracked (its weight is zero) —
      // unless the trial's track_constant names it (the data really hold it there).
      const auto& cs = spec.coordinates[static_cast<size_t>(c)];
      const bool keep = std::find(tr.track_constant.begin(), tr.track_constant.end(), cs.name) != tr.track_constant.end();
      if (!keep && range_of(b.q_pts, c) < 1e-9 && range_of(tr.q, c) < 1e-9) {
        b.q_lo[c] = std::max(cs.range_min, b.q_pts(0, c) - (tr_c ? 0.1 : 1.0));
        b.q_hi[c] = std::min(cs.range_max, b.q_pts(0, c) + (tr_c ? 0.1 : 1.0));
        if (!(b.q_hi[c] > b.q_lo[c])) b.q_lo[c] = b.q_pts(0, c) - 0.05, b.q_hi[c] = b.q_pts(0, c) + 0.05;
        b.v_lo[c] = -20, b.v_hi[c] = 20;
        b.a_lo[c] = -2000, b.a_hi[c] = 2000;
        b.a_scale[c] = 200;
        b.untracked.push_back(c);
      }
    }
    // The COM of the data's q (eq. 107b); scaled as the pelvis translations are: 0.01 m fore-aft
    // (the paper's pelvis_tx scale), a tenth of the range (at least 1 mm) vertically and sideways.
    b.com_mesh.resize(b.N + 1, 3);
    for (int i = 0; i <= b.N; ++i) b.com_mesh.row(i) = model_.calc_com(VectorXd(b.q_mesh.row(i).transpose())).transpose();
    b.com_scale = Vector3d(0.01, std::max(0.1 * range_of(b.com_mesh, 1), 1e-3), std::max(0.1 * range_of(b.com_mesh, 2), 1e-3));
    b.f_scale.resize(3);
    b.m_scale.resize(3);
    for (int k = 0; k < 3; ++k) {
      b.f_scale[k] = std::max(0.1 * range_of(b.f_mesh, k), 10.0);
      b.m_scale[k] = std::max(0.1 * range_of(b.m_mesh, k), 1.0);
    }
    b.torque_bound.resize(static_cast<Eigen::Index>(torque_.size()));
    for (size_t k = 0; k < torque_.size(); ++k)
      b.torque_bound[static_cast<Eigen::Index>(k)] = 1.5 * tr.joint_moments.col(torque_[k]).cwiseAbs().maxCoeff() + 10.0;
    blocks_.push_back(std::move(b));
  }
  std::vector<std::string> pnames = parameter_names();
  p0_ = var("parameters", pnames, "", 1);
  bool plane = false;
  for (const auto& [e, k] : param_)
    if (e < 0 && k < 3 * ns_) plane = true;
  if (plane && ns_ > 1) {
    std::vector<std::string> rows;
    for (int i = 1; i < ns_; ++i) rows.push_back(contact_.layout().spheres[static_cast<size_t>(i)].name + "_plane");
    rplane0_ = con("contact_plane", rows, "", 1);
  }

  // ---- Jacobian structure (docs/nlp_layout.md) ----
  auto add = [&](int r, int c, double v) {
    jac_.rows.push_back(r);
    jac_.cols.push_back(c);
    jac_constant_.push_back(v);
  };
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  // Local columns of a node: q v vdot F act dF dact res torque u p.
  const int cq = 0, cv = n_, cF = 3 * n_, cA = cF + nm_, cdF = cA + nm_, cdA = cdF + nm_, cR = cdA + nm_,
            cT = cR + nr, cU = cT + nt, cP = cU + 3 * ns_;
  (void)cdA;
  build_coupling();
  std::vector<std::pair<int, int>> pat;
  for (int r = 0; r < n_; ++r) {
    // τ_r reaches the q, q̇, q̈ of coupled coordinates only (build_coupling).
    for (int c = 0; c < 3 * n_; ++c)
      if (coupled_[r][c % n_]) pat.emplace_back(r, c);
    for (int k = 0; k < nm_; ++k)
      if (std::find(spanned_[static_cast<size_t>(k)].begin(), spanned_[static_cast<size_t>(k)].end(), r) !=
          spanned_[static_cast<size_t>(k)].end())
        pat.emplace_back(r, cF + k);
    for (int k = 0; k < nr; ++k)
      if (reserve_[static_cast<size_t>(k)] == r) pat.emplace_back(r, cR + k);
    for (int k = 0; k < nt; ++k)
      if (torque_[static_cast<size_t>(k)] == r) pat.emplace_back(r, cT + k);
    // A sphere's force acts on the coordinates of its path to the root.
    for (int k = 0; k < 3 * ns_; ++k)
      if (on_sphere_path(k / 3, r)) pat.emplace_back(r, cU + k);
    for (int k = 0; k < np_; ++k) pat.emplace_back(r, cP + k);
  }
  for (int k = 0; k < nm_; ++k) {
    std::vector<int> sp = spanned_[static_cast<size_t>(k)];
    std::sort(sp.begin(), sp.end());
    for (int c : sp) pat.emplace_back(n_ + k, cq + c);
    for (int c : sp) pat.emplace_back(n_ + k, cv + c);
    pat.emplace_back(n_ + k, cF + k);
    pat.emplace_back(n_ + k, cA + k);
    pat.emplace_back(n_ + k, cdF + k);
  }
  for (int j = 0; j < 3 * ns_; ++j) {
    for (int c = 0; c < 2 * n_; ++c)
      if (on_sphere_path(j / 3, c % n_)) pat.emplace_back(n_ + nm_ + j, c);
    pat.emplace_back(n_ + nm_ + j, cU + j);
    for (int k = 0; k < np_; ++k) pat.emplace_back(n_ + nm_ + j, cP + k);
  }
  for (size_t t = 0; t < blocks_.size(); ++t) {
    auto& b = blocks_[t];
    // Collocation defects (eq. 93, divided by h): Σ_k D_jk x_k / h − u = 0, linear.
    auto defects = [&](int row0, int x0, int u0, int width, bool u_at_point) {
      for (int i = 0; i < b.N; ++i)
        for (int j = 0; j < 3; ++j)
          for (int c = 0; c < width; ++c) {
            const int row = row0 + (3 * i + j) * width + c;
            for (int k = 0; k < 4; ++k) add(row, x0 + (3 * i + k) * width + c, rc_.D(j, k) / b.h);
            add(row, u_at_point ? u0 + (3 * i + j + 1) * width + c : u0 + i * width + c, -1.0);
          }
    };
    defects(b.rq0, b.q0, b.v0, n_, true);
    defects(b.rv0, b.v0, b.vd0, n_, false);
    if (nm_ > 0) {
      defects(b.rF0, b.F0, b.dF0, nm_, false);
      defects(b.ra0, b.act0, b.da0, nm_, false);
    }
    // Activation dynamics (eqs. 70–71), linear: ȧ + a/τ_deact ≥ 0, ȧ − (1 − a)/τ_act ≤ 0.
    for (int i = 0; i < b.N; ++i)
      for (int k = 0; k < nm_; ++k) {
        const int row = b.racts0 + i * 2 * nm_ + 2 * k;
        add(row, b.act0 + 3 * i * nm_ + k, 1.0 / o_.tau_deact);
        add(row, b.da0 + i * nm_ + k, 1.0);
        add(row + 1, b.act0 + 3 * i * nm_ + k, 1.0 / o_.tau_act);
        add(row + 1, b.da0 + i * nm_ + k, 1.0);
      }
    // Node blocks: dynamics, equilibrium, contact rows at each interval start.
    for (int i = 0; i < b.N; ++i) {
      b.jac_start.push_back(static_cast<int>(jac_.size()));
      const auto cols = node_columns(static_cast<int>(t), i);
      for (const auto& [r, c] : pat) {
        const int row = r < n_ ? b.rdyn0 + i * n_ + r
                        : r < n_ + nm_ ? b.req0 + i * nm_ + (r - n_)
                                       : b.rcon0 + i * 3 * ns_ + (r - n_ - nm_);
        add(row, cols[static_cast<size_t>(c)], 0.0);
      }
    }
  }
  node_pattern_.assign(1, pat);
  if (rplane0_ >= 0) {
    plane_entry_ = static_cast<int>(jac_.size());
    for (int r = 0; r < ns_ - 1; ++r)
      for (int k = 0; k < np_; ++k) add(rplane0_ + r, p0_ + k, 0.0);
  }
  build_hessian_pattern();
  build_hessian_groups();
}

std::vector<std::string> TrackingProblem::parameter_names() const {
  std::vector<std::string> out;
  for (const auto& [e, k] : param_) {
    const effects::Effect& eff = e < 0 ? static_cast<const effects::Effect&>(contact_) : *effects_[static_cast<size_t>(e)];
    out.push_back(eff.name() + "." + eff.parameters()[static_cast<size_t>(k)].name);
  }
  return out;
}

Eigen::VectorXd TrackingProblem::parameter_values(const VectorXd& x) const { return x.segment(p0_, np_); }

std::vector<std::string> TrackingProblem::reserve_coordinates() const {
  std::vector<std::string> out;
  for (int c : reserve_) out.push_back(model_.spec().coordinates[static_cast<size_t>(c)].name);
  return out;
}

std::vector<std::string> TrackingProblem::torque_coordinates() const {
  std::vector<std::string> out;
  for (int c : torque_) out.push_back(model_.spec().coordinates[static_cast<size_t>(c)].name);
  return out;
}

void TrackingProblem::apply_parameters(const VectorXd& x) const {
  for (int k = 0; k < np_; ++k) {
    const auto [e, j] = param_[static_cast<size_t>(k)];
    if (e < 0)
      contact_.assign(j, x[p0_ + k]);
    else
      effects_[static_cast<size_t>(e)]->assign(j, x[p0_ + k]);
  }
}

const effects::FootContact& TrackingProblem::contact_with(const VectorXd& x) const {
  apply_parameters(x);
  return contact_;
}

const std::vector<std::shared_ptr<effects::Effect>>& TrackingProblem::effects_with(const VectorXd& x) const {
  apply_parameters(x);
  return effects_;
}

std::vector<int> TrackingProblem::node_columns(int t, int i) const {
  const auto& b = blocks_[static_cast<size_t>(t)];
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  std::vector<int> c;
  c.reserve(static_cast<size_t>(3 * n_ + 4 * nm_ + nr + nt + 3 * ns_ + np_));
  for (int k = 0; k < n_; ++k) c.push_back(b.q0 + 3 * i * n_ + k);
  for (int k = 0; k < n_; ++k) c.push_back(b.v0 + 3 * i * n_ + k);
  for (int k = 0; k < n_; ++k) c.push_back(b.vd0 + i * n_ + k);
  for (int k = 0; k < nm_; ++k) c.push_back(b.F0 + 3 * i * nm_ + k);
  for (int k = 0; k < nm_; ++k) c.push_back(b.act0 + 3 * i * nm_ + k);
  for (int k = 0; k < nm_; ++k) c.push_back(b.dF0 + i * nm_ + k);
  for (int k = 0; k < nm_; ++k) c.push_back(b.da0 + i * nm_ + k);
  for (int k = 0; k < nr; ++k) c.push_back(b.res0 + i * nr + k);
  for (int k = 0; k < nt; ++k) c.push_back(b.tq0 + i * nt + k);
  for (int k = 0; k < 3 * ns_; ++k) c.push_back(b.u0 + i * 3 * ns_ + k);
  for (int k = 0; k < np_; ++k) c.push_back(p0_ + k);
  return c;
}

void TrackingProblem::node(const VectorXd& x, int t, int i, bool derivatives, NodeEval& e) const {
  const auto cols = node_columns(t, i);
  const int NC = static_cast<int>(cols.size());
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  const int cq = 0, cv = n_, ca = 2 * n_, cF = 3 * n_, cA = cF + nm_, cdF = cA + nm_, cR = cdF + 2 * nm_, cT = cR + nr,
            cU = cT + nt, cP = cU + 3 * ns_;
  auto seg = [&](int c0, int len) {
    VectorXd s(len);
    for (int k = 0; k < len; ++k) s[k] = x[cols[static_cast<size_t>(c0 + k)]];
    return s;
  };
  const VectorXd q = seg(cq, n_), v = seg(cv, n_), vd = seg(ca, n_), F = seg(cF, nm_), A = seg(cA, nm_),
                 dF = seg(cdF, nm_), u = seg(cU, 3 * ns_);
  // Parameter columns of each effect's parameters (−1: fixed).
  std::vector<int> cpar(contact_.parameters().size(), -1);
  std::vector<std::vector<int>> epar(effects_.size());
  for (size_t k = 0; k < effects_.size(); ++k) epar[k].assign(effects_[k]->parameters().size(), -1);
  for (int k = 0; k < np_; ++k) {
    const auto [ef, j] = param_[static_cast<size_t>(k)];
    (ef < 0 ? cpar : epar[static_cast<size_t>(ef)])[static_cast<size_t>(j)] = cP + k;
  }
  const auto C = contact_.calc(model_, q, v);
  std::vector<effects::EffectOutput> E;
  for (const auto& eff : effects_) E.push_back(eff->calc(model_, q, v));
  std::vector<model::ExternalLoad> loads;
  for (int s = 0; s < ns_; ++s)
    loads.push_back({C.loads[static_cast<size_t>(s)].body, C.loads[static_cast<size_t>(s)].point, u.segment<3>(3 * s),
                     Vector3d::Zero()});
  for (const auto& o : E)
    for (const auto& L : o.loads) loads.push_back({L.body, L.point, L.force, Vector3d::Zero()});

  const int rows = n_ + nm_ + 3 * ns_;
  e.force_model.resize(3, ns_);
  for (int s = 0; s < ns_; ++s) e.force_model.col(s) = C.loads[static_cast<size_t>(s)].force;
  // Effects' generalized forces (the MTP spring) act on the applied side.
  VectorXd tau_e = VectorXd::Zero(n_);
  for (const auto& o : E) tau_e += o.tau;
  muscle::MuscleSetEvaluation m;
  if (nm_ > 0) m = muscle::evaluate_muscles(*muscles_, q, v, A, F, dF);
  VectorXd tau_m = nm_ > 0 ? m.tau : VectorXd::Zero(n_);

  model::InverseDynamicsDerivatives id;
  if (derivatives)
    id = model_.calc_inverse_dynamics_derivatives(q, v, vd, loads);
  else
    id.tau = model_.calc_inverse_dynamics(q, v, vd, loads);
  // Dynamics rows (DESIGN.md): τ_ID − τ_m − reserves/torques − τ_effects = 0.
  VectorXd act = VectorXd::Zero(n_);
  for (int k = 0; k < nr; ++k) act[reserve_[static_cast<size_t>(k)]] = x[cols[static_cast<size_t>(cR + k)]];
  for (int k = 0; k < nt; ++k) act[torque_[static_cast<size_t>(k)]] = x[cols[static_cast<size_t>(cT + k)]];
  e.dyn = id.tau - tau_m - act - tau_e;
  e.eq = nm_ > 0 ? m.residual : VectorXd();
  e.con.resize(3 * ns_);
  for (int s = 0; s < ns_; ++s) e.con.segment<3>(3 * s) = u.segment<3>(3 * s) - C.loads[static_cast<size_t>(s)].force;
  // Simulated GRF of the foot: Σ u, and Σ (p − c) × u about the trial's moment point.
  const Vector3d c0 = trials_[static_cast<size_t>(t)].moment_point;
  e.force.setZero();
  e.moment.setZero();
  for (int s = 0; s < ns_; ++s) {
    e.force += u.segment<3>(3 * s);
    e.moment += (C.loads[static_cast<size_t>(s)].point - c0).cross(Vector3d(u.segment<3>(3 * s)));
  }
  e.tau_sim = tau_m + act + tau_e;
  for (int c : root_) e.tau_sim[c] = 0;
  MatrixXd dcom_dq;
  if (o_.com_weight > 0) e.com = derivatives ? model_.calc_com(q, dcom_dq) : model_.calc_com(q);
  if (!derivatives) return;
  if (o_.com_weight > 0) {
    e.dcom.setZero(3, NC);
    e.dcom.middleCols(cq, n_) = dcom_dq;
  }

  e.J.setZero(rows, NC);
  e.dgrf.setZero(6, NC);
  e.dtau_sim.setZero(n_, NC);
  auto add_param_cols = [&](Eigen::Ref<MatrixXd> dst, const MatrixXd& src, const std::vector<int>& map, double sign) {
    for (size_t j = 0; j < map.size(); ++j)
      if (map[j] >= 0) dst.col(map[j]) += sign * src.col(static_cast<Eigen::Index>(j));
  };
  auto Jd = e.J.topRows(n_);
  Jd.middleCols(cq, n_) = id.dtau_dq;
  Jd.middleCols(cv, n_) = id.dtau_dv;
  Jd.middleCols(ca, n_) = id.dtau_da;
  int load = 0;
  for (int s = 0; s < ns_; ++s, ++load) {
    const auto& L = C.loads[static_cast<size_t>(s)];
    const MatrixXd dP = id.dtau_dpoints.middleCols<3>(3 * load);
    Jd.middleCols(cU + 3 * s, 3) = id.dtau_dloads.middleCols<3>(6 * load);
    Jd.middleCols(cq, n_) += dP * L.dpoint_dq;
    Jd.middleCols(cv, n_) += dP * L.dpoint_dv;
    add_param_cols(Jd, dP * L.dpoint_dp, cpar, 1.0);
  }
  for (size_t k = 0; k < E.size(); ++k)
    for (const auto& L : E[k].loads) {
      const MatrixXd dP = id.dtau_dpoints.middleCols<3>(3 * load), dFo = id.dtau_dloads.middleCols<3>(6 * load);
      ++load;
      Jd.middleCols(cq, n_) += dP * L.dpoint_dq + dFo * L.dforce_dq;
      Jd.middleCols(cv, n_) += dP * L.dpoint_dv + dFo * L.dforce_dv;
      add_param_cols(Jd, dP * L.dpoint_dp + dFo * L.dforce_dp, epar[k], 1.0);
    }
  MatrixXd dtau_e_dq = MatrixXd::Zero(n_, n_), dtau_e_dv = MatrixXd::Zero(n_, n_);
  for (size_t k = 0; k < E.size(); ++k) {
    dtau_e_dq += E[k].dtau_dq;
    dtau_e_dv += E[k].dtau_dv;
    add_param_cols(Jd, E[k].dtau_dp, epar[k], -1.0);
    add_param_cols(e.dtau_sim, E[k].dtau_dp, epar[k], 1.0);
  }
  Jd.middleCols(cq, n_) -= dtau_e_dq;
  Jd.middleCols(cv, n_) -= dtau_e_dv;
  e.dtau_sim.middleCols(cq, n_) += dtau_e_dq;
  e.dtau_sim.middleCols(cv, n_) += dtau_e_dv;
  if (nm_ > 0) {
    Jd.middleCols(cq, n_) -= m.dtau_dq;
    Jd.middleCols(cF, nm_) -= m.dtau_dF;
    e.dtau_sim.middleCols(cq, n_) += m.dtau_dq;
    e.dtau_sim.middleCols(cF, nm_) += m.dtau_dF;
    auto Je = e.J.middleRows(n_, nm_);
    Je.middleCols(cq, n_) = m.dres_dq;
    Je.middleCols(cv, n_) = m.dres_dv;
    Je.middleCols(cF, nm_).diagonal() = m.dres_dF;
    Je.middleCols(cA, nm_).diagonal() = m.dres_da;
    Je.middleCols(cdF, nm_).diagonal() = m.dres_ddF;
  }
  for (int k = 0; k < nr; ++k) {
    Jd(reserve_[static_cast<size_t>(k)], cR + k) = -1;
    e.dtau_sim(reserve_[static_cast<size_t>(k)], cR + k) = 1;
  }
  for (int k = 0; k < nt; ++k) {
    Jd(torque_[static_cast<size_t>(k)], cT + k) = -1;
    e.dtau_sim(torque_[static_cast<size_t>(k)], cT + k) = 1;
  }
  for (int c : root_) e.dtau_sim.row(c).setZero();
  for (int s = 0; s < ns_; ++s) {
    const auto& L = C.loads[static_cast<size_t>(s)];
    auto Jc = e.J.middleRows(n_ + nm_ + 3 * s, 3);
    Jc.middleCols(cU + 3 * s, 3).setIdentity();
    Jc.middleCols(cq, n_) = -L.dforce_dq;
    Jc.middleCols(cv, n_) = -L.dforce_dv;
    add_param_cols(Jc, L.dforce_dp, cpar, -1.0);
    const Vector3d us = u.segment<3>(3 * s);
    e.dgrf.block(0, cU + 3 * s, 3, 3).setIdentity();
    e.dgrf.block(3, cU + 3 * s, 3, 3) = skew(L.point - c0);
    const Eigen::Matrix3d mu = -skew(us);  // ∂((p − c) × u)/∂p
    e.dgrf.block(3, cq, 3, n_) += mu * L.dpoint_dq;
    e.dgrf.block(3, cv, 3, n_) += mu * L.dpoint_dv;
    add_param_cols(e.dgrf.middleRows(3, 3), mu * L.dpoint_dp, cpar, 1.0);
  }
}

void TrackingProblem::bounds(VectorXd& xl, VectorXd& xu, VectorXd& gl, VectorXd& gu) const {
  xl = VectorXd::Constant(num_variables(), -kInf);
  xu = VectorXd::Constant(num_variables(), kInf);
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  for (const auto& b : blocks_) {
    const int P = 3 * b.N + 1;
    for (int p = 0; p < P; ++p) {
      xl.segment(b.q0 + p * n_, n_) = b.q_lo;
      xu.segment(b.q0 + p * n_, n_) = b.q_hi;
      xl.segment(b.v0 + p * n_, n_) = b.v_lo;
      xu.segment(b.v0 + p * n_, n_) = b.v_hi;
      xl.segment(b.F0 + p * nm_, nm_).setZero();
      xu.segment(b.F0 + p * nm_, nm_).setConstant(o_.tendon_force_upper);
      xl.segment(b.act0 + p * nm_, nm_).setConstant(o_.activation_lower);
      xu.segment(b.act0 + p * nm_, nm_).setConstant(o_.activation_upper);
    }
    for (int i = 0; i < b.N; ++i) {
      xl.segment(b.vd0 + i * n_, n_) = b.a_lo;
      xu.segment(b.vd0 + i * n_, n_) = b.a_hi;
      xl.segment(b.dF0 + i * nm_, nm_).setConstant(-o_.tendon_force_rate_bound);
      xu.segment(b.dF0 + i * nm_, nm_).setConstant(o_.tendon_force_rate_bound);
      xl.segment(b.da0 + i * nm_, nm_).setConstant(-1.0 / o_.tau_deact);
      xu.segment(b.da0 + i * nm_, nm_).setConstant(1.0 / o_.tau_act);
      for (int k = 0; k < nr; ++k) {
        const bool mtp = mtp_[static_cast<size_t>(reserve_[static_cast<size_t>(k)])];
        const double bound = mtp ? o_.mtp_reserve_bound : o_.reserve_bound;
        xl[b.res0 + i * nr + k] = -bound;
        xu[b.res0 + i * nr + k] = bound;
      }
      for (int k = 0; k < nt; ++k) {
        xl[b.tq0 + i * nt + k] = -b.torque_bound[k];
        xu[b.tq0 + i * nt + k] = b.torque_bound[k];
      }
      for (int s = 0; s < ns_; ++s)
        for (int k = 0; k < 3; ++k) {
          const int j = b.u0 + i * 3 * ns_ + 3 * s + k;
          xl[j] = k == 1 ? -0.05 * weight_ : -o_.grf_bound_bw * weight_;
          xu[j] = o_.grf_bound_bw * weight_;
        }
    }
  }
  for (int k = 0; k < np_; ++k) {
    const auto [e, j] = param_[static_cast<size_t>(k)];
    const auto& par = (e < 0 ? contact_.parameters() : effects_[static_cast<size_t>(e)]->parameters())[static_cast<size_t>(j)];
    xl[p0_ + k] = par.lower;
    xu[p0_ + k] = par.upper;
  }
  gl = VectorXd::Zero(num_constraints());
  gu = VectorXd::Zero(num_constraints());
  for (const auto& b : blocks_)
    for (int i = 0; i < b.N; ++i)
      for (int k = 0; k < nm_; ++k) {
        gu[b.racts0 + i * 2 * nm_ + 2 * k] = kInf;       // ȧ + a/τ_deact ≥ 0
        gl[b.racts0 + i * 2 * nm_ + 2 * k + 1] = -kInf;  // ȧ − (1 − a)/τ_act ≤ 0 (its constant moves to the bound)
        gu[b.racts0 + i * 2 * nm_ + 2 * k + 1] = 1.0 / o_.tau_act;
      }
}

Eigen::VectorXd TrackingProblem::row_scale() const {
  VectorXd r = VectorXd::Ones(num_constraints());
  const double bwh = weight_ * o_.height;
  const auto& coords = model_.spec().coordinates;
  for (const auto& b : blocks_) {
    for (int p = 0; p < 3 * b.N; ++p)
      for (int c = 0; c < n_; ++c) {
        r[b.rq0 + p * n_ + c] = 2.0 / (b.v_hi[c] - b.v_lo[c]);
        r[b.rv0 + p * n_ + c] = 2.0 / (b.a_hi[c] - b.a_lo[c]);
      }
    for (int p = 0; p < 3 * b.N * nm_; ++p) {
      r[b.rF0 + p] = 1.0 / o_.tendon_force_rate_bound;
      r[b.ra0 + p] = o_.tau_act;
    }
    for (int i = 0; i < b.N; ++i) {
      for (int c = 0; c < n_; ++c)
        r[b.rdyn0 + i * n_ + c] =
            coords[static_cast<size_t>(c)].motion == model::MotionType::Translational ? 1.0 / weight_ : 1.0 / bwh;
      for (int k = 0; k < 2 * nm_; ++k) r[b.racts0 + i * 2 * nm_ + k] = o_.tau_act;
      for (int k = 0; k < 3 * ns_; ++k) r[b.rcon0 + i * 3 * ns_ + k] = 1.0 / weight_;
    }
  }
  if (rplane0_ >= 0)
    for (int k = 0; k < ns_ - 1; ++k) r[rplane0_ + k] = 100.0;  // per cm
  return r;
}

void TrackingProblem::set_initial_guess(VectorXd x) {
  if (x.size() != 0 && x.size() != num_variables())
    throw std::invalid_argument("TrackingProblem::set_initial_guess: " + std::to_string(x.size()) + " values for " +
                                std::to_string(num_variables()) + " variables");
  warm_start_ = std::move(x);
}

Eigen::VectorXd TrackingProblem::variable_times() const {
  VectorXd t = VectorXd::Constant(num_variables(), std::numeric_limits<double>::quiet_NaN());
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const auto& b = blocks_[k];
    const double t0 = trials_[k].t0;
    for (int p = 0; p <= 3 * b.N; ++p) {
      const int i = std::min(p / 3, b.N - 1), j = p - 3 * i;
      const double tp = t0 + (i + rc_.tau[j]) * b.h;
      t.segment(b.q0 + p * n_, n_).setConstant(tp);
      t.segment(b.v0 + p * n_, n_).setConstant(tp);
      t.segment(b.F0 + p * nm_, nm_).setConstant(tp);
      t.segment(b.act0 + p * nm_, nm_).setConstant(tp);
    }
    for (int i = 0; i < b.N; ++i) {
      const double ti = t0 + i * b.h;
      t.segment(b.vd0 + i * n_, n_).setConstant(ti);
      t.segment(b.dF0 + i * nm_, nm_).setConstant(ti);
      t.segment(b.da0 + i * nm_, nm_).setConstant(ti);
      t.segment(b.res0 + i * nr, nr).setConstant(ti);
      t.segment(b.tq0 + i * nt, nt).setConstant(ti);
      t.segment(b.u0 + i * 3 * ns_, 3 * ns_).setConstant(ti);
    }
  }
  return t;
}

void TrackingProblem::set_hessian_mode(const std::string& mode) {
  if (mode != "differenced" && mode != "gauss-newton")
    throw std::invalid_argument("TrackingProblem::set_hessian_mode: '" + mode + "', expected differenced or gauss-newton");
  o_.hessian = mode;
}

Eigen::VectorXd TrackingProblem::initial_guess() const { return warm_start_.size() ? warm_start_ : default_guess(); }

Eigen::VectorXd TrackingProblem::default_guess() const {
  VectorXd x = VectorXd::Zero(num_variables());
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  (void)nr;
  for (size_t t = 0; t < blocks_.size(); ++t) {
    const auto& b = blocks_[t];
    const auto& tr = trials_[t];
    for (int p = 0; p <= 3 * b.N; ++p) {
      const int i = std::min(p / 3, b.N - 1), j = p - 3 * i;
      const double time = tr.t0 + (i + rc_.tau[j]) * b.h;
      x.segment(b.q0 + p * n_, n_) = b.q_pts.row(p).transpose();
      x.segment(b.v0 + p * n_, n_) = interpolate(tr.time, tr.v, time);
      x.segment(b.F0 + p * nm_, nm_).setConstant(0.1);  // Falisse et al. 2019a
      x.segment(b.act0 + p * nm_, nm_).setConstant(0.1);
    }
    for (int i = 0; i < b.N; ++i) {
      x.segment(b.vd0 + i * n_, n_) = b.a_mesh.row(i).transpose();
      x.segment(b.dF0 + i * nm_, nm_).setConstant(0.01);
      x.segment(b.da0 + i * nm_, nm_).setConstant(0.01);
      for (int k = 0; k < nt; ++k) x[b.tq0 + i * nt + k] = b.tau_mesh(i, torque_[static_cast<size_t>(k)]);
    }
  }
  for (int k = 0; k < np_; ++k) {
    const auto [e, j] = param_[static_cast<size_t>(k)];
    x[p0_ + k] = (e < 0 ? contact_.parameters() : effects_[static_cast<size_t>(e)]->parameters())[static_cast<size_t>(j)].value;
  }
  if (o_.initial_guess == "consistent") {
    apply_parameters(x);
    VectorXd xl, xu, gl, gu;
    bounds(xl, xu, gl, gu);
    for (const auto& b : blocks_) {
      for (int p = 0; p <= 3 * b.N; ++p)
        if (nm_ > 0) {
          const VectorXd F = muscle::calc_isometric_tendon_force(*muscles_, x.segment(b.q0 + p * n_, n_), 0.1);
          x.segment(b.F0 + p * nm_, nm_) = F.cwiseMax(0.0).cwiseMin(o_.tendon_force_upper);
        }
      for (int i = 0; i < b.N; ++i) {
        const auto C = contact_.calc(model_, x.segment(b.q0 + 3 * i * n_, n_), x.segment(b.v0 + 3 * i * n_, n_));
        for (int s = 0; s < ns_; ++s)
          for (int k = 0; k < 3; ++k) {
            const int j = b.u0 + i * 3 * ns_ + 3 * s + k;
            x[j] = std::min(xu[j], std::max(xl[j], C.loads[static_cast<size_t>(s)].force[k]));
          }
      }
    }
  } else if (o_.initial_guess != "paper") {
    throw InputError("tracking: initial_guess '" + o_.initial_guess + "': expected \"paper\" or \"consistent\"");
  }
  return x;
}

double TrackingProblem::trial_objective(const VectorXd& x, int t, VectorXd* grad) const {
  const auto& b = blocks_[static_cast<size_t>(t)];
  const double* w = o_.weights.w;
  const int nr = static_cast<int>(reserve_.size());
  const double Fsum = std::accumulate(max_force_.begin(), max_force_.end(), 0.0);
  double J = 0;
  const double k = 1.0 / b.T;  // every integral is a time average over the window
  for (int i = 0; i < b.N; ++i) {
    // States at the collocation points, Radau quadrature (eq. 94).
    for (int j = 1; j <= 3; ++j) {
      const int p = 3 * i + j;
      const double wq = k * b.h * rc_.weights[j - 1];
      for (int c = 0; c < n_; ++c) {
        if (b.is_untracked(c)) continue;
        const double d = (x[b.q0 + p * n_ + c] - b.q_pts(p, c)) / b.q_scale[c], wqc = wq * w[0] * b.q_weight[c];
        J += wqc * d * d;
        if (grad) (*grad)[b.q0 + p * n_ + c] += wqc * 2 * d / b.q_scale[c];
      }
      for (int m = 0; m < nm_; ++m) {
        const double a = x[b.act0 + p * nm_ + m];
        J += wq * w[2] * max_force_[static_cast<size_t>(m)] * a * a / Fsum;
        if (grad) (*grad)[b.act0 + p * nm_ + m] += wq * w[2] * max_force_[static_cast<size_t>(m)] * 2 * a / Fsum;
      }
    }
    // Controls and the contact and moment tracking at the interval start (rectangle rule).
    const double wc = k * b.h;
    auto sq = [&](int idx, double scale, double weight) {
      const double d = x[idx] / scale;
      J += wc * weight * d * d;
      if (grad) (*grad)[idx] += wc * weight * 2 * d / scale;
    };
    for (int r = 0; r < nr; ++r) {
      const bool mtp = mtp_[static_cast<size_t>(reserve_[static_cast<size_t>(r)])];
      sq(b.res0 + i * nr + r, mtp ? o_.mtp_reserve_bound : o_.reserve_bound, w[3]);
    }
    for (int c = 0; c < n_; ++c) sq(b.vd0 + i * n_ + c, b.a_scale[c], w[4]);
    for (int m = 0; m < nm_; ++m) {
      sq(b.dF0 + i * nm_ + m, o_.tendon_force_rate_bound, w[4]);
      sq(b.da0 + i * nm_ + m, 1.0 / o_.tau_act, w[4]);
    }
    const NodeEval& e = cached(x, t, i, grad != nullptr);
    const auto cols = node_columns(t, i);
    auto track = [&](double sim, double exp, double scale, double weight, const auto& drow) {
      const double d = (sim - exp) / scale;
      J += wc * weight * d * d;
      if (grad)
        for (size_t c = 0; c < cols.size(); ++c)
          if (drow[static_cast<Eigen::Index>(c)] != 0) (*grad)[cols[c]] += wc * weight * 2 * d / scale * drow[static_cast<Eigen::Index>(c)];
    };
    static const Eigen::RowVectorXd none;
    for (int a = 0; a < 3; ++a) {
      track(e.force[a], b.f_mesh(i, a), b.f_scale[a], w[0] * o_.grf_weight, grad ? Eigen::RowVectorXd(e.dgrf.row(a)) : none);
      track(e.moment[a], b.m_mesh(i, a), b.m_scale[a], w[0] * o_.grf_weight, grad ? Eigen::RowVectorXd(e.dgrf.row(3 + a)) : none);
    }
    for (int c : tracked_moment_)
      track(e.tau_sim[c], b.tau_mesh(i, c), b.tau_scale[c], w[1], grad ? Eigen::RowVectorXd(e.dtau_sim.row(c)) : none);
    if (o_.com_weight > 0)
      for (int a = 0; a < 3; ++a)
        track(e.com[a], b.com_mesh(i, a), b.com_scale[a], w[0] * o_.com_weight, grad ? Eigen::RowVectorXd(e.dcom.row(a)) : none);
    // The stance floor (eq. 107c): one-sided, active only below the fraction of the tracked force.
    const double floor = o_.grf_floor_fraction * b.f_mesh(i, 1);
    if (o_.grf_floor_weight > 0 && e.force[1] < floor)
      track(e.force[1], floor, b.f_scale[1], w[0] * o_.grf_floor_weight, grad ? Eigen::RowVectorXd(e.dgrf.row(1)) : none);
  }
  // The GRF step (eq. 107d): G_a(i) = Σ_s u_s,a(i) is linear in the controls.
  if (o_.grf_step_weight > 0) {
    const double wc = k * b.h * w[0] * o_.grf_step_weight;
    auto sum = [&](int i, int a) {
      double g = 0;
      for (int s = 0; s < ns_; ++s) g += x[b.u0 + i * 3 * ns_ + 3 * s + a];
      return g;
    };
    for (int i = 0; i + 1 < b.N; ++i)
      for (int a = 0; a < 3; ++a) {
        const double d = (sum(i + 1, a) - sum(i, a)) / b.f_scale[a];
        J += wc * d * d;
        if (grad)
          for (int s = 0; s < ns_; ++s) {
            (*grad)[b.u0 + (i + 1) * 3 * ns_ + 3 * s + a] += wc * 2 * d / b.f_scale[a];
            (*grad)[b.u0 + i * 3 * ns_ + 3 * s + a] -= wc * 2 * d / b.f_scale[a];
          }
      }
  }
  return J;
}

double TrackingProblem::objective(const VectorXd& x) const {
  apply_parameters(x);
  double J = 0;
  for (int t = 0; t < static_cast<int>(blocks_.size()); ++t) J += trial_objective(x, t, nullptr);
  return J;
}

void TrackingProblem::gradient(const VectorXd& x, VectorXd& g) const {
  apply_parameters(x);
  g = VectorXd::Zero(num_variables());
  for (int t = 0; t < static_cast<int>(blocks_.size()); ++t) trial_objective(x, t, &g);
}

void TrackingProblem::constraints(const VectorXd& x, VectorXd& g) const {
  apply_parameters(x);
  g = VectorXd::Zero(num_constraints());
  // Linear rows from the constant Jacobian entries (defects, activation dynamics).
  for (size_t k = 0; k < jac_.size(); ++k)
    if (jac_constant_[k] != 0) g[jac_.rows[k]] += jac_constant_[k] * x[jac_.cols[k]];
  for (int t = 0; t < static_cast<int>(blocks_.size()); ++t) {
    const auto& b = blocks_[static_cast<size_t>(t)];
    for (int i = 0; i < b.N; ++i) {
      const NodeEval& e = cached(x, t, i, false);
      g.segment(b.rdyn0 + i * n_, n_) = e.dyn;
      if (nm_ > 0) g.segment(b.req0 + i * nm_, nm_) = e.eq;
      g.segment(b.rcon0 + i * 3 * ns_, 3 * ns_) = e.con;
    }
  }
  if (rplane0_ >= 0) {
    VectorXd r;
    MatrixXd Jp;
    contact_.calc_plane_constraint(model_, r, Jp);
    g.segment(rplane0_, ns_ - 1) = r;
  }
}

void TrackingProblem::jacobian_values(const VectorXd& x, VectorXd& values) const {
  apply_parameters(x);
  values = Eigen::Map<const VectorXd>(jac_constant_.data(), static_cast<Eigen::Index>(jac_constant_.size()));
  const auto& pat = node_pattern_.front();
  for (int t = 0; t < static_cast<int>(blocks_.size()); ++t) {
    const auto& b = blocks_[static_cast<size_t>(t)];
    for (int i = 0; i < b.N; ++i) {
      const NodeEval& e = cached(x, t, i, true);
      int k = b.jac_start[static_cast<size_t>(i)];
      for (const auto& [r, c] : pat) values[k++] = e.J(r, c);
    }
  }
  if (rplane0_ >= 0) {
    VectorXd r;
    MatrixXd Jp;
    contact_.calc_plane_constraint(model_, r, Jp);
    int k = plane_entry_;
    for (int row = 0; row < ns_ - 1; ++row)
      for (int j = 0; j < np_; ++j) {
        const auto [ef, idx] = param_[static_cast<size_t>(j)];
        values[k++] = ef < 0 ? Jp(row, idx) : 0.0;
      }
  }
}

TrialSolution TrackingProblem::solution(const VectorXd& x, int t) const {
  apply_parameters(x);
  const auto& b = blocks_[static_cast<size_t>(t)];
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  TrialSolution s;
  s.name = trials_[static_cast<size_t>(t)].name;
  s.untracked = b.untracked;
  const int M = b.N + 1;
  s.time.resize(M);
  for (auto* m : {&s.q, &s.v, &s.vdot, &s.joint_moments}) m->setZero(M, n_);
  s.activation.setZero(M, nm_);
  s.tendon_force.setZero(M, nm_);
  s.reserves.setZero(M, nr);
  s.torques.setZero(M, nt);
  for (auto* m : {&s.grf_force, &s.grf_moment, &s.grf_force_model}) m->setZero(M, 3);
  s.pelvis_residuals.setZero(M, static_cast<Eigen::Index>(root_.size()));
  NodeEval e;
  for (int i = 0; i < M; ++i) {
    const int ii = std::min(i, b.N - 1);
    s.time[i] = trials_[static_cast<size_t>(t)].t0 + i * b.h;
    s.q.row(i) = x.segment(b.q0 + 3 * i * n_, n_).transpose();
    s.v.row(i) = x.segment(b.v0 + 3 * i * n_, n_).transpose();
    s.activation.row(i) = x.segment(b.act0 + 3 * i * nm_, nm_).transpose();
    s.tendon_force.row(i) = x.segment(b.F0 + 3 * i * nm_, nm_).transpose();
    s.vdot.row(i) = x.segment(b.vd0 + ii * n_, n_).transpose();
    s.reserves.row(i) = x.segment(b.res0 + ii * nr, nr).transpose();
    s.torques.row(i) = x.segment(b.tq0 + ii * nt, nt).transpose();
    node(x, t, ii, false, e);
    s.grf_force.row(i) = e.force.transpose();
    s.grf_moment.row(i) = e.moment.transpose();
    s.grf_force_model.row(i) = e.force_model.rowwise().sum().transpose();
    s.joint_moments.row(i) = e.tau_sim.transpose();
    for (size_t k = 0; k < root_.size(); ++k) s.pelvis_residuals(i, static_cast<Eigen::Index>(k)) = e.dyn[root_[k]];
  }
  s.q_exp = b.q_mesh;
  s.grf_force_exp = b.f_mesh;
  s.grf_moment_exp = b.m_mesh;
  s.joint_moments_exp = b.tau_mesh;
  return s;
}

}  // namespace sprintsim::problem

// ---- Hessian of the Lagrangian (docs/theory.md section 14.6) ---------------------

namespace sprintsim::problem {


void TrackingProblem::build_hessian_pattern() {
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  const int cq = 0, cv = n_, ca = 2 * n_, cF = 3 * n_, cA = cF + nm_, cdF = cA + nm_, cR = cdF + 2 * nm_, cT = cR + nr,
            cU = cT + nt, cP = cU + 3 * ns_;
  (void)ca;
  std::set<std::pair<int, int>> local;
  auto pair = [&](int a, int b) { local.emplace(std::max(a, b), std::min(a, b)); };
  // The moment tracking's Gauss–Newton term couples every q reaching one tracked moment: the
  // coordinates of the MTUs spanning it (τ_m), all of them beside an unknown effect.
  std::vector<std::vector<char>> moment_reach(static_cast<size_t>(n_), std::vector<char>(static_cast<size_t>(n_), !known_effects_));
  for (int r : tracked_moment_) {
    moment_reach[r][r] = 1;
    for (const auto& sp : spanned_)
      if (std::find(sp.begin(), sp.end(), r) != sp.end())
        for (int c : sp) moment_reach[r][c] = 1;
  }
  for (int r = 0; r < n_; ++r)
    for (int c = 0; c < n_; ++c)
      if (moment_reach[r][c])
        for (int d = 0; d < n_; ++d)
          if (moment_reach[r][d]) pair(cq + c, cq + d);
  const bool com = o_.com_weight > 0;  // its Gauss–Newton part couples every q
  for (int a = 0; a < 2 * n_; ++a) {
    const int c = a % n_;
    // λᵀτ_ID is a sum over bodies of terms in their path's coordinates (eq. 14b): coupled pairs.
    for (int b = 0; b < 2 * n_; ++b)
      if (coupled_[c][b % n_] || (com && a < n_ && b < n_)) pair(a, b);
    for (int k = 0; k < 3 * ns_; ++k)
      if (on_sphere_path(k / 3, c)) pair(a, cU + k);
    for (int k = 0; k < nr; ++k)
      if (coupled_[c][reserve_[static_cast<size_t>(k)]] || moment_reach[reserve_[static_cast<size_t>(k)]][c]) pair(a, cR + k);
    for (int k = 0; k < nt; ++k)
      if (coupled_[c][torque_[static_cast<size_t>(k)]] || moment_reach[torque_[static_cast<size_t>(k)]][c]) pair(a, cR + nr + k);
    for (int k = 0; k < np_; ++k) pair(a, cP + k);
  }
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b)
      if (coupled_[a][b]) pair(cq + a, 2 * n_ + b);  // ∂M/∂q
  for (int k = 0; k < 3 * ns_ + np_; ++k)
    for (int j = 0; j < np_; ++j) pair(cU + k, cP + j);
  for (int a = 0; a < 3 * ns_; ++a)
    for (int b = 0; b < 3 * ns_; ++b) pair(cU + a, cU + b);
  // Gauss–Newton terms of the moment tracking: actuators with themselves, actuators and
  // muscle forces with the effects' parameters (τ_effects enters the simulated moment).
  for (int k = 0; k < nr + nt; ++k) {
    pair(cR + k, cR + k);
    for (int j = 0; j < np_; ++j) pair(cR + k, cP + j);
  }
  for (int k = 0; k < nm_; ++k)
    for (int j = 0; j < np_; ++j) pair(cF + k, cP + j);
  // Muscles: own block, their coordinates (and, through the moment tracking's
  // Gauss–Newton term, those of the muscles sharing a coordinate), their reserves.
  std::vector<std::vector<int>> by_coord(static_cast<size_t>(n_));
  for (int k = 0; k < nm_; ++k)
    for (int c : spanned_[static_cast<size_t>(k)]) by_coord[static_cast<size_t>(c)].push_back(k);
  for (int k = 0; k < nm_; ++k) {
    const int f = cF + k, a = cA + k, d = cdF + k;
    for (int x : {f, a, d})
      for (int y : {f, a, d}) pair(x, y);
    std::set<int> near;
    for (int c : spanned_[static_cast<size_t>(k)]) {
      for (int x : {f, a, d}) {
        pair(cq + c, x);
        pair(cv + c, x);
      }
      for (int l : by_coord[static_cast<size_t>(c)]) {
        pair(f, cF + l);
        for (int c2 : spanned_[static_cast<size_t>(l)]) near.insert(c2);
      }
      for (int r = 0; r < nr; ++r)
        if (reserve_[static_cast<size_t>(r)] == c) pair(f, cR + r);
    }
    for (int c : near) pair(cq + c, f);
  }
  hes_local_.assign(local.begin(), local.end());
  // Global slots: node pairs, then the diagonal of every variable.
  detail::HessianSlots slots(hes_);
  auto at = [&](int r, int c) { return slots.at(r, c); };
  hes_slot_.resize(blocks_.size());
  for (size_t t = 0; t < blocks_.size(); ++t)
    for (int i = 0; i < blocks_[t].N; ++i) {
      const auto cols = node_columns(static_cast<int>(t), i);
      std::vector<int> s;
      s.reserve(hes_local_.size());
      for (const auto& [a, b] : hes_local_) s.push_back(at(cols[static_cast<size_t>(a)], cols[static_cast<size_t>(b)]));
      hes_slot_[t].push_back(std::move(s));
    }
  // The separable quadratic terms of the objective (trial_objective): constant second derivatives.
  const double* w = o_.weights.w;
  const double Fsum = std::max(1e-300, std::accumulate(max_force_.begin(), max_force_.end(), 0.0));
  for (const auto& b : blocks_) {
    const double k = 1.0 / b.T, wc = k * b.h;
    for (int i = 0; i < b.N; ++i) {
      for (int j = 1; j <= 3; ++j) {
        const int p = 3 * i + j;
        const double wq = k * b.h * rc_.weights[j - 1];
        for (int c = 0; c < n_; ++c)
          if (!b.is_untracked(c)) hes_diag_.emplace_back(at(b.q0 + p * n_ + c, b.q0 + p * n_ + c),
                                 2 * wq * w[0] * b.q_weight[c] / (b.q_scale[c] * b.q_scale[c]));
        for (int m = 0; m < nm_; ++m)
          hes_diag_.emplace_back(at(b.act0 + p * nm_ + m, b.act0 + p * nm_ + m), 2 * wq * w[2] * max_force_[static_cast<size_t>(m)] / Fsum);
      }
      for (int r = 0; r < nr; ++r) {
        const bool mtp = mtp_[static_cast<size_t>(reserve_[static_cast<size_t>(r)])];
        const double s = mtp ? o_.mtp_reserve_bound : o_.reserve_bound;
        hes_diag_.emplace_back(at(b.res0 + i * nr + r, b.res0 + i * nr + r), 2 * wc * w[3] / (s * s));
      }
      for (int c = 0; c < n_; ++c) hes_diag_.emplace_back(at(b.vd0 + i * n_ + c, b.vd0 + i * n_ + c), 2 * wc * w[4] / (b.a_scale[c] * b.a_scale[c]));
      for (int m = 0; m < nm_; ++m) {
        const double s1 = o_.tendon_force_rate_bound, s2 = 1.0 / o_.tau_act;
        hes_diag_.emplace_back(at(b.dF0 + i * nm_ + m, b.dF0 + i * nm_ + m), 2 * wc * w[4] / (s1 * s1));
        hes_diag_.emplace_back(at(b.da0 + i * nm_ + m, b.da0 + i * nm_ + m), 2 * wc * w[4] / (s2 * s2));
      }
    }
  }
  // The GRF step (eq. 107d): 2 c g gᵀ with g = (+1 on node i+1's u_a, −1 on node i's) / s_a.
  if (o_.grf_step_weight > 0)
    for (const auto& b : blocks_) {
      const double c = b.h / b.T * w[0] * o_.grf_step_weight;
      for (int i = 0; i + 1 < b.N; ++i)
        for (int a = 0; a < 3; ++a) {
          std::vector<std::pair<int, double>> g;
          for (int n : {i, i + 1})
            for (int s = 0; s < ns_; ++s) g.emplace_back(b.u0 + n * 3 * ns_ + 3 * s + a, (n == i ? -1.0 : 1.0) / b.f_scale[a]);
          for (size_t p = 0; p < g.size(); ++p)
            for (size_t q = 0; q <= p; ++q) hes_diag_.emplace_back(at(g[p].first, g[q].first), 2 * c * g[p].second * g[q].second);
        }
    }
  for (int j = 0; j < num_variables(); ++j) at(j, j);  // every diagonal (Ipopt's regularisation lands there)
}

void TrackingProblem::build_coupling() {
  const auto& spec = model_.spec();
  // Joint of each coordinate and the joint ancestry (parents come before children).
  joint_of_.assign(static_cast<size_t>(n_), -1);
  for (size_t j = 0; j < spec.joints.size(); ++j)
    for (int c : spec.joints[j].coordinates) joint_of_[static_cast<size_t>(c)] = static_cast<int>(j);
  // A joint whose axes use another joint's coordinate (a coupled function across joints) makes
  // that coordinate reach anything: it counts as on no joint (related to every coordinate).
  for (size_t j = 0; j < spec.joints.size(); ++j)
    for (const auto& ax : spec.joints[j].axes)
      if (ax.coordinate >= 0 && joint_of_[static_cast<size_t>(ax.coordinate)] != static_cast<int>(j))
        joint_of_[static_cast<size_t>(ax.coordinate)] = -1;
  auto parent_joint = [&](int j) {
    const int pb = spec.joints[static_cast<size_t>(j)].parent;
    return pb == model::kGround ? -1 : spec.bodies[static_cast<size_t>(pb)].joint;
  };
  auto ancestor_or_self = [&](int ja, int jb) {  // joint ja on the path from the root to jb
    for (int j = jb; j >= 0; j = parent_joint(j))
      if (j == ja) return true;
    return false;
  };
  // Two coordinates are coupled when one's joint is on the other's path to the root (the
  // branch-induced sparsity of τ_ID and M, Featherstone 2008 §6.5) or an MTU spans both.
  coupled_.assign(static_cast<size_t>(n_), std::vector<char>(static_cast<size_t>(n_), 0));
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      const int ja = joint_of_[static_cast<size_t>(a)], jb = joint_of_[static_cast<size_t>(b)];
      coupled_[a][b] = ja < 0 || jb < 0 || ancestor_or_self(ja, jb) || ancestor_or_self(jb, ja);
    }
  for (const auto& sp : spanned_)  // an MTU couples every pair of its coordinates
    for (int a : sp)
      for (int b : sp) coupled_[a][b] = 1;
  // Effects other than the built-in ones (drag on one body, the MTP spring on its joint) may
  // couple any coordinates; the centre-of-mass term couples every q through its Gauss–Newton part.
  bool known = true;
  for (const auto& e : effects_)
    known &= dynamic_cast<const effects::AerodynamicDrag*>(e.get()) != nullptr ||
             dynamic_cast<const effects::MtpSpring*>(e.get()) != nullptr;
  known_effects_ = known;
  if (!known)
    for (auto& row : coupled_) std::fill(row.begin(), row.end(), 1);
  // The coordinates on each sphere's path to the root: its force and point depend on their q, v.
  sphere_coords_.assign(static_cast<size_t>(ns_), {});
  for (int k = 0; k < ns_; ++k) {
    const int body = spec.find_body(contact_.layout().spheres[static_cast<size_t>(k)].body);
    for (int j = body >= 0 ? spec.bodies[static_cast<size_t>(body)].joint : -1; j >= 0; j = parent_joint(j))
      for (int c : spec.joints[static_cast<size_t>(j)].coordinates) sphere_coords_[k].push_back(c);
    for (int c = 0; c < n_; ++c)  // coordinates on no joint, and everything beside an unknown effect
      if ((joint_of_[static_cast<size_t>(c)] < 0 || !known) &&
          std::find(sphere_coords_[k].begin(), sphere_coords_[k].end(), c) == sphere_coords_[k].end())
        sphere_coords_[k].push_back(c);
  }
}

bool TrackingProblem::on_sphere_path(int sphere, int c) const {
  const auto& sc = sphere_coords_[static_cast<size_t>(sphere)];
  return std::find(sc.begin(), sc.end(), c) != sc.end();
}

void TrackingProblem::build_hessian_groups() {
  const auto& spec = model_.spec();
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  const int cF = 3 * n_, cA = cF + nm_, cdF = cA + nm_, cU = cdF + 2 * nm_ + nr + nt, cP = cU + 3 * ns_;
  const int ncols = cP + np_;
  (void)spec;
  const auto& joint_of = joint_of_;
  const auto& related = coupled_;
  auto parent_joint = [&](int j) {
    const int pb = model_.spec().joints[static_cast<size_t>(j)].parent;
    return pb == model::kGround ? -1 : model_.spec().bodies[static_cast<size_t>(pb)].joint;
  };
  auto ancestor_or_self = [&](int ja, int jb) {
    for (int j = jb; j >= 0; j = parent_joint(j))
      if (j == ja) return true;
    return false;
  };
  // Effects other than the built-in ones may couple any coordinates: then no grouping.
  const bool known_effects = o_.hessian_column_groups && known_effects_;
  // Coordinates every branch shares (an unrelated pair among their descendants): the pelvis
  // and lumbar of a sprinter. Their q, v get one direction each and their v̇ one too.
  std::vector<char> solo(static_cast<size_t>(n_), known_effects ? 0 : 1);
  for (int c = 0; c < n_; ++c) {
    std::vector<int> below;
    for (int d = 0; d < n_; ++d)
      if (d != c && joint_of[d] >= 0 && joint_of[c] >= 0 && joint_of[d] != joint_of[c] &&
          ancestor_or_self(joint_of[c], joint_of[d]))
        below.push_back(d);
    for (size_t i = 0; i < below.size() && !solo[c]; ++i)
      for (size_t k = i + 1; k < below.size(); ++k)
        if (!related[below[i]][below[k]]) {
          solo[c] = 1;
          break;
        }
    if (joint_of[c] < 0) solo[c] = 1;
  }
  // Rows a q or v column of coordinate c can reach (structurally): q, v of related
  // coordinates; v̇ of related coordinates (q columns: ∂M/∂q); the u_GRF of spheres below c;
  // F̃ᵀ, a, dF̃ᵀ/dt of the MTUs spanning c; every parameter (conservative). Reserves and
  // actuators enter linearly with constant coefficients: their rows are zero.
  const auto& sphere_coords = sphere_coords_;
  // A sphere-position parameter reaches the q, v of its sphere's chain only; the stiffness,
  // the dissipation and other effects' parameters are taken as reaching every column.
  auto sphere_of = [&](int j) {
    const auto [e, k] = param_[static_cast<size_t>(j)];
    return e < 0 && k < 3 * ns_ ? k / 3 : -1;
  };
  auto sphere_param = [&](int j) { return sphere_of(j) >= 0; };
  auto sphere_coord_below = [&](int k, int c) {
    return std::find(sphere_coords[k].begin(), sphere_coords[k].end(), c) != sphere_coords[k].end();
  };
  auto rows_of = [&](int col) {
    const int c = col % n_;
    const bool is_q = col < n_;
    std::vector<char> r(static_cast<size_t>(ncols), 0);
    for (int d = 0; d < n_; ++d)
      if (related[c][d]) {
        r[d] = r[n_ + d] = 1;
        if (is_q) r[2 * n_ + d] = 1;
      }
    for (int k = 0; k < ns_; ++k)
      if (std::find(sphere_coords[k].begin(), sphere_coords[k].end(), c) != sphere_coords[k].end())
        for (int a = 0; a < 3; ++a) r[cU + 3 * k + a] = 1;
    for (int m = 0; m < nm_; ++m) {
      const auto& sp = spanned_[static_cast<size_t>(m)];
      if (std::find(sp.begin(), sp.end(), c) != sp.end()) r[cF + m] = r[cA + m] = r[cdF + m] = 1;
    }
    for (int j = 0; j < np_; ++j) r[cP + j] = !sphere_param(j) || sphere_coord_below(sphere_of(j), c);
    return r;
  };
  std::vector<std::vector<char>> R;
  for (int col = 0; col < 2 * n_; ++col) R.push_back(rows_of(col));
  // Rows that other directions recover: q, v, v̇ of solo coordinates, and the parameters.
  std::vector<char> elsewhere(static_cast<size_t>(ncols), 0);
  for (int c = 0; c < n_; ++c)
    if (solo[c]) elsewhere[c] = elsewhere[n_ + c] = elsewhere[2 * n_ + c] = 1;
  for (int j = 0; j < np_; ++j) elsewhere[cP + j] = !sphere_param(j);  // solo parameter directions
  hes_group_.assign(static_cast<size_t>(2 * n_), -1);
  hes_members_.clear();
  for (int col = 0; col < 2 * n_; ++col) {
    int g = -1;
    if (!solo[col % n_])
      for (size_t k = 0; k < hes_members_.size() && g < 0; ++k) {
        if (solo[hes_members_[k].front() % n_]) continue;
        bool ok = true;
        for (int m : hes_members_[k])
          for (int r = 0; r < ncols && ok; ++r) ok = !(R[col][r] && R[m][r] && !elsewhere[r]);
        if (ok) g = static_cast<int>(k);
      }
    if (g < 0) {
      g = static_cast<int>(hes_members_.size());
      hes_members_.emplace_back();
    }
    hes_members_[g].push_back(col);
    hes_group_[col] = g;
  }
  hes_owner_.assign(hes_members_.size(), std::vector<int>(static_cast<size_t>(ncols), -1));
  for (size_t g = 0; g < hes_members_.size(); ++g)
    for (int m : hes_members_[g])
      for (int r = 0; r < ncols; ++r)
        if (R[m][r] || hes_members_[g].size() == 1) hes_owner_[g][r] = hes_owner_[g][r] == -1 ? m : -2;
  // Parameter directions: the sphere positions grouped by axis (one sphere's x with the other
  // spheres' x, …): they reach their own sphere's u_GRF and the q, v of its chain, whose pairs the
  // q/v groups recover; the rest one direction each.
  hes_pgroup_.assign(static_cast<size_t>(np_), -1);
  hes_pmembers_.clear();
  std::vector<int> axis_group(3, -1);
  for (int j = 0; j < np_; ++j) {
    const int sph = sphere_of(j);
    const bool group_axis = known_effects && sph >= 0;
    int& g = group_axis ? axis_group[static_cast<size_t>(param_[static_cast<size_t>(j)].second % 3)] : hes_pgroup_[j];
    if (g < 0) {
      g = static_cast<int>(hes_pmembers_.size());
      hes_pmembers_.emplace_back();
    }
    hes_pgroup_[j] = g;
    hes_pmembers_[static_cast<size_t>(g)].push_back(j);
  }
  // Rows of a parameter direction: for a sphere position, its sphere's u_GRF, the q, v of the
  // sphere's chain and every parameter row; all rows for a parameter alone in its direction.
  hes_powner_.assign(hes_pmembers_.size(), std::vector<int>(static_cast<size_t>(ncols), -1));
  for (size_t g = 0; g < hes_pmembers_.size(); ++g)
    for (int j : hes_pmembers_[g]) {
      const int sph = sphere_of(j);
      for (int r = 0; r < ncols; ++r) {
        bool reach = hes_pmembers_[g].size() == 1 ||
                     (r >= cP && (sphere_of(r - cP) < 0 || sphere_of(r - cP) == sph));  // its own sphere's x, y, z
        if (!reach && sph >= 0 && r < cP) {
          if (r < 2 * n_) reach = sphere_coord_below(sph, r % n_);
          else if (r >= cU && r < cU + 3 * ns_) reach = (r - cU) / 3 == sph;
        }
        if (reach) hes_powner_[g][r] = hes_powner_[g][r] == -1 ? cP + j : -2;
      }
    }
  hes_vd_dir_.assign(static_cast<size_t>(n_), -1);
  hes_vd_count_ = 0;
  for (int c = 0; c < n_; ++c)
    if (solo[c] && std::any_of(hes_members_.begin(), hes_members_.end(), [](const auto& v) { return v.size() > 1; }))
      hes_vd_dir_[c] = hes_vd_count_++;
}

Eigen::VectorXd TrackingProblem::node_lagrangian_gradient(const NodeEval& e, const VectorXd& lambda_local,
                                                          const VectorXd& mu_tau, const VectorXd& mu_grf,
                                                          const Vector3d& mu_com) const {
  VectorXd g = e.J.transpose() * lambda_local;
  g.noalias() += e.dtau_sim.transpose() * mu_tau;
  g.noalias() += e.dgrf.transpose() * mu_grf;
  if (e.dcom.rows() == 3) g.noalias() += e.dcom.transpose() * mu_com;
  return g;
}

void TrackingProblem::hessian_values(const VectorXd& x, double sigma, const VectorXd& lambda, VectorXd& values) const {
  values = VectorXd::Zero(static_cast<Eigen::Index>(hes_.size()));
  for (const auto& [k, v] : hes_diag_) values[k] += sigma * v;
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  const int cF = 3 * n_, cA = cF + nm_, cdF = cA + nm_, cR = cdF + 2 * nm_, cT = cR + nr, cU = cT + nt, cP = cU + 3 * ns_;
  const double* w = o_.weights.w;
  struct Task {
    int t = 0, i = 0;
    VectorXd lam, mu_tau, mu_grf, g0;
    Vector3d mu_com = Vector3d::Zero();
    MatrixXd H;  ///< columns of the FD directions: q, v, p, then the F, A, dF groups (NC × (2n + np + 3))
    std::vector<double> gn;  ///< Gauss–Newton value per local pair
  };
  std::vector<Task> tasks;
  for (size_t t = 0; t < blocks_.size(); ++t)
    for (int i = 0; i < blocks_[t].N; ++i) {
      Task task;
      task.t = static_cast<int>(t);
      task.i = i;
      tasks.push_back(std::move(task));
    }
  apply_parameters(x);
  // Directions (columns of T.H): the q/v groups, the solo v̇ directions, the parameters, the
  // three muscle groups (eq. 110b).
  const int G = static_cast<int>(hes_members_.size()), dV = G, dP = dV + hes_vd_count_,
            dM = dP + static_cast<int>(hes_pmembers_.size());
  const int ND = dM + 3;
  const bool gauss_newton = o_.hessian == "gauss-newton";
  auto eps_of = [](double v) { return 1e-7 * std::max(1.0, std::abs(v)); };
  // Base point: multipliers, fixed objective weights μ, base gradients, Gauss–Newton terms.
#pragma omp parallel for schedule(dynamic)
  for (size_t k = 0; k < tasks.size(); ++k) {
    Task& T = tasks[k];
    const auto& b = blocks_[static_cast<size_t>(T.t)];
    NodeEval e;
    node(x, T.t, T.i, true, e);
    const int rows = n_ + nm_ + 3 * ns_;
    T.lam.resize(rows);
    T.lam.head(n_) = lambda.segment(b.rdyn0 + T.i * n_, n_);
    if (nm_ > 0) T.lam.segment(n_, nm_) = lambda.segment(b.req0 + T.i * nm_, nm_);
    T.lam.tail(3 * ns_) = lambda.segment(b.rcon0 + T.i * 3 * ns_, 3 * ns_);
    const double wc = b.h / b.T;
    T.mu_tau = VectorXd::Zero(n_);
    VectorXd gn_tau = VectorXd::Zero(n_);
    for (int c : tracked_moment_) {
      const double s = b.tau_scale[c];
      T.mu_tau[c] = sigma * wc * w[1] * 2 * (e.tau_sim[c] - b.tau_mesh(T.i, c)) / (s * s);
      gn_tau[c] = sigma * wc * w[1] * 2 / (s * s);
    }
    T.mu_grf.resize(6);
    VectorXd gn_grf(6);
    for (int a = 0; a < 3; ++a) {
      const double wg = sigma * wc * w[0] * o_.grf_weight;
      T.mu_grf[a] = wg * 2 * (e.force[a] - b.f_mesh(T.i, a)) / (b.f_scale[a] * b.f_scale[a]);
      T.mu_grf[3 + a] = wg * 2 * (e.moment[a] - b.m_mesh(T.i, a)) / (b.m_scale[a] * b.m_scale[a]);
      gn_grf[a] = wg * 2 / (b.f_scale[a] * b.f_scale[a]);
      gn_grf[3 + a] = wg * 2 / (b.m_scale[a] * b.m_scale[a]);
    }
    const double floor = o_.grf_floor_fraction * b.f_mesh(T.i, 1);
    if (o_.grf_floor_weight > 0 && e.force[1] < floor) {  // eq. 107c where active
      const double wf = sigma * wc * w[0] * o_.grf_floor_weight, s2 = b.f_scale[1] * b.f_scale[1];
      T.mu_grf[1] += wf * 2 * (e.force[1] - floor) / s2;
      gn_grf[1] += wf * 2 / s2;
    }
    Vector3d gn_com = Vector3d::Zero();
    if (o_.com_weight > 0)
      for (int a = 0; a < 3; ++a) {
        const double wm = sigma * wc * w[0] * o_.com_weight, s2 = b.com_scale[a] * b.com_scale[a];
        T.mu_com[a] = wm * 2 * (e.com[a] - b.com_mesh(T.i, a)) / s2;
        gn_com[a] = wm * 2 / s2;
      }
    T.g0 = node_lagrangian_gradient(e, T.lam, T.mu_tau, T.mu_grf, T.mu_com);
    T.gn.assign(hes_local_.size(), 0.0);
    for (size_t s = 0; s < hes_local_.size(); ++s) {
      const auto [a, bb] = hes_local_[s];
      double v = 0;
      for (int c : tracked_moment_) v += gn_tau[c] * e.dtau_sim(c, a) * e.dtau_sim(c, bb);
      for (int r = 0; r < 6; ++r) v += gn_grf[r] * e.dgrf(r, a) * e.dgrf(r, bb);
      if (o_.com_weight > 0)
        for (int r = 0; r < 3; ++r) v += gn_com[r] * e.dcom(r, a) * e.dcom(r, bb);
      T.gn[s] = v;
    }
    T.H.setZero(static_cast<Eigen::Index>(T.g0.size()), ND);
    if (gauss_newton) continue;
    // Directions in q and v (one each) and the three muscle groups, on a private copy of x.
    VectorXd xt = x;
    const auto cols = node_columns(T.t, T.i);
    NodeEval ep;
    auto column = [&](int d, const std::vector<std::pair<int, double>>& steps) {
      for (const auto& [c, h] : steps) xt[cols[static_cast<size_t>(c)]] += h;
      node(xt, T.t, T.i, true, ep);
      for (const auto& [c, h] : steps) xt[cols[static_cast<size_t>(c)]] = x[cols[static_cast<size_t>(c)]];
      T.H.col(d) = node_lagrangian_gradient(ep, T.lam, T.mu_tau, T.mu_grf, T.mu_com) - T.g0;
    };
    auto step_of = [&](int local) { return eps_of(x[cols[static_cast<size_t>(local)]]); };
    for (int g = 0; g < G; ++g) {
      const auto& members = hes_members_[static_cast<size_t>(g)];
      std::vector<std::pair<int, double>> steps;
      for (int m : members) steps.emplace_back(m, step_of(m));
      column(g, steps);
      // Each row belongs to the one member that reaches it (rows several reach are never read).
      const auto& owner = hes_owner_[static_cast<size_t>(g)];
      for (Eigen::Index r = 0; r < T.H.rows(); ++r) {
        const int o = owner[static_cast<size_t>(r)];
        if (o != -2) T.H(r, g) /= step_of(o >= 0 ? o : members.front());
      }
    }
    for (int c = 0; c < n_; ++c)
      if (hes_vd_dir_[static_cast<size_t>(c)] >= 0) {
        const int d = dV + hes_vd_dir_[static_cast<size_t>(c)];
        // g_L is linear in v̇ (eq. 102: τ_ID = M(q) v̇ + …), so a large step has no truncation
        // error and keeps the rounding of the large q rows (contact stiffness) small.
        const double h = std::max(1.0, std::abs(x[cols[static_cast<size_t>(2 * n_ + c)]]));
        column(d, {{2 * n_ + c, h}});
        T.H.col(d) /= h;
      }
    for (int g = 0; g < 3 && nm_ > 0; ++g) {
      const int c0 = g == 0 ? cF : g == 1 ? cA : cdF;
      std::vector<std::pair<int, double>> steps;
      for (int m = 0; m < nm_; ++m) steps.emplace_back(c0 + m, step_of(c0 + m));
      column(dM + g, steps);
      // Row m of the group's difference belongs to muscle m's own column: divide by its step.
      for (int m = 0; m < nm_; ++m)
        for (int r : {cF + m, cA + m, cdF + m}) T.H(r, dM + g) /= steps[static_cast<size_t>(m)].second;
    }
  }
  // Parameter directions: the effects hold the parameters, so one direction at a time over all nodes.
  const int npd = gauss_newton ? 0 : static_cast<int>(hes_pmembers_.size());
  for (int g = 0; g < npd; ++g) {
    VectorXd xp = x;
    const auto& members = hes_pmembers_[static_cast<size_t>(g)];
    for (int j : members) xp[p0_ + j] += eps_of(x[p0_ + j]);
    apply_parameters(xp);
    const auto& owner = hes_powner_[static_cast<size_t>(g)];
#pragma omp parallel for schedule(dynamic)
    for (size_t k = 0; k < tasks.size(); ++k) {
      Task& T = tasks[k];
      NodeEval ep;
      node(xp, T.t, T.i, true, ep);
      T.H.col(dP + g) = node_lagrangian_gradient(ep, T.lam, T.mu_tau, T.mu_grf, T.mu_com) - T.g0;
      for (Eigen::Index r = 0; r < T.H.rows(); ++r) {  // each row by the step of the member it belongs to
        const int o = owner[static_cast<size_t>(r)];
        if (o != -2) T.H(r, dP + g) /= eps_of(x[p0_ + (o >= 0 ? o - cP : members.front())]);
      }
    }
  }
  apply_parameters(x);
  // Scatter: a pair's value from the direction(s) that cover it (averaged when several do).
  // From a q/v group only where the row belongs to that member (eq. 110b); solo v̇ and
  // parameter directions always; a group whose members do not reach the row (a structural
  // zero) only when nothing else covers the pair.
  auto sources = [&](int a, int b, const MatrixXd& H, double& sum, int& count, double& weak, int& nweak) {
    if (a < 2 * n_) {
      const int g = hes_group_[static_cast<size_t>(a)];
      const int o = hes_owner_[static_cast<size_t>(g)][static_cast<size_t>(b)];
      if (o == a) sum += H(b, g), ++count;
      else if (o == -1) weak += H(b, g), ++nweak;
    } else if (a < 3 * n_ && hes_vd_dir_[static_cast<size_t>(a - 2 * n_)] >= 0) {
      sum += H(b, dV + hes_vd_dir_[static_cast<size_t>(a - 2 * n_)]), ++count;
    } else if (a >= cP) {
      const int g = hes_pgroup_[static_cast<size_t>(a - cP)];
      const int o = hes_powner_[static_cast<size_t>(g)][static_cast<size_t>(b)];
      if (o == a) sum += H(b, dP + g), ++count;
      else if (o == -1) weak += H(b, dP + g), ++nweak;
    }
  };
  auto muscle_group = [&](int c) -> int {  // 0, 1, 2 for F̃ᵀ, a, dF̃ᵀ/dt; −1 otherwise
    if (c >= cF && c < cF + nm_) return 0;
    if (c >= cA && c < cA + nm_) return 1;
    if (c >= cdF && c < cdF + nm_) return 2;
    return -1;
  };
  auto muscle_of = [&](int c) { return c < cA ? c - cF : c < cdF ? c - cA : c - cdF; };
  for (size_t k = 0; k < tasks.size(); ++k) {
    const Task& T = tasks[k];
    const auto& slots = hes_slot_[static_cast<size_t>(T.t)][static_cast<size_t>(T.i)];
    for (size_t s = 0; s < hes_local_.size(); ++s) {
      const auto [a, b] = hes_local_[s];
      double v = 0, weak = 0;
      int n = 0, nweak = 0;
      sources(a, b, T.H, v, n, weak, nweak);
      sources(b, a, T.H, v, n, weak, nweak);
      if (n == 0 && nweak > 0) v = weak, n = nweak;
      const int ga = muscle_group(a), gb = muscle_group(b);
      if (n == 0 && ga >= 0 && gb >= 0 && muscle_of(a) == muscle_of(b)) {  // within one muscle's block
        v = 0.5 * (T.H(b, dM + ga) + T.H(a, dM + gb));
        n = 1;
      }
      if (n > 0) values[slots[s]] += v / n;
      values[slots[s]] += T.gn[s];
    }
  }
}

}  // namespace sprintsim::problem
