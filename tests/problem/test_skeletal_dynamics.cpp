#include <catch2/catch.hpp>

#include <random>

#include "effects/effects_helpers.hpp"
#include "sprintsim/problem/skeletal_dynamics.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

TEST_CASE("skeletal path constraint: residual partials agree with central differences", "[derivative]") {
  const auto spec = test::two_muscle_demo_model();
  model::Multibody mb(spec);
  preprocess::PolynomialFitOptions fo;
  fo.samples = 400;
  fo.validation_samples = 100;
  const auto set = preprocess::make_muscle_set(spec, preprocess::fit_muscle_polynomials(mb, fo).polynomials, 1.0);
  auto layout = contact::default_foot_layout("r");
  layout.spheres.erase(layout.spheres.begin(), layout.spheres.begin() + 2);  // no toes in this model
  effects::FootContact fc(spec, layout);
  problem::SkeletalModel sm;
  sm.model = &mb;
  sm.muscles = &set;
  sm.contact = &fc;
  for (const char* c : {"hip_flexion_r", "knee_angle_r", "ankle_angle_r", "lumbar_extension"})
    sm.actuated.push_back(spec.find_coordinate(c));
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> U(-1, 1);
  const auto s = test::contact_state(mb, rng, fc);
  problem::NodeVariables x;
  x.q = s.q;
  x.v = s.v;
  x.a = VectorXd::Zero(mb.nq());
  for (int i = 0; i < mb.nq(); ++i) x.a[i] = 10 * U(rng);
  x.F = VectorXd::Constant(2, 0.4);
  x.u_grf = VectorXd(12);
  for (int i = 0; i < 12; ++i) x.u_grf[i] = 200 * U(rng) + (i % 3 == 1 ? 400 : 0);
  x.actuators = VectorXd(4);
  for (int i = 0; i < 4; ++i) x.actuators[i] = 5 * U(rng);
  const auto r = problem::calc_skeletal_residual(sm, x);
  auto value_with = [&](auto set_field) {
    return [&, set_field](const VectorXd& y) -> VectorXd {
      problem::NodeVariables z = x;
      set_field(z, y);
      return problem::calc_skeletal_residual(sm, z).value;
    };
  };
  CHECK(test::relative_error(r.d_q, test::central_difference(value_with([](auto& z, const VectorXd& y) { z.q = y; }), x.q)) < 1e-6);
  CHECK(test::relative_error(r.d_v, test::central_difference(value_with([](auto& z, const VectorXd& y) { z.v = y; }), x.v)) < 1e-6);
  CHECK(test::relative_error(r.d_a, test::central_difference(value_with([](auto& z, const VectorXd& y) { z.a = y; }), x.a)) < 1e-6);
  CHECK(test::relative_error(r.d_F, test::central_difference(value_with([](auto& z, const VectorXd& y) { z.F = y; }), x.F)) < 1e-6);
  CHECK(test::relative_error(r.d_ugrf, test::central_difference(value_with([](auto& z, const VectorXd& y) { z.u_grf = y; }), x.u_grf)) < 1e-6);
  CHECK(test::relative_error(r.d_actuators,
                             test::central_difference(value_with([](auto& z, const VectorXd& y) { z.actuators = y; }), x.actuators)) < 1e-6);
  // Contact parameters move the points where u_GRF act.
  VectorXd p0(static_cast<Eigen::Index>(fc.parameters().size()));
  for (Eigen::Index j = 0; j < p0.size(); ++j) p0[j] = fc.parameters()[j].value;
  Eigen::MatrixXd Pfd(mb.nq(), p0.size());
  for (Eigen::Index j = 0; j < p0.size(); ++j) {
    const double h = j >= p0.size() - 2 ? 1e-6 * p0[j] : 1e-6;
    auto eval = [&](double dp) {
      effects::FootContact g = fc;
      g.set_value(g.parameters()[j].name, p0[j] + dp);
      problem::SkeletalModel sm2 = sm;
      sm2.contact = &g;
      return problem::calc_skeletal_residual(sm2, x).value;
    };
    Pfd.col(j) = (eval(h) - eval(-h)) / (2 * h);
  }
  CHECK((r.d_contact_parameters - Pfd).cwiseAbs().maxCoeff() < 1e-6 * std::max(1.0, Pfd.cwiseAbs().maxCoeff()));
  // With zero GRF, zero actuators and no muscle force, the residual is the plain inverse dynamics.
  problem::NodeVariables zero = x;
  zero.u_grf.setZero();
  zero.actuators.setZero();
  zero.F.setZero();
  const VectorXd plain = mb.calc_inverse_dynamics(x.q, x.v, x.a);
  const auto set_zero_force = problem::calc_skeletal_residual(sm, zero);
  const VectorXd muscle_tau = muscle::evaluate_muscles(set, x.q, x.v, VectorXd::Constant(2, 0.5), zero.F, VectorXd::Zero(2)).tau;
  CHECK((set_zero_force.value - (plain - muscle_tau)).cwiseAbs().maxCoeff() < 1e-9);
}
