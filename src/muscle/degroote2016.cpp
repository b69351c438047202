#include "sprintsim/muscle/degroote2016.hpp"

#include <cmath>
#include <string>

#include "../core/dual.hpp"
#include "equilibrium_kernel.hpp"
#include "sprintsim/core/error.hpp"

namespace sprintsim::muscle {

namespace {

using detail::Dual;
using namespace kernel;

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
/// The offset o of (61a): f_p is zero at l̃ = zero_length.
double passive_offset(double zero_length) { return zero_length == 1.0 ? 1.0 : std::exp(kPE * (zero_length - 1.0) / kE0); }
template <class T>
T passive_fl(const T& l, double offset) {
  return (exp(kPE * (l - 1.0) / kE0) - offset) / (std::exp(kPE) - 1.0);  // (61), (61a)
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
  const T fM = a * active_fl(lM_norm) * force_velocity(vM_norm) + passive_fl(lM_norm, passive_offset(p.passive_zero_length)) + p.fiber_damping * vM_norm;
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
  if (!(p.passive_zero_length >= 0 && p.passive_zero_length <= 1))
    throw InputError("muscle parameter passive_zero_length = " + std::to_string(p.passive_zero_length) + ", expected in [0, 1]");
}

}  // namespace

CurveValue calc_active_force_length(double l) { return curve([](const auto& x) { return active_fl(x); }, l); }
CurveValue calc_passive_force_length(double l, double zero_length) {
  const double o = passive_offset(zero_length);
  return curve([o](const auto& x) { return passive_fl(x, o); }, l);
}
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

struct ScalarMath {
  static double exp(double x) { return std::exp(x); }
  static double log(double x) { return std::log(x); }
  static double sqrt(double x) { return std::sqrt(x); }
};

void fill(const double* out, bool hessian, EquilibriumResult& r) {
  r.residual = out[kRes];
  for (int c = 0; c < 5; ++c) r.jacobian(0, c) = out[kJac + c];
  r.fiber_length_norm = out[kLM];
  r.fiber_velocity_norm = out[kVM];
  r.cos_pennation = out[kCos];
  r.tendon_length_norm = out[kLT];
  if (!hessian) return;
  r.has_hessian = true;
  int s = kHess;
  for (int c = 0; c < 5; ++c)
    for (int d = c; d < 5; ++d, ++s) r.hessian(c, d) = r.hessian(d, c) = out[s];
}

bool valid(const MuscleParameters& p) {
  return p.max_isometric_force > 0 && p.optimal_fiber_length > 0 && p.tendon_slack_length > 0 &&
         p.max_contraction_velocity > 0 && p.tendon_stiffness > 0 && p.passive_zero_length >= 0 && p.passive_zero_length <= 1;
}

}  // namespace

EquilibriumResult calc_equilibrium(const MuscleParameters& p, double a, double F, double dF, double lMT, double vMT,
                                   bool with_hessian) {
  if (!valid(p)) check(p);  // names the offending parameter
  if (!(F + kC3 > 0)) {     // outside the tendon curve: the reference kernel's NaN behaviour
    return calc_equilibrium_reference(p, a, F, dF, lMT, vMT, with_hessian);
  }
  double out[kOut];
  equilibrium_kernel<double, ScalarMath>(p.optimal_fiber_length, p.optimal_fiber_length * std::sin(p.pennation_at_optimal),
                                         p.max_contraction_velocity, p.tendon_slack_length, p.tendon_stiffness,
                                         p.fiber_damping, passive_offset(p.passive_zero_length), a, F, dF, lMT, vMT,
                                         with_hessian, out);
  EquilibriumResult r;
  r.tendon_force = p.max_isometric_force * F;
  fill(out, with_hessian, r);
  return r;
}

static_assert(int(kEquilibriumValues) == int(kOut) && int(kResidual) == int(kRes) && int(kGradient) == int(kJac) &&
              int(kHessianUpper) == int(kHess) && int(kFiberVelocityNorm) == int(kVM) && int(kCosPennation) == int(kCos) &&
              int(kFiberLengthNorm) == int(kLM) && int(kTendonLengthNorm) == int(kLT));

EquilibriumSet make_equilibrium_set(std::vector<MuscleParameters> parameters) {
  EquilibriumSet s;
  s.parameters = std::move(parameters);
  const size_t n = s.parameters.size(), groups = (n + 3) / 4;
  s.packed.assign(groups * kPacked, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const auto& p = s.parameters[i];
    check(p);
    double* g = s.packed.data() + (i / 4) * kPacked + i % 4;
    g[0] = p.optimal_fiber_length;
    g[4] = p.optimal_fiber_length * std::sin(p.pennation_at_optimal);
    g[8] = p.max_contraction_velocity;
    g[12] = p.tendon_slack_length;
    g[16] = p.tendon_stiffness;
    g[20] = p.fiber_damping;
    g[24] = passive_offset(p.passive_zero_length);
  }
  return s;
}

void calc_equilibria(const EquilibriumSet& set, const double* a, const double* F, const double* dF, const double* lMT,
                     const double* vMT, bool hessian, double* out) {
  const int count = static_cast<int>(set.parameters.size());
  // One MTU: the scalar kernel, or outside the tendon curve the reference's NaNs.
  auto one = [&](int i) {
    double* o = out + static_cast<size_t>(i) * kOut;
    if (F[i] + kC3 > 0) {
      const double* g = set.packed.data() + static_cast<size_t>(i / 4) * kPacked + i % 4;
      equilibrium_kernel<double, ScalarMath>(g[0], g[4], g[8], g[12], g[16], g[20], g[24], a[i], F[i], dF[i], lMT[i],
                                             vMT[i], hessian, o);
      return;
    }
    const auto r = calc_equilibrium_reference(set.parameters[static_cast<size_t>(i)], a[i], F[i], dF[i], lMT[i], vMT[i],
                                              hessian);
    o[kRes] = r.residual;
    for (int c = 0; c < 5; ++c) o[kJac + c] = r.jacobian(0, c);
    for (int c = 0, k = kHess; c < 5; ++c)
      for (int d = c; d < 5; ++d, ++k) o[k] = r.hessian(c, d);
    o[kLM] = r.fiber_length_norm;
    o[kVM] = r.fiber_velocity_norm;
    o[kCos] = r.cos_pennation;
    o[kLT] = r.tendon_length_norm;
  };
  int i = 0;
#ifdef SPRINTSIM_AVX2_KERNELS
  static const bool vector = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (vector)
    for (; i + 4 <= count; i += 4) {
      if (F[i] + kC3 > 0 && F[i + 1] + kC3 > 0 && F[i + 2] + kC3 > 0 && F[i + 3] + kC3 > 0)
        kernel::equilibria4_avx2(set.packed.data() + static_cast<size_t>(i / 4) * kPacked, a + i, F + i, dF + i, lMT + i,
                                 vMT + i, hessian, out + static_cast<size_t>(i) * kOut);
      else
        for (int j = i; j < i + 4; ++j) one(j);
    }
#endif
  for (; i < count; ++i) one(i);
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
