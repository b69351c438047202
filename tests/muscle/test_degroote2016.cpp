#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "sprintsim/core/error.hpp"
#include "sprintsim/muscle/degroote2016.hpp"

using namespace sprintsim;
using muscle::CurveValue;

namespace {
muscle::MuscleParameters vastus() {
  muscle::MuscleParameters p;
  p.max_isometric_force = 2 * 1294.0;  // 2 × the generic model's, as the paper
  p.optimal_fiber_length = 0.084;
  p.tendon_slack_length = 0.157;
  p.pennation_at_optimal = 0.0524;
  return p;
}
void check_curve(CurveValue (*f)(double), double x) {
  const double h = 1e-6;
  const CurveValue v = f(x), vp = f(x + h), vm = f(x - h);
  CHECK(v.df == Approx((vp.f - vm.f) / (2 * h)).epsilon(1e-6).margin(1e-8));
  CHECK(v.d2f == Approx((vp.df - vm.df) / (2 * h)).epsilon(1e-6).margin(1e-6));
}
}  // namespace

TEST_CASE("De Groote 2016 curves hit their landmarks", "[unit]") {
  CHECK(muscle::calc_active_force_length(1.0).f == Approx(1.0).margin(2e-3));
  double peak = 0, at = 0;
  for (double l = 0.5; l <= 1.5; l += 1e-4)
    if (muscle::calc_active_force_length(l).f > peak) peak = muscle::calc_active_force_length(l).f, at = l;
  CHECK(at == Approx(1.0).margin(0.05));  // the peak sits at optimal fibre length
  CHECK(peak == Approx(1.0).margin(0.01));
  CHECK(muscle::calc_active_force_length(0.3).f < 0.15);
  CHECK(muscle::calc_passive_force_length(1.0).f == Approx(0.0).margin(1e-15));
  CHECK(muscle::calc_passive_force_length(1.6).f == Approx(1.0).margin(1e-12));
  CHECK(muscle::calc_passive_force_length(0.5).f < 0);  // De Groote 2016's curve dips below zero under l̃ = 1
  // Raised to be zero at 0.2 (eq. 61a, Falisse et al.'s code): non-negative above it, +0.0186 at
  // l̃ = 1, the same slope everywhere.
  CHECK(muscle::calc_passive_force_length(0.2, 0.2).f == Approx(0.0).margin(1e-15));
  CHECK(muscle::calc_passive_force_length(0.5, 0.2).f > 0);
  CHECK(muscle::calc_passive_force_length(1.0, 0.2).f == Approx(0.0186).margin(1e-4));
  for (double l : {0.3, 1.0, 1.6})
    CHECK(muscle::calc_passive_force_length(l, 0.2).f - muscle::calc_passive_force_length(l).f ==
          Approx((1 - std::exp(-4.0 * 0.8 / 0.6)) / (std::exp(4.0) - 1)).epsilon(1e-12));
  CHECK(muscle::calc_passive_force_length(1.3, 0.2).df == Approx(muscle::calc_passive_force_length(1.3).df).epsilon(1e-14));
  CHECK(muscle::calc_force_velocity(0.0).f == Approx(1.0).margin(3e-3));
  CHECK(muscle::calc_force_velocity(-1.0).f == Approx(0.0).margin(0.02));  // maximal shortening
  CHECK(muscle::calc_force_velocity(1.0).f > 1.4);                          // eccentric
  CHECK(muscle::calc_force_velocity_inverse(muscle::calc_force_velocity(0.37).f) == Approx(0.37).margin(1e-12));
  CHECK(muscle::calc_tendon_force_length(1.0).f == Approx(0.0).margin(0.012));  // ≈ 0 at slack length
  const double lT = muscle::calc_tendon_length_from_force(1.0).f;
  CHECK(muscle::calc_tendon_force_length(lT).f == Approx(1.0).epsilon(1e-12));
  CHECK(lT == Approx(1.047).margin(0.001));  // ≈ 4.7 % strain at maximal isometric force (k_T = 35)
}

