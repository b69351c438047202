// Inverse dynamics τ(q, v, a, loads) and its exact partial derivatives
// (docs/theory.md eqs. 10–14).
#include <algorithm>
#include <string>

#include "rnea.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/model/multibody.hpp"

namespace sprintsim::model {

namespace {

using detail::Dual;
using detail::ExternalLoadT;
using detail::Vec3;

template <class T>
std::vector<ExternalLoadT<T>> convert_loads(const ModelSpec& spec, const std::vector<ExternalLoad>& loads) {
  std::vector<ExternalLoadT<T>> out;
  for (const auto& L : loads) {
    if (L.body < 0 || L.body >= static_cast<int>(spec.bodies.size()))
      throw InputError("external load on body index " + std::to_string(L.body) + ", expected 0.." +
                       std::to_string(spec.bodies.size() - 1));
    out.push_back({L.body, detail::to_vec<T>(L.point_G), detail::to_vec<T>(L.force_G),
                   detail::to_vec<T>(L.moment_G)});
  }
  return out;
}

constexpr int kLanes = 8;
using D = Dual<kLanes>;

// Seeds lanes [0, count) of x at entries start.. with unit tangents.
std::vector<D> seeded(const Eigen::VectorXd& x, int start, int count) {
  std::vector<D> out(x.size());
  for (int i = 0; i < x.size(); ++i) out[i] = D(x[i]);
  for (int l = 0; l < count; ++l) out[start + l].d[l] = 1.0;
  return out;
}
std::vector<D> plain(const Eigen::VectorXd& x) {
  std::vector<D> out(x.size());
  for (int i = 0; i < x.size(); ++i) out[i] = D(x[i]);
  return out;
}

// Seed colouring for the Hessian (theory.md eq. 14c). Φ = Σ_b g_b(coordinates on
// body b's path to ground), so H_ki ≠ 0 only when coordinates k and i move a
// common body. Directions d < 3n are q_d (d < n), v_{d−n} and a_{d−2n}; directions whose
// coordinates move disjoint body sets share a colour (a lane). Row k of a lane
// holding i is H_ki alone when the bodies k moves are among those i moves;
// otherwise, if i's are among k's, H_ki = H_ik is read from k's lane. A
// direction whose body set overlaps another's without nesting gets a lane alone.
struct Colouring {
  std::vector<std::vector<char>> moved;   // [coordinate][body]: the coordinate moves the body
  std::vector<int> colour;                // per direction
  std::vector<std::vector<int>> members;  // per colour
  /// The bodies coordinate k moves are among those coordinate i moves.
  bool moves_within(int k, int i) const {
    for (size_t b = 0; b < moved[static_cast<size_t>(k)].size(); ++b)
      if (moved[static_cast<size_t>(k)][b] && !moved[static_cast<size_t>(i)][b]) return false;
    return true;
  }
  bool disjoint(int k, int i) const {
    for (size_t b = 0; b < moved[static_cast<size_t>(k)].size(); ++b)
      if (moved[static_cast<size_t>(k)][b] && moved[static_cast<size_t>(i)][b]) return false;
    return true;
  }
};

Colouring make_colouring(const ModelSpec& spec) {
  const int n = static_cast<int>(spec.coordinates.size()), nb = static_cast<int>(spec.bodies.size());
  Colouring c;
  c.moved.assign(static_cast<size_t>(n), std::vector<char>(static_cast<size_t>(nb), 0));
  for (int b = 0; b < nb; ++b)
    for (int body = b; body != kGround;) {
      const Joint& j = spec.joints[static_cast<size_t>(spec.bodies[static_cast<size_t>(body)].joint)];
      for (const auto& ax : j.axes)
        if (ax.coordinate >= 0) c.moved[static_cast<size_t>(ax.coordinate)][static_cast<size_t>(b)] = 1;
      body = j.parent;
    }
  std::vector<char> nested(static_cast<size_t>(n), 1);
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i)
      if (!c.disjoint(k, i) && !c.moves_within(k, i) && !c.moves_within(i, k)) nested[static_cast<size_t>(k)] = 0;
  // Greedy, directions of coordinates that move most bodies first.
  std::vector<int> order(static_cast<size_t>(3 * n));
  for (int d = 0; d < 3 * n; ++d) order[static_cast<size_t>(d)] = d;
  auto reach = [&](int d) {
    int s = 0;
    for (char m : c.moved[static_cast<size_t>(d % n)]) s += m;
    return s;
  };
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return reach(x) > reach(y); });
  c.colour.assign(static_cast<size_t>(3 * n), -1);
  for (int d : order) {
    int chosen = -1;
    if (nested[static_cast<size_t>(d % n)])
      for (size_t k = 0; k < c.members.size() && chosen < 0; ++k) {
        bool ok = nested[static_cast<size_t>(c.members[k][0] % n)] != 0;
        for (int e : c.members[k]) ok = ok && c.disjoint(d % n, e % n);
        if (ok) chosen = static_cast<int>(k);
      }
    if (chosen < 0) {
      chosen = static_cast<int>(c.members.size());
      c.members.emplace_back();
    }
    c.members[static_cast<size_t>(chosen)].push_back(d);
    c.colour[static_cast<size_t>(d)] = chosen;
  }
  return c;
}

}  // namespace

