#include "sprintsim/contact/smooth_contact.hpp"

#include <algorithm>
#include <cmath>

#include "../core/dual.hpp"
#include "sprintsim/core/error.hpp"

namespace sprintsim::contact {

namespace {

using detail::Dual;
using detail::Vec3;
using detail::value_of;

template <class T>
Vec3<T> lift(const Eigen::Vector3d& v) {
  return {T(v[0]), T(v[1]), T(v[2])};
}

/// The force law, templated on the scalar (theory.md eqs. 30–37). Variable
/// names follow Simbody's implementation so the two can be read side by side.
template <class T>
void kernel(const Vec3<T>& p_C, const Vec3<T>& v_C, const Vec3<T>& w_B, const T& stiffness, const T& dissipation,
            const SmoothContactParameters& P, Vec3<T>& force, Vec3<T>& point, T& indentation) {
  using std::pow;
  using std::sqrt;
  using std::tanh;
  const double R = P.radius;
  // Simbody's half-space normal points into the ground: n = −plane_normal.
  const Vec3<T> n = lift<T>(-P.plane_normal);
  const Vec3<T> d = p_C - lift<T>(P.plane_point);
  indentation = dot(d, n) + T(R);                                 // (30)
  const Vec3<T> contact = p_C + T(R) * n;                          // sphere surface along n
  point = contact - T(0.5) * indentation * n;                      // (31) midway point
  const Vec3<T> v = v_C + cross(w_B, point - p_C);                 // velocity of the sphere point there
  const T vnormal = dot(v, n);
  const Vec3<T> vtangent = v - vnormal * n;
  const T k = 0.5 * pow(stiffness, 2.0 / 3.0);                     // (32)
  const T fh_pos = (4.0 / 3.0) * k * sqrt(R * k) * pow(sqrt(indentation * indentation + P.cf), 1.5);
  const T fh_smooth = fh_pos * (0.5 + 0.5 * tanh(P.bd * indentation));                 // (33)
  const T c = dissipation;
  const T fhc_pos = fh_smooth * (1.0 + 1.5 * c * vnormal);                            // (34)
  const T fhc_smooth = fhc_pos * (0.5 + 0.5 * tanh(P.bv * (vnormal + 2.0 / (3.0 * c))));  // (35)
  const T vslip = sqrt(dot(vtangent, vtangent) + P.cf);                                // (36)
  const T vrel = vslip / P.transition_velocity;
  // Simbody takes min(vrel, 1) here: the friction law has a kink at vslip = v_t. With
  // friction_smoothing ε > 0 the smooth min ½ (v_r + 1 − √((v_r − 1)² + ε²)) (37a) instead.
  const double eps = P.friction_smoothing;
  const T ramp = eps > 0 ? T(0.5) * (vrel + 1.0 - sqrt((vrel - 1.0) * (vrel - 1.0) + eps * eps))
                         : (value_of(vrel) < 1.0 ? vrel : T(1.0));
  const T ff = fhc_smooth * (ramp * (P.dynamic_friction + 2.0 * (P.static_friction - P.dynamic_friction) /
                                                               (1.0 + vrel * vrel)) +
                             P.viscous_friction * vslip);                              // (37)
  // Simbody's `force` acts on the half-space; the sphere gets its negative.
  const Vec3<T> f_halfspace = fhc_smooth * n + (ff / vslip) * vtangent;
  force = T(-1.0) * f_halfspace;
}

void check(double stiffness, double dissipation, const SmoothContactParameters& P) {
  if (!(stiffness > 0)) throw InputError("contact stiffness " + std::to_string(stiffness) + ", expected > 0");
  if (!(dissipation > 0)) throw InputError("contact dissipation " + std::to_string(dissipation) + ", expected > 0");
  if (!(P.radius > 0)) throw InputError("contact sphere radius " + std::to_string(P.radius) + ", expected > 0");
  if (!(P.friction_smoothing >= 0))
    throw InputError("contact friction smoothing " + std::to_string(P.friction_smoothing) + ", expected >= 0");
  if (!(P.transition_velocity > 0))
    throw InputError("contact transition velocity " + std::to_string(P.transition_velocity) + ", expected > 0");
}

Eigen::Vector3d val(const Vec3<double>& v) { return {v.x, v.y, v.z}; }

}  // namespace

ContactKernelResult calc_smooth_contact_value(const Eigen::Vector3d& p_C, const Eigen::Vector3d& v_C,
                                              const Eigen::Vector3d& w_B, double stiffness, double dissipation,
                                              const SmoothContactParameters& P) {
  check(stiffness, dissipation, P);
  ContactKernelResult r;
  Vec3<double> f, pt;
  kernel<double>(lift<double>(p_C), lift<double>(v_C), lift<double>(w_B), stiffness, dissipation, P, f, pt,
                 r.indentation);
  r.force = val(f);
  r.point = val(pt);
  return r;
}

ContactKernelResult calc_smooth_contact(const Eigen::Vector3d& p_C, const Eigen::Vector3d& v_C,
                                        const Eigen::Vector3d& w_B, double stiffness, double dissipation,
                                        const SmoothContactParameters& P, bool with_hessian) {
  constexpr int M = kContactInputs;
  check(stiffness, dissipation, P);
  double x0[M];
  for (int k = 0; k < 3; ++k) {
    x0[k] = p_C[k];
    x0[3 + k] = v_C[k];
    x0[6 + k] = w_B[k];
  }
  x0[9] = stiffness;
  x0[10] = dissipation;
  ContactKernelResult r;
  if (!with_hessian) {
    using D = Dual<M>;
    D x[M];
    detail::seed_gradient<M>(x0, x);
    Vec3<D> f, pt;
    D ind;
    kernel<D>({x[0], x[1], x[2]}, {x[3], x[4], x[5]}, {x[6], x[7], x[8]}, x[9], x[10], P, f, pt, ind);
    r.indentation = ind.v;
    for (int k = 0; k < 3; ++k) {
      r.force[k] = f[k].v;
      r.point[k] = pt[k].v;
      for (int i = 0; i < M; ++i) {
        r.jacobian(k, i) = f[k].d[i];
        r.jacobian(3 + k, i) = pt[k].d[i];
      }
    }
    return r;
  }
  // Second order: Dual<M, Dual<M>> with both levels seeded (hyper-dual).
  using D1 = Dual<M>;
  using D2 = Dual<M, D1>;
  D2 x[M];
  detail::seed_hessian<M>(x0, x);
  Vec3<D2> f, pt;
  D2 ind;
  kernel<D2>({x[0], x[1], x[2]}, {x[3], x[4], x[5]}, {x[6], x[7], x[8]}, x[9], x[10], P, f, pt, ind);
  r.indentation = ind.v.v;
  r.has_hessian = true;
  for (int k = 0; k < 6; ++k) {
    const D2& out = k < 3 ? f[k] : pt[k - 3];
    if (k < 3) r.force[k] = out.v.v;
    else r.point[k - 3] = out.v.v;
    for (int i = 0; i < M; ++i) {
      r.jacobian(k, i) = out.v.d[i];
      for (int j = 0; j < M; ++j) r.hessian[k](i, j) = out.d[i].d[j];
    }
  }
  return r;
}

}  // namespace sprintsim::contact