TEST_CASE("curve derivatives agree with central differences", "[derivative]") {
  for (double x : {0.4, 0.7, 0.95, 1.0, 1.2, 1.5}) {
    check_curve(muscle::calc_active_force_length, x);
    check_curve([](double l) { return muscle::calc_passive_force_length(l); }, x);
    check_curve([](double l) { return muscle::calc_passive_force_length(l, 0.2); }, x);
  }
  for (double v : {-0.9, -0.3, 0.0, 0.2, 0.8}) check_curve(muscle::calc_force_velocity, v);
  for (double l : {0.99, 1.0, 1.02, 1.05}) check_curve([](double x) { return muscle::calc_tendon_force_length(x); }, l);
  for (double F : {0.0, 0.3, 1.0, 2.5}) check_curve([](double x) { return muscle::calc_tendon_length_from_force(x); }, F);
}

TEST_CASE("equilibrium residual: first and second derivatives agree with central differences", "[derivative]") {
  auto p = vastus();
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < 100; ++k) {
    p.passive_zero_length = k % 2 ? 1.0 : 0.2;
    const double x[5] = {0.05 + 0.95 * U(rng), 0.05 + 1.5 * U(rng), -20 + 40 * U(rng),
                         p.tendon_slack_length + p.optimal_fiber_length * (0.7 + 0.6 * U(rng)), -1.0 + 2.0 * U(rng)};
    const auto r = muscle::calc_equilibrium(p, x[0], x[1], x[2], x[3], x[4], true);
    const auto val = [&](const double* y) { return muscle::calc_equilibrium(p, y[0], y[1], y[2], y[3], y[4]).residual; };
    const auto grad = [&](const double* y) { return muscle::calc_equilibrium(p, y[0], y[1], y[2], y[3], y[4]).jacobian; };
    for (int i = 0; i < 5; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
      double xp[5], xm[5];
      std::copy(x, x + 5, xp);
      std::copy(x, x + 5, xm);
      xp[i] += h;
      xm[i] -= h;
      INFO("case " << k << " input " << i);
      CHECK(r.jacobian(0, i) == Approx((val(xp) - val(xm)) / (2 * h)).epsilon(1e-5).margin(1e-7));
      const Eigen::Matrix<double, 1, 5> g = (grad(xp) - grad(xm)) / (2 * h);
      for (int j = 0; j < 5; ++j) CHECK(r.hessian(j, i) == Approx(g(0, j)).epsilon(1e-4).margin(1e-5));
    }
    CHECK((r.hessian - r.hessian.transpose()).cwiseAbs().maxCoeff() < 1e-9 * std::max(1.0, r.hessian.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("the implicit equilibrium agrees with an explicit integration on a length ramp", "[unit]") {
  // Explicit: state l̃ᴹ, ṽᴹ from inverting f_v (no damping). Implicit: state F̃ᵀ,
  // dF̃ᵀ/dt from solving the equilibrium residual = 0 by Newton. Both RK4.
  auto p = vastus();
  p.fiber_damping = 0.0;
  const double a = 0.6, T = 0.3, dt = 1e-4;
  const double l0 = p.tendon_slack_length * 1.01 + p.optimal_fiber_length * std::cos(p.pennation_at_optimal);
  const auto lMT = [&](double t) { return l0 + 0.25 * p.optimal_fiber_length * std::sin(2 * M_PI * t / T); };
  const auto vMT = [&](double t) { return 0.25 * p.optimal_fiber_length * 2 * M_PI / T * std::cos(2 * M_PI * t / T); };
  const double w = p.optimal_fiber_length * std::sin(p.pennation_at_optimal);
  // Explicit fibre-length dynamics.
  auto lm_rate = [&](double t, double lm) {
    const double lM = lm * p.optimal_fiber_length;
    const double cos_a = std::sqrt(lM * lM - w * w) / lM;
    const double lT = (lMT(t) - lM * cos_a) / p.tendon_slack_length;
    const double FT = muscle::calc_tendon_force_length(lT).f;
    const double fv = (FT / cos_a - muscle::calc_passive_force_length(lm).f) / (a * muscle::calc_active_force_length(lm).f);
    return muscle::calc_force_velocity_inverse(fv) * p.max_contraction_velocity;  // dl̃ᴹ/dt
  };
  auto FT_of_lm = [&](double t, double lm) {
    const double lM = lm * p.optimal_fiber_length;
    const double cos_a = std::sqrt(lM * lM - w * w) / lM;
    return muscle::calc_tendon_force_length((lMT(t) - lM * cos_a) / p.tendon_slack_length).f;
  };
  // Implicit tendon-force dynamics.
  auto F_rate = [&](double t, double F) {
    double dF = 0;
    for (int it = 0; it < 50; ++it) {
      const auto r = muscle::calc_equilibrium(p, a, F, dF, lMT(t), vMT(t));
      const double step = r.residual / r.jacobian(0, 2);
      dF -= step;
      if (std::abs(step) < 1e-12) break;
    }
    return dF;
  };
  // Start both from the same state: the fibre length whose explicit rate is zero at t = 0.
  double lm = 1.0;
  for (int it = 0; it < 100; ++it) {
    const double h = 1e-7;
    const double g = lm_rate(0, lm), dg = (lm_rate(0, lm + h) - lm_rate(0, lm - h)) / (2 * h);
    lm -= 0.5 * g / dg;
    if (std::abs(g / dg) < 1e-12) break;
  }
  double F = FT_of_lm(0, lm);
  double worst = 0;
  for (double t = 0; t < T - 1e-12; t += dt) {
    const double k1 = lm_rate(t, lm), k2 = lm_rate(t + dt / 2, lm + dt / 2 * k1), k3 = lm_rate(t + dt / 2, lm + dt / 2 * k2),
                 k4 = lm_rate(t + dt, lm + dt * k3);
    lm += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    const double j1 = F_rate(t, F), j2 = F_rate(t + dt / 2, F + dt / 2 * j1), j3 = F_rate(t + dt / 2, F + dt / 2 * j2),
                 j4 = F_rate(t + dt, F + dt * j3);
    F += dt / 6 * (j1 + 2 * j2 + 2 * j3 + j4);
    worst = std::max(worst, std::abs(F - FT_of_lm(t + dt, lm)));
  }
  CHECK(worst < 1e-6);
  CHECK(F > 0.05);  // the muscle was loaded
}

TEST_CASE("activation dynamics as two linear inequalities", "[unit]") {
  const auto c = muscle::calc_activation_constraints(0.3, 5.0);
  CHECK(c.lower == Approx(5.0 + 0.3 / 0.060));
  CHECK(c.upper == Approx(5.0 - 0.7 / 0.015));
  CHECK(c.dlower_da == Approx(1 / 0.060));
  CHECK(c.dupper_da == Approx(1 / 0.015));
  // Fastest admissible rise and fall: the bounds themselves.
  CHECK(muscle::calc_activation_constraints(0.3, (1 - 0.3) / 0.015).upper == Approx(0.0).margin(1e-12));
  CHECK(muscle::calc_activation_constraints(0.3, -0.3 / 0.060).lower == Approx(0.0).margin(1e-12));
  auto p = vastus();
  p.optimal_fiber_length = 0;
  CHECK_THROWS_WITH(muscle::calc_equilibrium(p, 0.5, 0.5, 0, 0.3, 0), Catch::Contains("optimal_fiber_length = 0"));
}

TEST_CASE("equilibrium: the chain-rule derivatives equal the all-input dual-number reference", "[derivative]") {
  auto p = vastus();
  p.fiber_damping = 0.01;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> U(0, 1);
  for (int k = 0; k < 200; ++k) {
    p.pennation_at_optimal = k % 2 ? 0.0 : 0.3 * U(rng);
    p.passive_zero_length = k % 3 ? 1.0 : 0.2;
    const double x[5] = {0.01 + 0.99 * U(rng), -0.2 + 2.0 * U(rng), -50 + 100 * U(rng),
                         p.tendon_slack_length + p.optimal_fiber_length * (0.3 + 1.3 * U(rng)), -2.0 + 4.0 * U(rng)};
    for (bool hess : {false, true}) {
      const auto r = muscle::calc_equilibrium(p, x[0], x[1], x[2], x[3], x[4], hess);
      const auto ref = muscle::calc_equilibrium_reference(p, x[0], x[1], x[2], x[3], x[4], hess);
      INFO("case " << k << " hessian " << hess);
      CHECK(r.residual == Approx(ref.residual).epsilon(1e-12).margin(1e-12));
      CHECK((r.jacobian - ref.jacobian).norm() <= 1e-10 * (1 + ref.jacobian.norm()));
      if (hess) CHECK((r.hessian - ref.hessian).norm() <= 1e-10 * (1 + ref.hessian.norm()));
      CHECK(r.fiber_length_norm == Approx(ref.fiber_length_norm).epsilon(1e-12));
      CHECK(r.fiber_velocity_norm == Approx(ref.fiber_velocity_norm).epsilon(1e-12).margin(1e-14));
      CHECK(r.cos_pennation == Approx(ref.cos_pennation).epsilon(1e-12));
      CHECK(r.tendon_length_norm == Approx(ref.tendon_length_norm).epsilon(1e-12));
      CHECK(r.has_hessian == hess);
    }
  }
}

TEST_CASE("equilibria in batches (four lanes where the CPU has AVX2) equal one MTU at a time", "[derivative]") {
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> U(0, 1);
  const int n = 23;  // five groups of four and a remainder of three
  std::vector<muscle::MuscleParameters> params;
  std::vector<double> a(n), F(n), dF(n), L(n), V(n);
  for (int i = 0; i < n; ++i) {
    auto p = vastus();
    p.optimal_fiber_length *= 0.5 + U(rng);
    p.tendon_slack_length *= 0.5 + U(rng);
    p.pennation_at_optimal = i % 3 ? 0.4 * U(rng) : 0.0;
    p.max_contraction_velocity = 10 + 4 * U(rng);
    p.passive_zero_length = i % 4 == 1 ? 0.2 : 1.0;  // a lane of its own in some groups
    params.push_back(p);
    a[i] = 0.01 + 0.99 * U(rng);
    F[i] = -0.2 + 2.0 * U(rng);
    dF[i] = -50 + 100 * U(rng);
    L[i] = p.tendon_slack_length + p.optimal_fiber_length * (0.3 + 1.3 * U(rng));
    V[i] = -2.0 + 4.0 * U(rng);
  }
  F[6] = -0.3;  // outside the tendon curve: that group of four goes one at a time (NaNs like the reference)
  const auto set = muscle::make_equilibrium_set(params);
  for (bool hess : {false, true}) {
    std::vector<double> out(static_cast<size_t>(n) * muscle::kEquilibriumValues, 0.0);
    muscle::calc_equilibria(set, a.data(), F.data(), dF.data(), L.data(), V.data(), hess, out.data());
    for (int i = 0; i < n; ++i) {
      INFO("MTU " << i << " hessian " << hess);
      const auto r = muscle::calc_equilibrium(params[static_cast<size_t>(i)], a[i], F[i], dF[i], L[i], V[i], hess);
      const double* o = out.data() + static_cast<size_t>(i) * muscle::kEquilibriumValues;
      if (i == 6) {
        CHECK(std::isnan(o[muscle::kResidual]) == std::isnan(r.residual));
        continue;
      }
      CHECK(o[muscle::kResidual] == Approx(r.residual).epsilon(1e-12).margin(1e-12));
      for (int c = 0; c < 5; ++c)
        CHECK(o[muscle::kGradient + c] == Approx(r.jacobian(0, c)).epsilon(1e-11).margin(1e-11 * (1 + r.jacobian.norm())));
      if (hess)
        for (int c = 0, k = muscle::kHessianUpper; c < 5; ++c)
          for (int d = c; d < 5; ++d, ++k)
            CHECK(o[k] == Approx(r.hessian(c, d)).epsilon(1e-11).margin(1e-11 * (1 + r.hessian.norm())));
      CHECK(o[muscle::kFiberLengthNorm] == Approx(r.fiber_length_norm).epsilon(1e-13));
      CHECK(o[muscle::kFiberVelocityNorm] == Approx(r.fiber_velocity_norm).epsilon(1e-12).margin(1e-14));
      CHECK(o[muscle::kCosPennation] == Approx(r.cos_pennation).epsilon(1e-13));
      CHECK(o[muscle::kTendonLengthNorm] == Approx(r.tendon_length_norm).epsilon(1e-13));
    }
  }
  auto bad = params;
  bad[5].tendon_slack_length = 0;
  CHECK_THROWS_WITH(muscle::make_equilibrium_set(bad), Catch::Contains("tendon_slack_length = 0"));
  bad = params;
  bad[2].passive_zero_length = 1.5;
  CHECK_THROWS_WITH(muscle::make_equilibrium_set(bad), Catch::Contains("passive_zero_length = 1.5"));
}
