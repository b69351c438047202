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
/// along the tendon) and y = vᴹᵀ − vᵀ: the part of eq. 69 that is not linear in F̃ᵀ (eq. 69a),
/// with its gradient and (when GH is not null) Hessian in closed form
/// (eq. 69b): the curves' first and second derivatives and the chain rule
/// through l̃ᴹ(x), cos α(x) and ṽᴹ(x, y).
double fibre_term_derivatives(const MuscleParameters& p, double a, double x, double y, double Gg[3], double (*GH)[3],
                              EquilibriumResult& r) {
  const double l0 = p.optimal_fiber_length, il0 = 1.0 / l0;
  const double w = l0 * std::sin(p.pennation_at_optimal), w2 = w * w;
  const double lM = std::sqrt(x * x + w2), inv = 1.0 / lM, inv2 = inv * inv;
  const double c = x * inv, c1 = w2 * inv2 * inv, c2 = -3.0 * x * c1 * inv2;  // cos α and its x-derivatives
  const double l = lM * il0, l1 = c * il0, l2 = c1 * il0;                     // l̃ᴹ
  const double k = il0 / p.max_contraction_velocity;
  const double v = k * y * c, vx = k * y * c1, vy = k * c, vxx = k * y * c2, vxy = k * c1;  // ṽᴹ (v_yy = 0)
  r.fiber_length_norm = l;
  r.fiber_velocity_norm = v;
  r.cos_pennation = c;
  // Active force–length (60): three Gaussians g = b₀ exp(−u²/2), u = (l − b₁)/(b₂ + b₃ l).
  double fa = 0, fa1 = 0, fa2 = 0;
  for (const auto& b : kB) {
    const double iden = 1.0 / (b[2] + b[3] * l), u = (l - b[1]) * iden;
    const double u1 = (b[2] + b[1] * b[3]) * iden * iden, u2 = -2.0 * b[3] * u1 * iden;
    const double g = b[0] * std::exp(-0.5 * u * u);
    fa += g;
    fa1 -= g * u * u1;
    fa2 += g * (u * u * u1 * u1 - u1 * u1 - u * u2);
  }
  // Passive force–length (61) and force–velocity (62).
  constexpr double kp = kPE / kE0;
  static const double ipe = 1.0 / (std::exp(kPE) - 1.0);
  const double ep = std::exp(kp * (l - 1.0)) * ipe;
  const double fp = ep - ipe, fp1 = kp * ep, fp2 = kp * kp * ep;
  const double z = kD2 * v + kD3, s = std::sqrt(z * z + 1.0), is = 1.0 / s;
  const double fv = kD1 * std::log(z + s) + kD4, fv1 = kD1 * kD2 * is, fv2 = -fv1 * kD2 * z * is * is;
  const double beta = p.fiber_damping;
  // B = a f_a f_v + f_p + β ṽ; G = B cos α.
  const double B = a * fa * fv + fp + beta * v;
  const double Ba = fa * fv;
  const double fal = fa1 * l1;  // ∂f_a/∂x
  const double Bx = a * (fal * fv + fa * fv1 * vx) + fp1 * l1 + beta * vx;
  const double By = (a * fa * fv1 + beta) * vy;
  Gg[0] = Ba * c;
  Gg[1] = Bx * c + B * c1;
  Gg[2] = By * c;
  if (GH) {
    const double Bax = fal * fv + fa * fv1 * vx, Bay = fa * fv1 * vy;
    const double Bxx = a * ((fa2 * l1 * l1 + fa1 * l2) * fv + 2.0 * fal * fv1 * vx + fa * (fv2 * vx * vx + fv1 * vxx)) +
                       fp2 * l1 * l1 + fp1 * l2 + beta * vxx;
    const double Bxy = a * (fal * fv1 * vy + fa * (fv2 * vx * vy + fv1 * vxy)) + beta * vxy;
    const double Byy = a * fa * fv2 * vy * vy;
    GH[0][0] = 0.0;
    GH[0][1] = GH[1][0] = Bax * c + Ba * c1;
    GH[0][2] = GH[2][0] = Bay * c;
    GH[1][1] = Bxx * c + 2.0 * Bx * c1 + B * c2;
    GH[1][2] = GH[2][1] = Bxy * c + By * c1;
    GH[2][2] = Byy * c;
  }
  return B * c;
}

}  // namespace

EquilibriumResult calc_equilibrium(const MuscleParameters& p, double a, double F, double dF, double lMT, double vMT,
                                   bool with_hessian) {
  if (!(p.max_isometric_force > 0 && p.optimal_fiber_length > 0 && p.tendon_slack_length > 0 &&
        p.max_contraction_velocity > 0 && p.tendon_stiffness > 0))
    check(p);  // names the offending parameter
  // (69a) h = G(a, x, y) − F̃ᵀ with x = lᴹᵀ − lˢ l̃ᵀ(F̃ᵀ), y = vᴹᵀ − lˢ (dF̃ᵀ/dt) / (k_T (F̃ᵀ + c₃)):
  // G's derivatives in its three arguments in closed form (69b), then the chain rule through x and y.
  if (!(F + kC3 > 0)) {  // outside the tendon curve: the reference kernel's NaN behaviour
    return calc_equilibrium_reference(p, a, F, dF, lMT, vMT, with_hessian);
  }
  const double kT = p.tendon_stiffness, ls = p.tendon_slack_length;
  const double u = F + kC3;
  EquilibriumResult r;
  r.tendon_force = p.max_isometric_force * F;
  const double iu = 1.0 / u, lk = ls * iu / kT;  // lˢ / (k_T (F̃ᵀ + c₃))
  r.tendon_length_norm = std::log(u * (1.0 / kC1)) / kT + kC2;  // (64)
  const double x = lMT - ls * r.tendon_length_norm, y = vMT - dF * lk;  // (65)
  // First and second derivatives of x and y in (F̃ᵀ, dF̃ᵀ/dt); ∂x/∂lᴹᵀ = ∂y/∂vᴹᵀ = 1.
  const double xF = -lk, xFF = lk * iu;
  const double yF = lk * dF * iu, yD = -lk;
  const double yFF = -2.0 * yF * iu, yFD = lk * iu;
  // Inputs (a, F, dF, lMT, vMT) = indices 0..4; G's arguments (a, x, y).
  double Gg[3], GH[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  r.residual = fibre_term_derivatives(p, a, x, y, Gg, with_hessian ? GH : nullptr, r) - F;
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
