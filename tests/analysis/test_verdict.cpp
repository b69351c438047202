#include <catch2/catch.hpp>

#include <cmath>

#include "sprintsim/analysis/verdict.hpp"
#include "sprintsim/model/coordinate_groups.hpp"
#include "support/tracking_fixture.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
const analysis::VerdictCheck* find_check(const analysis::TrialVerdict& v, const std::string& name) {
  for (const auto& c : v.checks)
    if (c.name == name) return &c;
  return nullptr;
}
}  // namespace

TEST_CASE("simulated events: the vertical GRF's threshold crossings, linear between mesh points", "[unit]") {
  problem::TrialSolution s;
  s.time = VectorXd::LinSpaced(6, 0.0, 0.05);  // every 10 ms
  s.grf_force.setZero(6, 3);
  s.grf_force.col(1) << 0, 10, 30, 800, 15, 0;  // up through 20 N between 10 and 20 ms, down between 30 and 40 ms
  const auto [on, off] = analysis::simulated_events(s, 20.0);
  CHECK(on == Approx(0.015));
  CHECK(off == Approx(0.03 + 0.01 * (780.0 / 785.0)));
  s.grf_force.col(1).setZero();
  const auto [never_on, never_off] = analysis::simulated_events(s, 20.0);
  CHECK(std::isnan(never_on));
  CHECK(std::isnan(never_off));
}

TEST_CASE("the verdict names a wrong result: no GRF at all in a stance fails the vertical GRF and both events", "[unit]") {
  test::TrackingFixture f(4);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), {}, {f.trial});
  // The paper's start: u_GRF = 0, so the simulated foot never touches the measured stance.
  const VectorXd x = p.initial_guess();
  const auto s = p.solution(x, 0);
  const auto R = analysis::calc_trial_rmsd(s, f.mb.spec(), model::find_coordinate_groups(f.mb), p.body_weight());
  const auto v = analysis::judge_trial(p, x, 0, s, R, 0.005, f.muscles.names);
  CHECK_FALSE(v.passed());
  const auto* grf = find_check(v, "vertical_grf");
  REQUIRE(grf != nullptr);
  CHECK_FALSE(grf->passed);
  CHECK(grf->value > 50);
  for (const char* e : {"touchdown", "takeoff"}) {
    const auto* c = find_check(v, e);
    if (c) CHECK_FALSE(c->passed);  // an event outside the window is not checked
  }
  CHECK(v.text().find("does not track the data: vertical GRF") == 0);
  // The data's own kinematics: the angles check passes at the start point.
  const auto* angles = find_check(v, "lower_limb_angles");
  REQUIRE(angles != nullptr);
  CHECK(angles->passed);
  // A contact parameter put on its bound is named.
  VectorXd xb = x;
  VectorXd xl, xu, gl, gu;
  p.bounds(xl, xu, gl, gu);
  const int j = p.layout().variable("parameters", "", 0, "foot_contact.dissipation");
  xb[j] = xu[j];
  const auto vb = analysis::judge_trial(p, xb, 0, p.solution(xb, 0), R, 0.005, f.muscles.names);
  const auto* bound = find_check(vb, "contact_bounds");
  REQUIRE(bound != nullptr);
  CHECK_FALSE(bound->passed);
  CHECK(bound->detail.find("foot_contact.dissipation at its upper bound") != std::string::npos);
  CHECK(find_check(v, "contact_bounds")->passed);
}
