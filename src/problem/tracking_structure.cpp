// The tracking problem's structure: coordinate coupling, the Hessian pattern and the grouped
// directions of the differenced Hessian (docs/theory.md eqs. 110a′–110b, docs/nlp_layout.md).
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

/// The Jacobian's pattern and its constant entries (docs/nlp_layout.md): the linear defects and
/// activation rows, then one node block per interval start, then the plane rows.
void TrackingProblem::build_jacobian_pattern() {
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
}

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
        hes_diag_.emplace_back(at(b.res0 + i * nr + r, b.res0 + i * nr + r), 2 * wc * b.res_cost[r]);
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

}  // namespace sprintsim::problem
