// Inverse dynamics τ(q, v, a, loads) and its exact partial derivatives
// (docs/theory.md eqs. 10–14).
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

}  // namespace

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
  out.tau = calc_inverse_dynamics(q, v, a, loads);
  out.dtau_dq.resize(n, n);
  out.dtau_dv.resize(n, n);
  const auto loads_d = convert_loads<D>(spec_, loads);
  const auto qp = plain(q), vp = plain(v), ap = plain(a);
  // ∂τ/∂q and ∂τ/∂v: dual numbers seeded kLanes directions at a time (eq. 14).
  for (int block = 0; block < 2; ++block) {
    const Eigen::VectorXd& x = block == 0 ? q : v;
    Eigen::MatrixXd& J = block == 0 ? out.dtau_dq : out.dtau_dv;
    for (int start = 0; start < n; start += kLanes) {
      const int count = std::min(kLanes, n - start);
      const auto xs = seeded(x, start, count);
      const auto pass = block == 0 ? detail::forward_pass<D>(spec_, xs, vp, ap, true)
                                   : detail::forward_pass<D>(spec_, qp, xs, ap, true);
      const auto tau = detail::backward_pass<D>(spec_, pass, spec_.gravity, loads_d);
      for (int i = 0; i < n; ++i)
        for (int l = 0; l < count; ++l) J(i, start + l) = tau[i].d[l];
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

Eigen::MatrixXd Multibody::calc_inverse_dynamics_hessian(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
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
