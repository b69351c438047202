#include <catch2/catch.hpp>
#include <cmath>

#include "sprintsim/problem/contact_prefit.hpp"
#include "support/support.hpp"
#include "support/tracking_fixture.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
/// The trial's GRF replaced by the contact model's own force and moment at the data's kinematics.
problem::TrackedTrial synthetic_grf(const model::Multibody& mb, const effects::FootContact& c, problem::TrackedTrial tr) {
  for (Eigen::Index k = 0; k < tr.time.size(); ++k) {
    const auto out = c.calc(mb, tr.q.row(k).transpose(), tr.v.row(k).transpose());
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
    for (const auto& L : out.loads) {
      F += L.force;
      M += (L.point - tr.moment_point).cross(L.force);
    }
    tr.grf_force.row(k) = F.transpose();
    tr.grf_moment.row(k) = M.transpose();
  }
  return tr;
}
}  // namespace

TEST_CASE("contact pre-fit: residual Jacobian equals central differences", "[derivative]") {
  const test::TrackingFixture f(2);
  auto contact = f.contact(true);
  const int ns = static_cast<int>(contact.layout().spheres.size());
  // At the layout's values, and with the spheres 5 mm lower and a stiffer, less damped foot
  // (more of them in contact, deeper).
  const double lower = GENERATE(0.0, 0.005);
  if (lower > 0) {
    for (int s = 0; s < ns; ++s) contact.assign(3 * s + 1, contact.parameters()[static_cast<size_t>(3 * s + 1)].value - lower);
    contact.assign(3 * ns, 2e6);
    contact.assign(3 * ns + 1, 0.1);
  }
  const problem::ContactPrefitOptions o;
  VectorXd r;
  Eigen::MatrixXd J;
  problem::contact_prefit_residuals(f.mb, contact, {f.trial}, o, r, &J);
  REQUIRE(r.size() > 6);
  REQUIRE(J.cols() == static_cast<Eigen::Index>(contact.parameters().size()));
  VectorXd p0(J.cols());
  for (Eigen::Index j = 0; j < p0.size(); ++j) p0[j] = contact.parameters()[static_cast<size_t>(j)].value;
  const auto res = [&](const VectorXd& p) -> VectorXd {
    for (Eigen::Index j = 0; j < p.size(); ++j) contact.assign(static_cast<int>(j), p[j]);
    VectorXd out;
    problem::contact_prefit_residuals(f.mb, contact, {f.trial}, o, out, nullptr);
    for (Eigen::Index j = 0; j < p0.size(); ++j) contact.assign(static_cast<int>(j), p0[j]);
    return out;
  };
  CHECK(test::relative_error(J, test::central_difference(res, p0)) < 1e-6);
}

TEST_CASE("contact pre-fit: within the bounds on the demo plate; removes most of the difference from a force the model made", "[unit]") {
  const test::TrackingFixture f(2);
  // On the demo trial's own plate (a toy: its foot reaches the floor only late in the plate's
  // stance, so no contact model fits it): the fit never raises the cost and keeps the bounds.
  auto contact = f.contact(true);
  const auto fit = problem::prefit_contact(f.mb, contact, {f.trial});
  REQUIRE(fit.fitted());
  INFO(problem::describe(fit));
  CHECK(fit.samples > 10);
  CHECK(fit.cost_after < fit.cost_before);
  // Its vertical force hardly improves (a toy plate), so the fit is not kept: the start stays.
  CHECK_FALSE(fit.kept);
  for (size_t j = 0; j < fit.names.size(); ++j)
    for (const auto& P : contact.parameters())
      if (P.name == fit.names[j]) CHECK(P.value == fit.before[static_cast<Eigen::Index>(j)]);
  // The prior (position_prior, 10 mm) keeps the spheres within centimetres of the layout.
  for (size_t j = 0; j < fit.names.size(); ++j)
    if (fit.names[j] != "stiffness" && fit.names[j] != "dissipation")
      CHECK(std::abs(fit.after[static_cast<Eigen::Index>(j)] - fit.before[static_cast<Eigen::Index>(j)]) < 0.03);
  for (size_t j = 0; j < contact.parameters().size(); ++j) {
    const auto& P = contact.parameters()[j];
    CHECK(P.value >= P.lower);
    CHECK(P.value <= P.upper);
  }
  // GRF made by the layout's own model, then its stiffness, dissipation and the common height of
  // its spheres moved away (what the pre-fit is for): the fit finds a model making that force again.
  auto layout = f.contact(true);
  const auto truth = synthetic_grf(f.mb, layout, f.trial);
  VectorXd p_true(static_cast<Eigen::Index>(layout.parameters().size()));
  for (Eigen::Index j = 0; j < p_true.size(); ++j) p_true[j] = layout.parameters()[static_cast<size_t>(j)].value;
  const int ns = static_cast<int>(layout.layout().spheres.size());
  layout.assign(3 * ns, std::min(2.0 * p_true[3 * ns], layout.parameters()[static_cast<size_t>(3 * ns)].upper));
  layout.assign(3 * ns + 1, 0.5 * p_true[3 * ns + 1] + 0.05);
  for (int s = 0; s < ns; ++s) layout.assign(3 * s + 1, p_true[3 * s + 1] + 0.002);
  problem::ContactPrefitOptions unregularised;  // the prior holds the heights at their start, not the truth
  unregularised.position_prior = 0;
  const auto refit = problem::prefit_contact(f.mb, layout, {truth}, unregularised);
  INFO(problem::describe(refit));
  // Stiffness and heights trade off (a stiffer foot a little higher makes nearly the same force):
  // LM converges slowly along that valley, and within its 100 iterations removes most of the
  // vertical difference (15 % of the range before). The check is on the force, not the values.
  CHECK(refit.force_rmsd_after.y() < 0.25 * refit.force_rmsd_before.y());
  CHECK(refit.vertical_percent_after < 5.0);
  CHECK(refit.cost_after < refit.cost_before);
  CHECK(refit.kept);
  for (size_t j = 0; j < refit.names.size(); ++j)
    for (const auto& P : layout.parameters())
      if (P.name == refit.names[j]) CHECK(P.value == refit.after[static_cast<Eigen::Index>(j)]);
}