// The seeds and the recovery of every structurally non-zero H_ki from the compressed
// G(row, colour) (eq. 14c), once per model. τ is linear in a and a, v do not meet in
// it, so H_aa = H_av = 0.
struct Multibody::HessianPlan {
  struct Entry {
    int row, col, src_row, src_colour;
  };
  int ncolours = 0;
  std::vector<std::vector<int>> members;  // directions per colour
  std::vector<Entry> entries;
};

std::shared_ptr<const Multibody::HessianPlan> Multibody::make_hessian_plan(const ModelSpec& spec) {
  const int n = static_cast<int>(spec.coordinates.size()), nd = 3 * n;
  const Colouring c = make_colouring(spec);
  auto plan = std::make_shared<HessianPlan>();
  plan->ncolours = static_cast<int>(c.members.size());
  plan->members = c.members;
  std::vector<std::vector<char>> within(static_cast<size_t>(n), std::vector<char>(static_cast<size_t>(n)));
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i) within[static_cast<size_t>(k)][static_cast<size_t>(i)] = c.moves_within(k, i);
  for (int i = 0; i < nd; ++i) {
    const int ci = c.colour[static_cast<size_t>(i)], bi = i % n;
    const bool alone = c.members[static_cast<size_t>(ci)].size() == 1;
    for (int k = 0; k < nd; ++k) {
      const int bk = k % n;
      if ((k >= 2 * n && i >= n) || (i >= 2 * n && k >= n)) continue;  // H_aa, H_av, H_va
      if (alone || within[static_cast<size_t>(bk)][static_cast<size_t>(bi)])
        plan->entries.push_back({k, i, k, ci});  // only i of its colour reaches row k
      else if (within[static_cast<size_t>(bi)][static_cast<size_t>(bk)])
        plan->entries.push_back({k, i, i, c.colour[static_cast<size_t>(k)]});  // H_ik from k's colour
    }
  }
  return plan;
}

Eigen::VectorXd Multibody::calc_inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                 const Eigen::VectorXd& a,
                                                 const std::vector<ExternalLoad>& loads) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  check_sizes(a, "a");
  const std::vector<double> qs(q.data(), q.data() + q.size()), vs(v.data(), v.data() + v.size()),
      as(a.data(), a.data() + a.size());
  const auto pass = detail::forward_pass<double>(spec_, qs, vs, as, true);
  const auto tau = detail::backward_pass<double>(spec_, pass, spec_.gravity, convert_loads<double>(spec_, loads));
  return Eigen::Map<const Eigen::VectorXd>(tau.data(), static_cast<Eigen::Index>(tau.size()));
}

