#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <Eigen/Eigenvalues>


#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/problem/tracking_problem.hpp"
#include "sprintsim/tools/demo.hpp"
#include "sprintsim/tools/muscle_polynomials.hpp"
#include "sprintsim/tools/tracking.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {

struct Fixture {
  model::Multibody mb;
  muscle::MuscleSet muscles;
  problem::TrackedTrial trial;
  explicit Fixture(int intervals) : mb(test::two_muscle_demo_model()) {
    tools::PolynomialFitOptions fo;
    fo.samples = 300;
    fo.validation_samples = 50;
    muscles = tools::make_muscle_set(mb.spec(), tools::fit_muscle_polynomials(mb, fo).polynomials, 1.0);
    mkdir("tracking_fixture", 0755);
    const auto files = tools::make_demo_trial(mb, "tracking_fixture");
    trial = tools::make_tracked_trial(tools::make_trial(mb, files.truth_mot, files.grf_xml), intervals, "demo");
  }
  effects::FootContact contact(bool calibrate) const {
    auto layout = contact::default_foot_layout("r");
    layout.spheres.erase(layout.spheres.begin(), layout.spheres.begin() + 2);  // the demo foot has no toes
    effects::FootContact fc(mb.spec(), layout);
    if (calibrate)
      for (const auto& p : fc.parameters()) fc.set_calibrate(p.name, true);
    return fc;
  }
};
}  // namespace

TEST_CASE("muscle-driven tracking: the whole NLP's Jacobian and gradient equal central differences", "[derivative]") {
  Fixture f(2);
  effects::AerodynamicDrag::Options d;
  auto drag = std::make_shared<effects::AerodynamicDrag>(f.mb, d);
  drag->set_calibrate("drag_coefficient", true);
  auto spring = std::make_shared<effects::MtpSpring>(f.mb.spec(), std::vector<std::string>{"ankle_angle_l"}, 30.0);
  spring->set_calibrate("stiffness", true);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), {drag, spring}, {f.trial});
  REQUIRE(p.parameter_names().size() == 4 * 3 + 2 + 2);
  CHECK(p.reserve_coordinates().size() >= 2);
  // A point with real contact and activity: the initial guess with perturbed controls.
  VectorXd x = p.initial_guess();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += 1e-3 * U(rng) * std::max(1.0, std::abs(x[k]));
  for (int i = 0; i < 2; ++i)
    for (const char* g : {"s3_y", "s4_y", "s5_y", "s6_y"}) x[p.layout().variable("grf", "demo", i, g)] = 300 + 50 * i;
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  const auto r = nlp::check_derivatives(p, x, 1.0, lambda);
  INFO(r.worst);
  CHECK(r.gradient_error < 1e-6);
  CHECK(r.jacobian_error < 1e-6);
  CHECK(r.hessian_error < 1e-3);  // the Hessian is itself a forward difference of exact gradients (check-derivatives uses the same bound)
  CHECK(r.structure_violations == 0);
  // The same through the [−1, 1] scaling the solver sees.
  const auto s = nlp::ScaledNlp::from_bounds(p, p.row_scale());
  const auto rs = nlp::check_derivatives(s, s.to_outer(x), 1.0, lambda);
  INFO(rs.worst);
  CHECK(rs.gradient_error < 1e-6);
  CHECK(rs.jacobian_error < 1e-6);
  CHECK(rs.hessian_error < 1e-3);
  CHECK(rs.structure_violations == 0);
  CHECK(p.layout().variable_name(p.layout().variable("activation", "demo", 4, "ham_r")) == "activation[ham_r]@demo.node4");
}

namespace {
// The problem with its Jacobian values perturbed: the directional check must notice.
class WrongJacobian : public nlp::ScaledNlp {
public:
  using nlp::ScaledNlp::ScaledNlp;
  void jacobian_values(const Eigen::VectorXd& y, Eigen::VectorXd& v) const override {
    nlp::ScaledNlp::jacobian_values(y, v);
    Eigen::Index k = 0;
    v.cwiseAbs().maxCoeff(&k);
    v[k] *= 1.01;
  }
};
}  // namespace

