#include <catch2/catch.hpp>

#include <random>

#include "sprintsim/model/muscle_paths.hpp"
#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
model::ModelSpec two_muscle_model() { return test::two_muscle_demo_model(); }
}  // namespace

TEST_CASE("muscle set: moments, residuals and their derivatives agree with differences", "[derivative]") {
  const auto spec = two_muscle_model();
  model::Multibody mb(spec);
  preprocess::PolynomialFitOptions o;
  o.samples = 600;
  o.validation_samples = 200;
  const auto fit = preprocess::fit_muscle_polynomials(mb, o);
  for (const auto& p : fit.polynomials) {
    INFO(p.muscle);
    CHECK(p.validation_length_rms < 1e-3);
    CHECK(p.validation_moment_arm_rms < 1e-3);
  }
  const auto set = preprocess::make_muscle_set(spec, fit.polynomials, 1.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.1, 0.9);
  for (int k = 0; k < 5; ++k) {
    auto s = test::random_state(mb.default_q(), rng, 0.4, 2.0, 0);
    VectorXd a(2), F(2), dF(2);
    a << U(rng), U(rng);
    F << U(rng), U(rng);
    dF << 3 * U(rng), -3 * U(rng);
    const auto e = muscle::evaluate_muscles(set, s.q, s.v, a, F, dF);
    // Moments agree with the exact geometry's moment arms to the fit accuracy.
    const auto g = model::calc_muscle_paths(mb, s.q, s.v);
    CHECK((e.moment_arms - g.moment_arms).cwiseAbs().maxCoeff() < 5e-3);
    const auto res_q = [&](const VectorXd& q) -> VectorXd { return muscle::evaluate_muscles(set, q, s.v, a, F, dF).residual; };
    const auto res_v = [&](const VectorXd& v) -> VectorXd { return muscle::evaluate_muscles(set, s.q, v, a, F, dF).residual; };
    const auto tau_q = [&](const VectorXd& q) -> VectorXd { return muscle::evaluate_muscles(set, q, s.v, a, F, dF).tau; };
    const auto tau_F = [&](const VectorXd& f) -> VectorXd { return muscle::evaluate_muscles(set, s.q, s.v, a, f, dF).tau; };
    const auto res_a = [&](const VectorXd& x) -> VectorXd { return muscle::evaluate_muscles(set, s.q, s.v, x, F, dF).residual; };
    CHECK(test::relative_error(e.dres_dq, test::central_difference(res_q, s.q)) < 1e-6);
    CHECK(test::relative_error(e.dres_dv, test::central_difference(res_v, s.v)) < 1e-6);
    CHECK(test::relative_error(e.dtau_dq, test::central_difference(tau_q, s.q)) < 1e-6);
    CHECK(test::relative_error(e.dtau_dF, test::central_difference(tau_F, F)) < 1e-6);
    CHECK(test::relative_error(Eigen::MatrixXd(e.dres_da.asDiagonal()), test::central_difference(res_a, a)) < 1e-6);
  }
  // Isometric capacity: the vastus extends the knee (positive knee moment), the hamstring flexes it.
  VectorXd q = VectorXd::Zero(mb.nq());
  q[spec.find_coordinate("knee_angle_r")] = -1.0;
  const auto cap = muscle::calc_moment_capacity(set, q);
  const int knee = spec.find_coordinate("knee_angle_r");
  CHECK(cap(knee, 0) > 50);
  CHECK(cap(knee, 1) < -10);
}