// Composite rigid-body algorithm in ground coordinates (theory.md eq. 13):
// spatial inertias about the ground origin, summed over subtrees, projected on
// the Plücker motion columns: M_ab = s_bᵀ I_sub s_a for b on the path of a.
Eigen::MatrixXd Multibody::calc_mass_matrix(const Eigen::VectorXd& q) const {
  check_sizes(q, "q");
  const int n = nq();
  const auto z = std::vector<double>(n, 0.0);
  const auto pass = detail::forward_pass<double>(spec_, std::vector<double>(q.data(), q.data() + n), z, z, false);
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  const size_t nb = spec_.bodies.size();
  std::vector<Mat6> Ic(nb);
  auto skew = [](const Eigen::Vector3d& c) {
    Eigen::Matrix3d S;
    S << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
    return S;
  };
  for (size_t b = 0; b < nb; ++b) {
    const auto& s = pass.bodies[b];
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) R(r, k) = s.R.m[r][k];
    const Eigen::Vector3d o(s.o.x, s.o.y, s.o.z);
    const double m = spec_.bodies[b].mass;
    const Eigen::Vector3d c = o + R * spec_.bodies[b].com;
    const Eigen::Matrix3d C = skew(c);
    // (ω, v_O) ↦ (M_O, F): F = m v_O − m [c]× ω, M_O = (I_C − m [c]×²) ω + m [c]× v_O.
    Ic[b].topLeftCorner<3, 3>() = R * spec_.bodies[b].inertia * R.transpose() - m * C * C;
    Ic[b].topRightCorner<3, 3>() = m * C;
    Ic[b].bottomLeftCorner<3, 3>() = -m * C;
    Ic[b].bottomRightCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  }
  for (size_t jj = spec_.joints.size(); jj-- > 0;) {
    const Joint& jt = spec_.joints[jj];
    if (jt.parent != kGround) Ic[jt.parent] += Ic[jt.child];
  }
  auto col6 = [](const detail::MotionColumn<double>& mc) {
    Vec6 s;
    s << mc.w.x, mc.w.y, mc.w.z, mc.vO.x, mc.vO.y, mc.vO.z;
    return s;
  };
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (size_t jj = 0; jj < spec_.joints.size(); ++jj) {
    const Joint& jt = spec_.joints[jj];
    for (const auto& ca : pass.columns[jj]) {
      const Vec6 F = Ic[jt.child] * col6(ca);
      for (const auto& cb : pass.columns[jj]) M(ca.coordinate, cb.coordinate) = col6(cb).dot(F);
      int body = jt.parent;
      while (body != kGround) {
        const int k = spec_.bodies[body].joint;
        for (const auto& cb : pass.columns[k]) {
          const double v = col6(cb).dot(F);
          M(ca.coordinate, cb.coordinate) = v;
          M(cb.coordinate, ca.coordinate) = v;
        }
        body = spec_.joints[k].parent;
      }
    }
  }
  return M;
}

InverseDynamicsDerivatives Multibody::calc_inverse_dynamics_derivatives(
    const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
    const std::vector<ExternalLoad>& loads) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  check_sizes(a, "a");
  const int n = nq();
  InverseDynamicsDerivatives out;
  // ∂τ/∂q and ∂τ/∂v (eq. 14): τ recorded once on a tape with q, v its inputs, then one vector
  // forward sweep with the 2n unit directions as lanes; row r is τ_r's tangent.
  using R = detail::Rev<double>;
  static thread_local detail::Tape<double> tape;  // its storage is kept from call to call
  static thread_local std::vector<double> seed, tangent;
  const int nd = 2 * n;
  tape.clear();
  std::vector<int> tau_node(static_cast<size_t>(n));
  out.tau.resize(n);
  {
    const detail::TapeScope<double> scope(tape);
    std::vector<R> qr(static_cast<size_t>(n)), vr(static_cast<size_t>(n)), ar(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) qr[static_cast<size_t>(k)] = detail::make_input(q[k]);
    for (int k = 0; k < n; ++k) vr[static_cast<size_t>(k)] = detail::make_input(v[k]);
    for (int k = 0; k < n; ++k) ar[static_cast<size_t>(k)] = R(a[k]);
    const auto pass = detail::forward_pass<R>(spec_, qr, vr, ar, true);
    const auto tau = detail::backward_pass<R>(spec_, pass, spec_.gravity, convert_loads<R>(spec_, loads));
    for (int r = 0; r < n; ++r) {
      out.tau[r] = tau[static_cast<size_t>(r)].v;
      tau_node[static_cast<size_t>(r)] = tau[static_cast<size_t>(r)].index;
    }
  }
  seed.assign(static_cast<size_t>(nd) * nd, 0.0);
  for (int k = 0; k < nd; ++k) seed[static_cast<size_t>(k) * nd + k] = 1.0;
  tape.calc_tangents(nd, nd, seed, tangent);
  out.dtau_dq.resize(n, n);
  out.dtau_dv.resize(n, n);
  for (int r = 0; r < n; ++r) {
    const int node = tau_node[static_cast<size_t>(r)];
    for (int k = 0; k < n; ++k) {
      out.dtau_dq(r, k) = node < 0 ? 0.0 : tangent[static_cast<size_t>(node) * nd + k];
      out.dtau_dv(r, k) = node < 0 ? 0.0 : tangent[static_cast<size_t>(node) * nd + n + k];
    }
  }
  out.dtau_da = calc_mass_matrix(q);
  // ∂τ/∂F = −J_pᵀ at the application point, ∂τ/∂M = −J_ωᵀ (eq. 15).
  out.dtau_dloads = Eigen::MatrixXd::Zero(n, 6 * static_cast<Eigen::Index>(loads.size()));
  out.dtau_dpoints = Eigen::MatrixXd::Zero(n, 3 * static_cast<Eigen::Index>(loads.size()));
  if (!loads.empty()) {
    const auto z = std::vector<double>(n, 0.0);
    const auto pass = detail::forward_pass<double>(spec_, std::vector<double>(q.data(), q.data() + n), z, z, false);
    for (size_t i = 0; i < loads.size(); ++i) {
      const Vec3<double> p = detail::to_vec<double>(loads[i].point_G);
      int body = loads[i].body;
      while (body != kGround) {
        const int j = spec_.bodies[body].joint;
        for (const auto& c : pass.columns[j]) {
          const Vec3<double> vp_ = c.vO + detail::cross(c.w, p);
          // τ_c −= (v_O,c + ω_c × p)·F, so ∂τ_c/∂p = −F × ω_c = ω_c × F (eq. 15b).
          const Vec3<double> wxF = detail::cross(c.w, detail::to_vec<double>(loads[i].force_G));
          for (int k = 0; k < 3; ++k) {
            out.dtau_dloads(c.coordinate, 6 * i + k) -= vp_[k];
            out.dtau_dloads(c.coordinate, 6 * i + 3 + k) -= c.w[k];
            out.dtau_dpoints(c.coordinate, 3 * i + k) += wxF[k];
          }
        }
        body = spec_.joints[j].parent;
      }
    }
  }
  return out;
}

