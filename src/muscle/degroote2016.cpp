#include "sprintsim/muscle/degroote2016.hpp"

#include <cmath>
#include <string>

#include "../core/dual.hpp"
#include "sprintsim/core/error.hpp"

namespace sprintsim::muscle {

namespace {

using detail::Dual;

// De Groote et al. 2016, Table 1 (the same values as Falisse's Faparam/Fvparam).
constexpr double kB[3][4] = {{0.814483478343008, 1.055033428970575, 0.162384573599574, 0.063303448465465},
                             {0.433004984392647, 0.716775413397760, -0.029947116970696, 0.200356847296188},
                             {0.1, 1.0, 0.353553390593274 /* 0.5·√0.5 */, 0.0}};
constexpr double kD1 = -0.318323436899127, kD2 = -8.149156043475250, kD3 = -0.374121508647863,
                 kD4 = 0.885644059915004;
constexpr double kPE = 4.0, kE0 = 0.6;
constexpr double kC1 = 0.2, kC2 = 0.995, kC3 = 0.25;

using std::exp;
using std::log;
using std::sqrt;

template <class T>
T active_fl(const T& l) {
  T f(0.0);
  for (const auto& b : kB) {
    const T den = b[2] + b[3] * l;
    const T u = (l - b[1]) / den;
    f += b[0] * exp(-0.5 * u * u);  // (60)
  }
  return f;
}
template <class T>
T passive_fl(const T& l) {
  return (exp(kPE * (l - 1.0) / kE0) - 1.0) / (std::exp(kPE) - 1.0);  // (61)
}
template <class T>
T force_velocity(const T& v) {
  const T z = kD2 * v + kD3;
  return kD1 * log(z + sqrt(z * z + 1.0)) + kD4;  // (62)
}
template <class T>
T tendon_length(const T& F, double kT) {
  return log((F + kC3) / kC1) / kT + kC2;  // (64)
}

}  // namespace

namespace {

/// The equilibrium kernel (eqs. 64–69), templated on the scalar.
template <class T>
T equilibrium(const MuscleParameters& p, const T& a, const T& F, const T& dF, const T& lMT, const T& vMT,
              double* out_lM = nullptr, double* out_vM = nullptr, double* out_cos = nullptr, double* out_lT = nullptr) {
  const double kT = p.tendon_stiffness;
  const T lT_norm = tendon_length(F, kT);
  const T lT = p.tendon_slack_length * lT_norm;
  // Tendon velocity from dF̃ᵀ/dt: dl̃ᵀ/dt = (dF̃ᵀ/dt)/(c₁ k_T exp(k_T (l̃ᵀ − c₂))) (eq. 65).
  const T dlT_norm = dF / (kC1 * kT * exp(kT * (lT_norm - kC2)));
  const T vT = p.tendon_slack_length * dlT_norm;
  // Constant fibre width w = lᴹ₀ sin α₀ (eq. 66).
  const double w = p.optimal_fiber_length * std::sin(p.pennation_at_optimal);
  const T along = lMT - lT;
  const T lM = sqrt(along * along + w * w);
  const T cos_a = along / lM;
  const T lM_norm = lM / p.optimal_fiber_length;
  // Fibre velocity vᴹ = (vᴹᵀ − vᵀ) cos α (eq. 67), normalised by vᴹmax = 12 lᴹ₀/s (eq. 68).
  const T vM_norm = (vMT - vT) * cos_a / (p.max_contraction_velocity * p.optimal_fiber_length);
  if (out_lM) {
    *out_lM = detail::value_of(lM_norm);
    *out_vM = detail::value_of(vM_norm);
    *out_cos = detail::value_of(cos_a);
    *out_lT = detail::value_of(lT_norm);
  }
  const T fM = a * active_fl(lM_norm) * force_velocity(vM_norm) + passive_fl(lM_norm) + p.fiber_damping * vM_norm;
  return fM * cos_a - F;  // (69)
}

template <class F>
CurveValue curve(F f, double x) {
  using D1 = Dual<1>;
  using D2 = Dual<1, D1>;
  D1 inner(x);
  inner.d[0] = 1.0;
  D2 xx(inner);
  xx.d[0] = D1(1.0);
  const D2 y = f(xx);
  return {y.v.v, y.v.d[0], y.d[0].d[0]};
}

void check(const MuscleParameters& p) {
  auto pos = [](double v, const char* n) {
    if (!(v > 0)) throw InputError(std::string("muscle parameter ") + n + " = " + std::to_string(v) + ", expected > 0");
  };
  pos(p.max_isometric_force, "max_isometric_force");
  pos(p.optimal_fiber_length, "optimal_fiber_length");
  pos(p.tendon_slack_length, "tendon_slack_length");
  pos(p.max_contraction_velocity, "max_contraction_velocity");
  pos(p.tendon_stiffness, "tendon_stiffness");
}

}  // namespace

CurveValue calc_active_force_length(double l) { return curve([](const auto& x) { return active_fl(x); }, l); }
CurveValue calc_passive_force_length(double l) { return curve([](const auto& x) { return passive_fl(x); }, l); }
CurveValue calc_force_velocity(double v) { return curve([](const auto& x) { return force_velocity(x); }, v); }
double calc_force_velocity_inverse(double f) { return (std::sinh((f - kD4) / kD1) - kD3) / kD2; }
CurveValue calc_tendon_force_length(double l, double kT) {
  const double e = std::exp(kT * (l - kC2));
  return {kC1 * e - kC3, kC1 * kT * e, kC1 * kT * kT * e};  // (63)
}
CurveValue calc_tendon_length_from_force(double F, double kT) {
  if (!(F + kC3 > 0)) throw InputError("normalised tendon force " + std::to_string(F) + ", expected > -0.25");
  const double u = F + kC3;
  return {std::log(u / kC1) / kT + kC2, 1.0 / (kT * u), -1.0 / (kT * u * u)};
}

namespace {
/// G(a, x, y) = (a f_a(l̃ᴹ) f_v(ṽᴹ) + f_p(l̃ᴹ) + β ṽᴹ) cos α with x = lᴹᵀ − lᵀ (the fibre's length
/// along the tendon) and y = vᴹᵀ − vᵀ: the part of eq. 69 that is not linear in F̃ᵀ (eq. 69a).
template <class T>
T fibre_term(const MuscleParameters& p, const T& a, const T& x, const T& y, double* out_lM, double* out_vM,
             double* out_cos) {
  const double w = p.optimal_fiber_length * std::sin(p.pennation_at_optimal);
  const T lM = sqrt(x * x + w * w);
  const T cos_a = x / lM;
  const T lM_norm = lM / p.optimal_fiber_length;
  const T vM_norm = y * cos_a / (p.max_contraction_velocity * p.optimal_fiber_length);
  *out_lM = detail::value_of(lM_norm);
  *out_vM = detail::value_of(vM_norm);
  *out_cos = detail::value_of(cos_a);
  return (a * active_fl(lM_norm) * force_velocity(vM_norm) + passive_fl(lM_norm) + p.fiber_damping * vM_norm) * cos_a;
}
}  // namespace

EquilibriumResult calc_equilibrium(const MuscleParameters& p, double a, double F, double dF, double lMT, double vMT,
                                   bool with_hessian) {
  // (69a) h = G(a, x, y) − F̃ᵀ with x = lᴹᵀ − lˢ l̃ᵀ(F̃ᵀ), y = vᴹᵀ − lˢ (dF̃ᵀ/dt) / (k_T (F̃ᵀ + c₃)):
  // G's derivatives in its three arguments by dual numbers, then the chain rule through x and y.
  check(p);
  if (!(F + kC3 > 0)) {  // outside the tendon curve: the reference kernel's NaN behaviour
    return calc_equilibrium_reference(p, a, F, dF, lMT, vMT, with_hessian);
  }
  const double kT = p.tendon_stiffness, ls = p.tendon_slack_length;
  const double u = F + kC3;
  EquilibriumResult r;
  r.tendon_force = p.max_isometric_force * F;
  r.tendon_length_norm = std::log(u / kC1) / kT + kC2;  // (64)
  const double x = lMT - ls * r.tendon_length_norm, y = vMT - ls * dF / (kT * u);
  // First and second derivatives of x and y in (F̃ᵀ, dF̃ᵀ/dt); ∂x/∂lᴹᵀ = ∂y/∂vᴹᵀ = 1.
  const double xF = -ls / (kT * u), xFF = ls / (kT * u * u);
  const double yF = ls * dF / (kT * u * u), yD = -ls / (kT * u);
  const double yFF = -2.0 * ls * dF / (kT * u * u * u), yFD = ls / (kT * u * u);
  // Inputs (a, F, dF, lMT, vMT) = indices 0..4; G's arguments (a, x, y).
  double Gg[3], GH[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  if (!with_hessian) {
    using D = Dual<3>;
    D A(a), X(x), Y(y);
    A.d[0] = X.d[1] = Y.d[2] = 1.0;
    const D G = fibre_term<D>(p, A, X, Y, &r.fiber_length_norm, &r.fiber_velocity_norm, &r.cos_pennation);
    r.residual = G.v - F;
    for (int i = 0; i < 3; ++i) Gg[i] = G.d[i];
  } else {
    using D1 = Dual<3>;
    using D2 = Dual<3, D1>;
    D2 in[3];
    const double x0[3] = {a, x, y};
    detail::seed_hessian<3>(x0, in);
    const D2 G = fibre_term<D2>(p, in[0], in[1], in[2], &r.fiber_length_norm, &r.fiber_velocity_norm, &r.cos_pennation);
    r.residual = G.v.v - F;
    for (int i = 0; i < 3; ++i) {
      Gg[i] = G.v.d[i];
      for (int j = 0; j < 3; ++j) GH[i][j] = G.d[i].d[j];
    }
  }
  // J: ∂(a, x, y)/∂(a, F, dF, lMT, vMT).
  const double J[3][5] = {{1, 0, 0, 0, 0}, {0, xF, 0, 1, 0}, {0, yF, yD, 0, 1}};
  for (int c = 0; c < 5; ++c) r.jacobian(0, c) = Gg[0] * J[0][c] + Gg[1] * J[1][c] + Gg[2] * J[2][c];
  r.jacobian(0, 1) -= 1.0;
  if (!with_hessian) return r;
  r.has_hessian = true;
  for (int c = 0; c < 5; ++c)
    for (int d = c; d < 5; ++d) {
      double h = 0;
      for (int i = 0; i < 3; ++i) {
        if (J[i][c] == 0.0) continue;
        for (int j = 0; j < 3; ++j) h += J[i][c] * GH[i][j] * J[j][d];
      }
      r.hessian(c, d) = r.hessian(d, c) = h;
    }
  r.hessian(1, 1) += Gg[1] * xFF + Gg[2] * yFF;
  r.hessian(1, 2) += Gg[2] * yFD;
  r.hessian(2, 1) += Gg[2] * yFD;
  return r;
}

EquilibriumResult calc_equilibrium_reference(const MuscleParameters& p, double a, double F, double dF, double lMT,
                                             double vMT, bool with_hessian) {
  check(p);
  constexpr int M = kEquilibriumInputs;
  const double x0[M] = {a, F, dF, lMT, vMT};
  EquilibriumResult r;
  r.tendon_force = p.max_isometric_force * F;
  if (!with_hessian) {
    using D = Dual<M>;
    D x[M];
    detail::seed_gradient<M>(x0, x);
    const D h = equilibrium<D>(p, x[0], x[1], x[2], x[3], x[4], &r.fiber_length_norm, &r.fiber_velocity_norm,
                               &r.cos_pennation, &r.tendon_length_norm);
    r.residual = h.v;
    for (int i = 0; i < M; ++i) r.jacobian(0, i) = h.d[i];
    return r;
  }
  using D1 = Dual<M>;
  using D2 = Dual<M, D1>;
  D2 x[M];
  detail::seed_hessian<M>(x0, x);
  const D2 h = equilibrium<D2>(p, x[0], x[1], x[2], x[3], x[4], &r.fiber_length_norm, &r.fiber_velocity_norm,
                               &r.cos_pennation, &r.tendon_length_norm);
  r.residual = h.v.v;
  r.has_hessian = true;
  for (int i = 0; i < M; ++i) {
    r.jacobian(0, i) = h.v.d[i];
    for (int j = 0; j < M; ++j) r.hessian(i, j) = h.d[i].d[j];
  }
  return r;
}

ActivationConstraints calc_activation_constraints(double a, double adot, double tau_act, double tau_deact) {
  ActivationConstraints c;
  c.lower = adot + a / tau_deact;          // (70) ≥ 0
  c.upper = adot - (1.0 - a) / tau_act;    // (71) ≤ 0
  c.dlower_da = 1.0 / tau_deact;
  c.dupper_da = 1.0 / tau_act;
  return c;
}

}  // namespace sprintsim::muscle
