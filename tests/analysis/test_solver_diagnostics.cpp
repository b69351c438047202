#include <catch2/catch.hpp>

#include <fstream>
#include <random>

#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/analysis/solver_diagnostics.hpp"
#include "support/tracking_fixture.hpp"

using namespace sprintsim;
using Eigen::VectorXd;
using Fixture = test::TrackingFixture;

TEST_CASE("active bounds: the variables on a bound, by series and side with their nodes; interior and fixed ones left out", "[tracking]") {
  Fixture f(2);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(true), f.calibrated_effects(), {f.trial});
  const auto s = nlp::ScaledNlp::from_bounds(p, p.row_scale());
  Eigen::VectorXd xl, xu, gl, gu;
  s.bounds(xl, xu, gl, gu);
  VectorXd y = 0.5 * (xl + xu);  // every variable inside its bounds
  for (Eigen::Index k = 0; k < y.size(); ++k)
    if (!(xu[k] > xl[k])) y[k] = xl[k];
  CHECK(analysis::active_bounds(p, s, y).empty());
  const auto& lay = p.layout();
  const int k1 = lay.variable("q", "demo", 1, "knee_angle_r"), k4 = lay.variable("q", "demo", 4, "knee_angle_r");
  const int kv = lay.variable("v", "demo", 2, "hip_flexion_l");
  y[k1] = xu[k1];
  y[k4] = xu[k4] - 0.4e-4 * (xu[k4] - xl[k4]);  // within 1e-4 of the half-range: on it
  y[kv] = xl[kv] + 0.3e-3 * (xu[kv] - xl[kv]);  // 6e-4 of the half-range: not on it
  auto on = analysis::active_bounds(p, s, y);
  REQUIRE(on.size() == 1);
  CHECK(on[0].series == "q[knee_angle_r]@demo");
  CHECK(on[0].upper);
  CHECK(on[0].nodes == std::vector<int>{1, 4});
  y[kv] = xl[kv];
  on = analysis::active_bounds(p, s, y);
  REQUIRE(on.size() == 2);
  CHECK(on[1].series == "v[hip_flexion_l]@demo");
  CHECK_FALSE(on[1].upper);
  CHECK(on[1].nodes == std::vector<int>{2});
  CHECK(analysis::active_bounds(p, s, y, 1e-3).size() == 2);
}