// Second-order adjoints (eqs. 14b, 14e): Φ = Σ_r w_r τ_r recorded once on a tape of
// plain doubles with first and second partials; one tangent sweep and one reverse sweep
// over it, every colour a lane, give in lane c of input k's adjoint tangent
// Σ_{i ∈ colour c} H_ki. A colour holds directions whose coordinates move disjoint sets of
// bodies (eq. 14c); q̈ are inputs too, so the (q̈, q) block ∂(M(q) w)/∂q comes from the same sweeps.
Eigen::MatrixXd Multibody::calc_inverse_dynamics_hessian(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                         const Eigen::VectorXd& a, const Eigen::VectorXd& w,
                                                         const std::vector<ExternalLoad>& loads) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  check_sizes(a, "a");
  check_sizes(w, "w");
  const int n = nq(), nd = 3 * n;
  const HessianPlan& plan = *hessian_plan_;
  const int L = plan.ncolours;
  using R = detail::Rev2;
  const auto loads_r = convert_loads<R>(spec_, loads);
  // One tape per thread, kept: its arrays (tape entries × lanes × 16 bytes, about 8 MB on the
  // 37-DOF model) are then not
  // allocated and faulted in again on every call.
  static thread_local detail::Tape2 tape;
  static thread_local std::vector<double> seed, gradient, hv;
  tape.clear();
  seed.assign(static_cast<size_t>(nd) * L, 0.0);
  for (int c = 0; c < L; ++c)
    for (int k : plan.members[static_cast<size_t>(c)]) seed[static_cast<size_t>(k) * L + c] = 1.0;
  {
    const detail::Tape2Scope scope(tape);
    std::vector<R> qr(static_cast<size_t>(n)), vr(static_cast<size_t>(n)), ar(static_cast<size_t>(n));
    // Inputs first, in the direction order q, v, a, so that tape index = direction index.
    for (int k = 0; k < n; ++k) qr[static_cast<size_t>(k)] = detail::make_input2(q[k]);
    for (int k = 0; k < n; ++k) vr[static_cast<size_t>(k)] = detail::make_input2(v[k]);
    for (int k = 0; k < n; ++k) ar[static_cast<size_t>(k)] = detail::make_input2(a[k]);
    const auto pass = detail::forward_pass<R>(spec_, qr, vr, ar, true);
    const auto tau = detail::backward_pass<R>(spec_, pass, spec_.gravity, loads_r);
    R phi(0.0);
    for (int r = 0; r < n; ++r) phi += w[r] * tau[static_cast<size_t>(r)];
    tape.calc_second_order_adjoints(phi.index, nd, L, seed, gradient, hv);
  }
  // G(k, c) = hv[k L + c] = Σ_{i ∈ colour c} H_ki.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nd, nd);
  for (const auto& e : plan.entries) H(e.row, e.col) = hv[static_cast<size_t>(e.src_row) * L + e.src_colour];
  return 0.5 * (H + H.transpose());
}

