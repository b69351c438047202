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
#include "tracking_internal.hpp"

namespace sprintsim::problem {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using namespace detail_tracking;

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
  if (!(o_.pelvis_wrench >= 0 && o_.pelvis_wrench <= 2))
    throw InputError("tracking: the free pelvis wrench (bounds.pelvis_wrench) must be in [0, 2] body weights, found " +
                     std::to_string(o_.pelvis_wrench));
  for (int c = 0; c < n_; ++c) {
    const auto cs = static_cast<size_t>(c);
    if (std::find(root_.begin(), root_.end(), c) != root_.end()) {
      if (o_.pelvis_wrench > 0) {  // the free-wrench probe: the pelvis's residuals become reserves
        reserve_.push_back(c);
        const bool force = spec.coordinates[cs].motion == model::MotionType::Translational;
        reserve_scale_.push_back(o_.pelvis_wrench * weight_ * (force ? 1.0 : o_.height));
      }
      continue;
    }
    (spanned[cs] ? reserve_ : torque_).push_back(c);
    if (spanned[cs]) reserve_scale_.push_back(mtp_[cs] ? o_.mtp_reserve_bound : o_.reserve_bound);
    if (!mtp_[cs]) tracked_moment_.push_back(c);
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
    fill_trial_data(tr, b);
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

  build_jacobian_pattern();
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

void TrackingProblem::node(const VectorXd& x, int t, int i, bool derivatives, NodeEval& e,
                           const VectorXd* lambda_dyn) const {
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

  // Projected (a Lagrangian gradient's node): only λ_dynᵀ ∂τ_ID/∂x, by one reverse sweep (eq. 14d).
  const bool projected = derivatives && lambda_dyn != nullptr;
  model::InverseDynamicsDerivatives id;
  if (projected)
    id = model_.calc_inverse_dynamics_gradient(q, v, vd, *lambda_dyn, loads);
  else if (derivatives)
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
  // The inverse dynamics' terms: into the dynamics rows, or (projected) into the one row g_id.
  if (projected) e.g_id.setZero(1, NC);
  else e.g_id.resize(0, 0);
  Eigen::Ref<MatrixXd> Jid = projected ? Eigen::Ref<MatrixXd>(e.g_id) : Eigen::Ref<MatrixXd>(Jd);
  Jid.middleCols(cq, n_) = id.dtau_dq;
  Jid.middleCols(cv, n_) = id.dtau_dv;
  Jid.middleCols(ca, n_) = id.dtau_da;
  int load = 0;
  for (int s = 0; s < ns_; ++s, ++load) {
    const auto& L = C.loads[static_cast<size_t>(s)];
    const MatrixXd dP = id.dtau_dpoints.middleCols<3>(3 * load);
    Jid.middleCols(cU + 3 * s, 3) = id.dtau_dloads.middleCols<3>(6 * load);
    Jid.middleCols(cq, n_) += dP * L.dpoint_dq;
    Jid.middleCols(cv, n_) += dP * L.dpoint_dv;
    add_param_cols(Jid, dP * L.dpoint_dp, cpar, 1.0);
  }
  for (size_t k = 0; k < E.size(); ++k)
    for (const auto& L : E[k].loads) {
      const MatrixXd dP = id.dtau_dpoints.middleCols<3>(3 * load), dFo = id.dtau_dloads.middleCols<3>(6 * load);
      ++load;
      Jid.middleCols(cq, n_) += dP * L.dpoint_dq + dFo * L.dforce_dq;
      Jid.middleCols(cv, n_) += dP * L.dpoint_dv + dFo * L.dforce_dv;
      add_param_cols(Jid, dP * L.dpoint_dp + dFo * L.dforce_dp, epar[k], 1.0);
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
      const int idx = b.res0 + i * nr + r;
      J += wc * b.res_cost[r] * x[idx] * x[idx];
      if (grad) (*grad)[idx] += wc * 2 * b.res_cost[r] * x[idx];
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
    // The pelvis's residuals: what the skeleton needs at the root beyond the model's forces (the
    // constraint's violation, plus the probe's wrench where the probe frees it).
    for (size_t k = 0; k < root_.size(); ++k) {
      double r = e.dyn[root_[k]];
      for (int j = 0; j < nr; ++j)
        if (reserve_[static_cast<size_t>(j)] == root_[k]) r += x[b.res0 + ii * nr + j];
      s.pelvis_residuals(i, static_cast<Eigen::Index>(k)) = r;
    }
  }
  s.q_exp = b.q_mesh;
  s.grf_force_exp = b.f_mesh;
  s.grf_moment_exp = b.m_mesh;
  s.joint_moments_exp = b.tau_mesh;
  return s;
}

}  // namespace sprintsim::problem