TEST_CASE("directional derivative check: agrees on the tracking NLP and catches a wrong entry", "[derivative]") {
  Fixture f(2);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), {}, {f.trial});
  const auto s = nlp::ScaledNlp::from_bounds(p, p.row_scale());
  const VectorXd y = s.initial_guess();
  const VectorXd lambda = VectorXd::LinSpaced(p.num_constraints(), -1, 1);
  const auto r = nlp::check_derivatives_directional(s, y, 1.0, lambda, 2);
  CHECK(r.gradient_error < 1e-6);
  CHECK(r.jacobian_error < 1e-6);
  CHECK(r.hessian_error < 1e-3);
  const VectorXd center = s.to_inner(VectorXd::Zero(y.size()));
  WrongJacobian w(p, center, s.to_inner(VectorXd::Ones(y.size())) - center, p.row_scale());
  const auto rw = nlp::check_derivatives_directional(w, y, 1.0, lambda, 2);
  CHECK(rw.jacobian_error > 1e-5);
}

TEST_CASE("muscle-driven tracking: the Gauss-Newton Hessian is the objective's, positive semidefinite and free of multipliers", "[derivative]") {
  Fixture f(2);
  problem::TrackingOptions o;
  o.hessian = "gauss-newton";
  problem::TrackingProblem gn(f.mb, &f.muscles, f.contact(true), {}, {f.trial}, o);
  problem::TrackingProblem full(f.mb, &f.muscles, f.contact(true), {}, {f.trial});
  VectorXd x = gn.initial_guess();
  for (int i = 0; i < 2; ++i)
    for (const char* g : {"s3_y", "s4_y", "s5_y", "s6_y"}) x[gn.layout().variable("grf", "demo", i, g)] = 300 + 50 * i;
  const auto pattern = gn.hessian_pattern();
  REQUIRE(pattern.size() == full.hessian_pattern().size());
  auto dense = [&](const VectorXd& v) {
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(gn.num_variables(), gn.num_variables());
    for (size_t k = 0; k < pattern.size(); ++k) {
      const int i = pattern.rows[k], j = pattern.cols[k];
      H(i, j) += v[static_cast<Eigen::Index>(k)];
      if (i != j) H(j, i) += v[static_cast<Eigen::Index>(k)];
    }
    return H;
  };
  const VectorXd lambda = VectorXd::LinSpaced(gn.num_constraints(), -5, 5);
  VectorXd h1, h0, hf;
  gn.hessian_values(x, 1.0, lambda, h1);
  gn.hessian_values(x, 1.0, VectorXd::Zero(gn.num_constraints()), h0);
  CHECK((h1 - h0).cwiseAbs().maxCoeff() == 0.0);  // no constraint curvature
  const Eigen::MatrixXd H = dense(h1);
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues().minCoeff();
  CHECK(lmin > -1e-9 * H.cwiseAbs().maxCoeff());
  // The differenced Hessian with the constraint multipliers set to zero is the objective's
  // exact Hessian; Gauss–Newton leaves out only the residual-weighted second derivatives of the
  // tracked GRF and moments, so the two agree on every entry the objective's squares give.
  full.hessian_values(x, 1.0, VectorXd::Zero(full.num_constraints()), hf);
  const Eigen::MatrixXd Hf = dense(hf);
  CHECK((Hf - H).norm() < 0.5 * Hf.norm());
  CHECK(H.diagonal().maxCoeff() > 0);
  // σ scales it.
  VectorXd h2;
  gn.hessian_values(x, 2.0, lambda, h2);
  CHECK((h2 - 2 * h1).cwiseAbs().maxCoeff() < 1e-12 * h1.cwiseAbs().maxCoeff());
}