// Reverse mode (eq. 14d): Φ = Σ_r w_r τ_r recorded on a tape with scalar Rev<double>, the
// inputs in the order q, v, a, then per load its point, force and moment; one reverse sweep
// from Φ gives every input's adjoint ∂Φ/∂input.
InverseDynamicsDerivatives Multibody::calc_inverse_dynamics_gradient(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                                     const Eigen::VectorXd& a, const Eigen::VectorXd& w,
                                                                     const std::vector<ExternalLoad>& loads) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  check_sizes(a, "a");
  check_sizes(w, "w");
  const int n = nq(), nl = static_cast<int>(loads.size());
  using R = detail::Rev<double>;
  thread_local detail::Tape<double> tape;  // its storage is kept from call to call
  thread_local std::vector<double> adjoint;
  tape.clear();
  const detail::TapeScope<double> scope(tape);
  std::vector<R> qr(static_cast<size_t>(n)), vr(static_cast<size_t>(n)), ar(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) qr[static_cast<size_t>(k)] = detail::make_input(q[k]);
  for (int k = 0; k < n; ++k) vr[static_cast<size_t>(k)] = detail::make_input(v[k]);
  for (int k = 0; k < n; ++k) ar[static_cast<size_t>(k)] = detail::make_input(a[k]);
  std::vector<ExternalLoadT<R>> lr;
  for (const auto& L : loads) {
    if (L.body < 0 || L.body >= num_bodies())
      throw InputError("external load on body index " + std::to_string(L.body) + ", expected 0.." +
                       std::to_string(num_bodies() - 1));
    ExternalLoadT<R> l;
    l.body = L.body;
    for (int k = 0; k < 3; ++k) l.point[k] = detail::make_input(L.point_G[k]);
    for (int k = 0; k < 3; ++k) l.force[k] = detail::make_input(L.force_G[k]);
    for (int k = 0; k < 3; ++k) l.moment[k] = detail::make_input(L.moment_G[k]);
    lr.push_back(l);
  }
  const auto pass = detail::forward_pass<R>(spec_, qr, vr, ar, true);
  const auto tau = detail::backward_pass<R>(spec_, pass, spec_.gravity, lr);
  R phi(0.0);
  for (int r = 0; r < n; ++r)
    if (w[r] != 0.0) phi += w[r] * tau[static_cast<size_t>(r)];
  tape.calc_adjoints(phi.index, adjoint);
  auto adj = [&](int input) { return input < static_cast<int>(adjoint.size()) ? adjoint[static_cast<size_t>(input)] : 0.0; };
  InverseDynamicsDerivatives out;
  out.tau.resize(n);
  for (int r = 0; r < n; ++r) out.tau[r] = tau[static_cast<size_t>(r)].v;
  out.dtau_dq.resize(1, n);
  out.dtau_dv.resize(1, n);
  out.dtau_da.resize(1, n);
  for (int k = 0; k < n; ++k) {
    out.dtau_dq(0, k) = adj(k);
    out.dtau_dv(0, k) = adj(n + k);
    out.dtau_da(0, k) = adj(2 * n + k);
  }
  out.dtau_dloads.resize(1, 6 * nl);
  out.dtau_dpoints.resize(1, 3 * nl);
  for (int i = 0; i < nl; ++i) {
    const int base = 3 * n + 9 * i;
    for (int k = 0; k < 3; ++k) {
      out.dtau_dpoints(0, 3 * i + k) = adj(base + k);
      out.dtau_dloads(0, 6 * i + k) = adj(base + 3 + k);
      out.dtau_dloads(0, 6 * i + 3 + k) = adj(base + 6 + k);
    }
  }
  return out;
}

