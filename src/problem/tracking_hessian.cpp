// The Hessian of the tracking problem's Lagrangian: differenced or Gauss–Newton (docs/theory.md eq. 110).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "hessian_slots.hpp"
#include "sprintsim/core/error.hpp"
#include "tracking_internal.hpp"

namespace sprintsim::problem {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using namespace detail_tracking;

void TrackingProblem::set_hessian_mode(const std::string& mode) {
  if (mode != "differenced" && mode != "gauss-newton")
    throw std::invalid_argument("TrackingProblem::set_hessian_mode: '" + mode + "', expected differenced or gauss-newton");
  o_.hessian = mode;
}

Eigen::VectorXd TrackingProblem::node_lagrangian_gradient(const NodeEval& e, const VectorXd& lambda_local,
                                                          const VectorXd& mu_tau, const VectorXd& mu_grf,
                                                          const Vector3d& mu_com) const {
  VectorXd g = e.J.transpose() * lambda_local;
  if (e.g_id.size() > 0) g += e.g_id.row(0).transpose();  // a projected node's inverse dynamics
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
  std::vector<HessianTask> tasks;
  for (size_t t = 0; t < blocks_.size(); ++t)
    for (int i = 0; i < blocks_[t].N; ++i) {
      HessianTask task;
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
    HessianTask& T = tasks[k];
    hessian_base(x, sigma, lambda, T);
    T.H.setZero(static_cast<Eigen::Index>(T.g0.size()), ND);
    if (!gauss_newton) hessian_node_directions(x, T);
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
      HessianTask& T = tasks[k];
      NodeEval ep;
      const VectorXd lam_dyn = T.lam.head(n_);
      node(xp, T.t, T.i, true, ep, o_.hessian_reverse_gradient ? &lam_dyn : nullptr);
      T.H.col(dP + g) = node_lagrangian_gradient(ep, T.lam, T.mu_tau, T.mu_grf, T.mu_com) - T.g0;
      for (Eigen::Index r = 0; r < T.H.rows(); ++r) {  // each row by the step of the member it belongs to
        const int o = owner[static_cast<size_t>(r)];
        if (o != -2) T.H(r, dP + g) /= eps_of(x[p0_ + (o >= 0 ? o - cP : members.front())]);
      }
    }
  }
  apply_parameters(x);
  scatter_hessian(tasks, values);
}

/// The base point of one node's Hessian: its multipliers, the objective's weights μ held at x,
/// the Lagrangian gradient g₀ and the Gauss–Newton value of every local pair (eq. 110).
void TrackingProblem::hessian_base(const VectorXd& x, double sigma, const VectorXd& lambda, HessianTask& T) const {
  const double* w = o_.weights.w;
  const auto& b = blocks_[static_cast<size_t>(T.t)];
  const int rows = n_ + nm_ + 3 * ns_;
  T.lam.resize(rows);
  T.lam.head(n_) = lambda.segment(b.rdyn0 + T.i * n_, n_);
  if (nm_ > 0) T.lam.segment(n_, nm_) = lambda.segment(b.req0 + T.i * nm_, nm_);
  T.lam.tail(3 * ns_) = lambda.segment(b.rcon0 + T.i * 3 * ns_, 3 * ns_);
  // Projected (eq. 14d): the base gradient by the same reverse sweep as the directions'.
  NodeEval e;
  const VectorXd lam_dyn = T.lam.head(n_);
  node(x, T.t, T.i, true, e, o_.hessian_reverse_gradient ? &lam_dyn : nullptr);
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
}

/// The node's own difference directions (eq. 110b): its q/v groups, the solo v̇ and the three
/// muscle groups, on a private copy of x; columns of T.H divided by the step of the member
/// owning each row.
void TrackingProblem::hessian_node_directions(const VectorXd& x, HessianTask& T) const {
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  (void)nr, (void)nt;
  const int cF = 3 * n_, cA = cF + nm_, cdF = cA + nm_;
  const int G = static_cast<int>(hes_members_.size()), dV = G, dP = dV + hes_vd_count_,
            dM = dP + static_cast<int>(hes_pmembers_.size());
  auto eps_of = [](double v) { return 1e-7 * std::max(1.0, std::abs(v)); };
  // Directions in q and v (one each) and the three muscle groups, on a private copy of x.
  VectorXd xt = x;
  const auto cols = node_columns(T.t, T.i);
  NodeEval ep;
  const VectorXd lam_dyn = T.lam.head(n_);
  auto column = [&](int d, const std::vector<std::pair<int, double>>& steps) {
    for (const auto& [c, h] : steps) xt[cols[static_cast<size_t>(c)]] += h;
    node(xt, T.t, T.i, true, ep, o_.hessian_reverse_gradient ? &lam_dyn : nullptr);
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

/// Every node's pairs into the global values: a pair from the direction(s) that cover it.
void TrackingProblem::scatter_hessian(const std::vector<HessianTask>& tasks, VectorXd& values) const {
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  const int cF = 3 * n_, cA = cF + nm_, cdF = cA + nm_, cR = cdF + 2 * nm_, cT = cR + nr, cU = cT + nt, cP = cU + 3 * ns_;
  const int G = static_cast<int>(hes_members_.size()), dV = G, dP = dV + hes_vd_count_,
            dM = dP + static_cast<int>(hes_pmembers_.size());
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
    const HessianTask& T = tasks[k];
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
