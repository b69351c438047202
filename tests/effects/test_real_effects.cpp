// Effects on the real 37-DOF model (../shared/data).
#include <catch2/catch.hpp>

#include <random>

#include "effects/effects_helpers.hpp"
#include "sprintsim/effects/builtin.hpp"
#include "sprintsim/model/multibody.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

TEST_CASE("foot contact on the full model: six spheres, derivatives, plane constraint", "[models]") {
  model::Multibody mb(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED_Osim40.osim")));
  effects::FootContact fc(mb.spec(), contact::default_foot_layout("r"));
  CHECK(fc.parameters().size() == 20);
  std::mt19937 rng(5);
  const auto s = test::contact_state(mb, rng, fc);
  test::check_load_derivatives(fc, mb, s, 1e-5);
  VectorXd r;
  Eigen::MatrixXd J;
  fc.calc_plane_constraint(mb, r, J);
  REQUIRE(r.size() == 5);
  const auto fp = [&](const VectorXd& p) -> VectorXd {
    effects::FootContact g = fc;
    for (Eigen::Index j = 0; j < p.size(); ++j) g.set_value(g.parameters()[j].name, p[j]);
    VectorXd rr;
    Eigen::MatrixXd JJ;
    g.calc_plane_constraint(mb, rr, JJ);
    return rr;
  };
  VectorXd p0(20);
  for (int j = 0; j < 20; ++j) p0[j] = fc.parameters()[j].value;
  Eigen::MatrixXd Jfd(5, 20);
  for (int j = 0; j < 20; ++j) {
    const double h = j >= 18 ? 1e-3 * p0[j] : 1e-6;
    VectorXd pp = p0, pm = p0;
    pp[j] += h;
    pm[j] -= h;
    Jfd.col(j) = (fp(pp) - fp(pm)) / (2 * h);
  }
  CHECK((J - Jfd).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("MTP spring: generalized force and derivatives", "[derivative]") {
  model::Multibody mb(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED_Osim40.osim")));
  effects::MtpSpring spring(mb.spec());
  CHECK(spring.parameter("stiffness").value == 65.0);
  VectorXd q = mb.default_q();
  const int r = mb.spec().find_coordinate("mtp_angle_r");
  q[r] = 0.4;
  const auto out = spring.calc(mb, q, VectorXd::Zero(mb.nq()));
  CHECK(out.tau[r] == Approx(-26.0));
  const auto f = [&](const VectorXd& x) -> VectorXd { return spring.calc(mb, x, VectorXd::Zero(mb.nq())).tau; };
  CHECK(test::relative_error(out.dtau_dq, test::central_difference(f, q)) < 1e-8);
  CHECK(out.dtau_dp(r, 0) == Approx(-0.4));
}