// The hyper-dual reference (eq. 14b, last sentence): all 8 × 8 block pairs.
Eigen::MatrixXd Multibody::calc_inverse_dynamics_hessian_reference(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                                   const Eigen::VectorXd& a, const Eigen::VectorXd& w,
                                                                   const std::vector<ExternalLoad>& loads) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  check_sizes(a, "a");
  check_sizes(w, "w");
  const int n = nq(), nz = 3 * n;
  using D1 = Dual<kLanes>;
  using D2 = Dual<kLanes, D1>;
  const auto loads2 = convert_loads<D2>(spec_, loads);
  Eigen::VectorXd z(nz);
  z << q, v, a;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nz, nz);
  for (int I = 0; I < nz; I += kLanes) {
    const int nI = std::min(kLanes, nz - I);
    for (int J = 0; J <= I; J += kLanes) {
      const int nJ = std::min(kLanes, nz - J);
      // Hyper-dual seeding: outer lanes for block I, inner lanes for block J.
      std::vector<D2> zz(static_cast<size_t>(nz));
      for (int k = 0; k < nz; ++k) {
        D1 inner(z[k]);
        if (k >= J && k < J + nJ) inner.d[k - J] = 1.0;
        zz[static_cast<size_t>(k)] = D2(inner);
        if (k >= I && k < I + nI) zz[static_cast<size_t>(k)].d[k - I] = D1(1.0);
      }
      const std::vector<D2> qd(zz.begin(), zz.begin() + n), vd(zz.begin() + n, zz.begin() + 2 * n),
          ad(zz.begin() + 2 * n, zz.end());
      const auto pass = detail::forward_pass<D2>(spec_, qd, vd, ad, true);
      const auto tau = detail::backward_pass<D2>(spec_, pass, spec_.gravity, loads2);
      D2 s(0.0);
      for (int r = 0; r < n; ++r) s += w[r] * tau[static_cast<size_t>(r)];
      for (int i = 0; i < nI; ++i)
        for (int j = 0; j < nJ; ++j) {
          H(I + i, J + j) = s.d[i].d[j];
          H(J + j, I + i) = s.d[i].d[j];
        }
    }
  }
  return H;
}

StationKinematics Multibody::calc_station_kinematics(const Eigen::VectorXd& q, const Eigen::VectorXd& v, int body,
                                                     const Eigen::Vector3d& p_B) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  if (body < 0 || body >= num_bodies())
    throw InputError("station on body index " + std::to_string(body) + ", expected 0.." + std::to_string(num_bodies() - 1));
  const int n = nq();
  StationKinematics out;
  out.dp_dq.resize(3, n);
  out.dv_dq.resize(3, n);
  out.dw_dq.resize(3, n);
  out.dv_dv.resize(3, n);
  out.dw_dv.resize(3, n);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const auto qp = plain(q), vp = plain(v), ap = plain(zero);
  for (int block = 0; block < 2; ++block) {
    for (int start = 0; start < n; start += kLanes) {
      const int count = std::min(kLanes, n - start);
      const auto xs = seeded(block == 0 ? q : v, start, count);
      const auto pass = block == 0 ? detail::forward_pass<D>(spec_, xs, vp, ap, true)
                                   : detail::forward_pass<D>(spec_, qp, xs, ap, true);
      const auto& s = pass.bodies[body];
      const Vec3<D> r = s.R * detail::to_vec<D>(p_B);
      const Vec3<D> p = s.o + r, vel = s.vo + detail::cross(s.w, r);
      if (block == 0 && start == 0) {
        for (int k = 0; k < 3; ++k) {
          out.p[k] = p[k].v;
          out.v[k] = vel[k].v;
          out.w[k] = s.w[k].v;
          for (int j = 0; j < 3; ++j) out.R_GB(k, j) = s.R.m[k][j].v;
        }
      }
      for (int k = 0; k < 3; ++k)
        for (int l = 0; l < count; ++l) {
          if (block == 0) {
            out.dp_dq(k, start + l) = p[k].d[l];
            out.dv_dq(k, start + l) = vel[k].d[l];
            out.dw_dq(k, start + l) = s.w[k].d[l];
          } else {
            out.dv_dv(k, start + l) = vel[k].d[l];
            out.dw_dv(k, start + l) = s.w[k].d[l];
          }
        }
    }
  }
  return out;
}

}  // namespace sprintsim::model
