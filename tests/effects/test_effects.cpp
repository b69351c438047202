#include <catch2/catch.hpp>

#include "sprintsim/model/station_kinematics.hpp"

#include <random>

#include "sprintsim/core/error.hpp"
#include "sprintsim/effects/builtin.hpp"
#include "sprintsim/model/multibody.hpp"
#include "effects/effects_helpers.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
const model::Multibody& demo() {
  static const model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  return mb;
}
// The bundled model has no toes: a four-sphere rearfoot layout on calcn_r.
contact::FootLayout rearfoot_layout() {
  auto L = contact::default_foot_layout("r");
  L.spheres.erase(L.spheres.begin(), L.spheres.begin() + 2);
  return L;
}
}  // namespace

TEST_CASE("station kinematics partials agree with central differences", "[derivative]") {
  const auto& mb = demo();
  std::mt19937 rng(8);
  const auto s = test::random_state(mb.default_q(), rng, 0.4, 2, 0);
  const Eigen::Vector3d pB(0.1, -0.02, 0.03);
  const int body = mb.spec().find_body("calcn_r");
  const auto k = mb.calc_station_kinematics(s.q, s.v, body, pB);
  const auto pos = [&](const VectorXd& q) -> VectorXd { return mb.calc_station_kinematics(q, s.v, body, pB).p; };
  const auto vel_q = [&](const VectorXd& q) -> VectorXd { return mb.calc_station_kinematics(q, s.v, body, pB).v; };
  const auto w_q = [&](const VectorXd& q) -> VectorXd { return mb.calc_station_kinematics(q, s.v, body, pB).w; };
  const auto vel_v = [&](const VectorXd& v) -> VectorXd { return mb.calc_station_kinematics(s.q, v, body, pB).v; };
  const auto w_v = [&](const VectorXd& v) -> VectorXd { return mb.calc_station_kinematics(s.q, v, body, pB).w; };
  CHECK(test::relative_error(k.dp_dq, test::central_difference(pos, s.q)) < 1e-7);
  CHECK(test::relative_error(k.dv_dq, test::central_difference(vel_q, s.q)) < 1e-7);
  CHECK(test::relative_error(k.dw_dq, test::central_difference(w_q, s.q)) < 1e-7);
  CHECK(test::relative_error(k.dv_dv, test::central_difference(vel_v, s.v)) < 1e-7);
  CHECK(test::relative_error(k.dw_dv, test::central_difference(w_v, s.v)) < 1e-7);
  CHECK((k.v - mb.calc_station_velocity(s.q, s.v, body, pB)).norm() < 1e-12);
  CHECK((k.p - mb.calc_station_position(s.q, body, pB)).norm() < 1e-12);
}

TEST_CASE("several stations at once: the same kinematics and partials as one at a time, zero off their paths", "[derivative]") {
  const auto& mb = demo();
  std::mt19937 rng(9);
  const auto s = test::random_state(mb.default_q(), rng, 0.4, 2, 0);
  const std::vector<int> bodies = {mb.spec().find_body("calcn_r"), mb.spec().find_body("calcn_r"), mb.spec().find_body("pelvis"),
                                   mb.spec().find_body("torso")};
  const std::vector<Eigen::Vector3d> points = {{0.1, -0.02, 0.03}, {0.0, -0.01, -0.04}, {-0.05, 0.02, 0.0}, {0.0, 0.3, 0.0}};
  const auto all = model::calc_stations_kinematics(mb, s.q, s.v, bodies, points);
  REQUIRE(all.size() == 4);
  for (size_t i = 0; i < bodies.size(); ++i) {
    const auto one = mb.calc_station_kinematics(s.q, s.v, bodies[i], points[i]);
    const auto& k = all[i];  // (only the stations' paths visited) against the whole tree's pass:
    CHECK((k.p - mb.calc_station_position(s.q, bodies[i], points[i])).norm() < 1e-12);
    CHECK((k.v - mb.calc_station_velocity(s.q, s.v, bodies[i], points[i])).norm() < 1e-12);
    CHECK((k.p - one.p).norm() < 1e-12);
    CHECK((k.v - one.v).norm() < 1e-12);
    CHECK((k.w - one.w).norm() < 1e-12);
    CHECK((k.R_GB - one.R_GB).norm() < 1e-12);
    CHECK((k.dp_dq - one.dp_dq).norm() < 1e-12);
    CHECK((k.dv_dq - one.dv_dq).norm() < 1e-12);
    CHECK((k.dw_dq - one.dw_dq).norm() < 1e-12);
    CHECK((k.dv_dv - one.dv_dv).norm() < 1e-12);
    CHECK((k.dw_dv - one.dw_dv).norm() < 1e-12);
  }
  // The pelvis station depends on the pelvis's coordinates only; the right heel's on no left-leg one.
  const auto pelvis_path = model::path_coordinates(mb.spec(), bodies[2]);
  CHECK(pelvis_path.size() == 6);
  const int knee_l = mb.spec().find_coordinate("knee_angle_l");
  CHECK(all[0].dv_dq.col(knee_l).norm() == 0.0);
  CHECK(all[0].dp_dq.col(mb.spec().find_coordinate("knee_angle_r")).norm() > 0.0);
}

