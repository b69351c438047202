#pragma once
// Shared by the effect tests: a contact pose and the load derivative check.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "sprintsim/effects/builtin.hpp"
#include "support/support.hpp"

namespace sprintsim::test {

using Eigen::VectorXd;

/// A pose with the right foot a few millimetres into the floor, moving.
inline RandomState contact_state(const model::Multibody& mb, std::mt19937& rng, const effects::FootContact& fc) {
  auto s = random_state(mb.default_q(), rng, 0.1, 1.0, 1.0);
  const int ty = mb.spec().find_coordinate("pelvis_ty");
  const auto L = fc.layout();
  const int foot = mb.spec().find_body(L.spheres[0].body);
  double lowest = 1e9;
  for (const auto& sp : L.spheres) lowest = std::min(lowest, mb.calc_station_position(s.q, foot, sp.location).y());
  s.q[ty] -= lowest - (L.params.radius - 0.004);  // deepest sphere 4 mm in
  return s;
}
inline void check_load_derivatives(const effects::Effect& e, const model::Multibody& mb, const RandomState& s, double tol) {
  const auto out = e.calc(mb, s.q, s.v);
  REQUIRE(!out.loads.empty());
  for (size_t i = 0; i < out.loads.size(); ++i) {
    INFO("load " << out.loads[i].name);
    const auto fq = [&](const VectorXd& q) -> VectorXd {
      const auto o = e.calc(mb, q, s.v);
      VectorXd y(6);
      y << o.loads[i].force, o.loads[i].point;
      return y;
    };
    const auto fv = [&](const VectorXd& v) -> VectorXd {
      const auto o = e.calc(mb, s.q, v);
      VectorXd y(6);
      y << o.loads[i].force, o.loads[i].point;
      return y;
    };
    Eigen::MatrixXd Aq(6, mb.nq()), Av(6, mb.nq());
    Aq << out.loads[i].dforce_dq, out.loads[i].dpoint_dq;
    Av << out.loads[i].dforce_dv, out.loads[i].dpoint_dv;
    CHECK(relative_error(Aq, central_difference(fq, s.q)) < tol);
    CHECK(relative_error(Av, central_difference(fv, s.v)) < tol);
  }
}

}  // namespace sprintsim::test