TEST_CASE("foot contact: forces and points through q, v and the parameters agree with differences", "[derivative]") {
  const auto& mb = demo();
  effects::FootContact fc(mb.spec(), rearfoot_layout());
  std::mt19937 rng(21);
  for (int trial = 0; trial < 4; ++trial) {
    const auto s = test::contact_state(mb, rng, fc);
    const auto out = fc.calc(mb, s.q, s.v);
    double total_up = 0;
    for (const auto& L : out.loads) total_up += L.force.y();
    CHECK(total_up > 0);  // the floor pushes up
    test::check_load_derivatives(fc, mb, s, 1e-5);
    // Parameters: sphere positions, stiffness, dissipation.
    const auto np = static_cast<Eigen::Index>(fc.parameters().size());
    VectorXd p0(np);
    for (Eigen::Index j = 0; j < np; ++j) p0[j] = fc.parameters()[j].value;
    for (size_t i = 0; i < out.loads.size(); ++i) {
      const auto fp = [&](const VectorXd& p) -> VectorXd {
        effects::FootContact g = fc;
        for (Eigen::Index j = 0; j < np; ++j) g.set_value(g.parameters()[j].name, p[j]);
        const auto o = g.calc(mb, s.q, s.v);
        VectorXd y(6);
        y << o.loads[i].force, o.loads[i].point;
        return y;
      };
      // Steps stay inside the bounds: relative on k, 6e-6 m on positions.
      Eigen::MatrixXd Afd(6, np);
      const VectorXd y0 = fp(p0);
      for (Eigen::Index j = 0; j < np; ++j) {
        const double h = j >= np - 2 ? 1e-6 * p0[j] : 6e-6;
        VectorXd pp = p0, pm = p0;
        pp[j] += h;
        pm[j] -= h;
        Afd.col(j) = (fp(pp) - fp(pm)) / (2 * h);
      }
      Eigen::MatrixXd A(6, np);
      A << out.loads[i].dforce_dp, out.loads[i].dpoint_dp;
      for (int row = 0; row < 6; ++row) {
        const double sc = std::max(A.row(row).cwiseAbs().maxCoeff(), 1e-3);
        CHECK((A.row(row) - Afd.row(row)).cwiseAbs().maxCoeff() < 1e-5 * sc);
      }
    }
  }
}

TEST_CASE("effects: a sphere on a missing body, unknown parameters and bounds are refused by name", "[unit]") {
  const auto& mb = demo();
  CHECK_THROWS_WITH(effects::FootContact(mb.spec(), contact::default_foot_layout("r")),
                    Catch::Contains("contact sphere 's1' is on body 'toes_r', which model") &&
                        Catch::Contains("does not have"));
  effects::FootContact fc(mb.spec(), rearfoot_layout());
  CHECK_THROWS_WITH(fc.set_value("stifness", 1e6), Catch::Contains("no parameter 'stifness' (did you mean 'stiffness'?)"));
  CHECK_THROWS_WITH(fc.set_value("s3_y", 0.02), Catch::Contains("'s3_y' = 0.02 m lies outside its bounds"));
  fc.set_calibrate("stiffness", true);
  CHECK(fc.parameter("stiffness").calibrate);
  fc.set_enabled(false);
  std::mt19937 rng(1);
  const auto s = test::contact_state(mb, rng, fc);
  const auto off = fc.calc(mb, s.q, s.v);
  CHECK(off.loads.empty());
  CHECK(off.tau.isZero());
  CHECK_THROWS_WITH(effects::MtpSpring(mb.spec()), Catch::Contains("coordinate 'mtp_angle_r'"));
}

TEST_CASE("drag effect: force at the pelvis COM station along -x; derivatives", "[derivative]") {
  const auto& mb = demo();
  effects::AerodynamicDrag::Options o;
  o.height = 1.79;
  o.mass = 72.2;
  effects::AerodynamicDrag drag(mb, o);
  std::mt19937 rng(2);
  auto s = test::random_state(mb.default_q(), rng, 0.2, 0.5, 0);
  s.v[mb.spec().find_coordinate("pelvis_tx")] = 10.0;
  const auto out = drag.calc(mb, s.q, s.v);
  REQUIRE(out.loads.size() == 1);
  CHECK(out.loads[0].force.x() < 0);
  CHECK(out.loads[0].force.tail<2>().isZero());
  test::check_load_derivatives(drag, mb, s, 1e-6);
  drag.set_value("wind_speed", mb.calc_station_velocity(s.q, s.v, mb.spec().find_body("pelvis"), drag.station()).x());
  CHECK(std::abs(drag.calc(mb, s.q, s.v).loads[0].force.x()) < 1e-12);
}

