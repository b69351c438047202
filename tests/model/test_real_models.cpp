// Regression tests on the real models in ../shared/data.
#include <catch2/catch.hpp>

#include <random>

#include "sprintsim/model/model.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/model/simbody_system.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

TEST_CASE("the three 37-coordinate models import; JA1 weighs 75.93 kg", "[models]") {
  for (const char* f : {"hamner2010_model/FullBodyModel_Hamner2010_v2_0.osim", "dorn2012_sprint/model/JA1_SCALED.osim",
                        "dorn2012_sprint/model/JA1_SCALED_Osim40.osim"}) {
    INFO(f);
    const auto spec = model::read_osim(test::data_path(f));
    CHECK(spec.coordinates.size() == 37);
  }
  const auto old_ = model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED.osim"));
  CHECK(old_.document_version == 20001);
  CHECK(old_.total_mass() == Approx(75.93).margin(0.005));
  CHECK(old_.muscles.size() == 92);
  int conditional = 0, moving = 0;
  for (const auto& m : old_.muscles)
    for (const auto& p : m.path) {
      conditional += p.type == model::PathPoint::Type::Conditional;
      moving += p.type == model::PathPoint::Type::Moving;
    }
  CHECK(conditional == 42);
  CHECK(moving == 8);
  const auto hamner = model::read_osim(test::data_path("hamner2010_model/FullBodyModel_Hamner2010_v2_0.osim"));
  CHECK(hamner.muscles.size() == 92);
}

TEST_CASE("both JA1 files give the same body positions at the same q", "[models]") {
  model::Multibody a(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED.osim")));
  model::Multibody b(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED_Osim40.osim")));
  REQUIRE(a.spec().coordinate_names() == b.spec().coordinate_names());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < 20; ++k) {
    VectorXd q = a.default_q();
    for (int i = 0; i < q.size(); ++i) q[i] += 0.6 * U(rng);
    const auto P = a.calc_body_poses(q), Q = b.calc_body_poses(q);
    for (size_t i = 0; i < P.size(); ++i) CHECK((P[i].p - Q[i].p).norm() < 1e-12);
  }
}

TEST_CASE("the coupled knee comes out right", "[models]") {
  const auto spec = model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED_Osim40.osim"));
  model::Multibody mb(spec);
  const int knee = spec.find_coordinate("knee_angle_r");
  const int femur = spec.find_body("femur_r"), tibia = spec.find_body("tibia_r");
  VectorXd q = VectorXd::Zero(mb.nq());
  const auto at = [&](double angle) {
    q[knee] = angle;
    const auto P = mb.calc_body_poses(q);
    return Eigen::Vector3d(P[femur].R.transpose() * (P[tibia].p - P[femur].p));
  };
  // Tibia origin in the femur frame = the scaled SimmSpline values (scale 1.0688 in x, y).
  const auto& j = spec.joints[spec.bodies[tibia].joint];
  for (double ang : {-2.0, -1.0, -0.3, 0.0}) {
    const Eigen::Vector3d r = at(ang);
    CHECK(r.x() == Approx(j.axes[3].function.value(ang)).margin(1e-12));
    CHECK(r.y() == Approx(j.axes[4].function.value(ang)).margin(1e-12));
  }
  CHECK(std::abs(at(-2.0).y() - at(0.0).y()) > 0.01);  // the knee translates as it flexes
}

TEST_CASE("full 37-DOF model: our kinematics and ID equal Simbody's", "[models]") {
  for (const char* f : {"dorn2012_sprint/model/JA1_SCALED.osim", "hamner2010_model/FullBodyModel_Hamner2010_v2_0.osim"}) {
    const auto spec = model::read_osim(test::data_path(f));
    model::Multibody mb(spec);
    model::SimbodySystem sb(spec);
    std::mt19937 rng(9);
    for (int k = 0; k < 10; ++k) {
      const auto [q, v, a] = test::random_state(mb.default_q(), rng, 0.5, 5, 50);
      const std::vector<model::ExternalLoad> L{{spec.find_body("calcn_r"), {0.2, 0.0, 0.1}, {400, 2200, 30}, {0, 3, 0}}};
      CHECK(test::relative_error(mb.calc_inverse_dynamics(q, v, a, L), sb.calc_inverse_dynamics(q, v, a, L)) < 1e-10);
      CHECK(test::relative_error(mb.calc_mass_matrix(q), sb.calc_mass_matrix(q)) < 1e-10);
    }
  }
}

TEST_CASE("full 37-DOF model: ID partials equal central differences of Simbody's ID", "[derivative]") {
  const auto spec = model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED.osim"));
  model::Multibody mb(spec);
  model::SimbodySystem sb(spec);
  std::mt19937 rng(42);
  for (int k = 0; k < 3; ++k) {
    const auto [q, v, a] = test::random_state(mb.default_q(), rng, 0.5, 5, 50);
    std::vector<model::ExternalLoad> L{{spec.find_body("calcn_r"), {0.3, 0.0, 0.1}, {300, 2000, -40}, {0, 4, 0}},
                                       {spec.find_body("toes_l"), {0.9, 0.0, -0.1}, {-100, 800, 10}, {0, -2, 0}}};
    const auto d = mb.calc_inverse_dynamics_derivatives(q, v, a, L);
    const auto fq = [&](const VectorXd& x) -> VectorXd { return sb.calc_inverse_dynamics(x, v, a, L); };
    const auto fv = [&](const VectorXd& x) -> VectorXd { return sb.calc_inverse_dynamics(q, x, a, L); };
    const auto fa = [&](const VectorXd& x) -> VectorXd { return sb.calc_inverse_dynamics(q, v, x, L); };
    const auto fl = [&](const VectorXd& x) -> VectorXd {
      auto LL = L;
      for (int i = 0; i < 2; ++i) {
        LL[i].force_G = x.segment<3>(6 * i);
        LL[i].moment_G = x.segment<3>(6 * i + 3);
      }
      return sb.calc_inverse_dynamics(q, v, a, LL);
    };
    VectorXd x0(12);
    x0 << L[0].force_G, L[0].moment_G, L[1].force_G, L[1].moment_G;
    CHECK(test::relative_error(d.dtau_dq, test::central_difference(fq, q)) < 1e-6);
    CHECK(test::relative_error(d.dtau_dv, test::central_difference(fv, v)) < 1e-6);
    CHECK(test::relative_error(d.dtau_da, test::central_difference(fa, a)) < 1e-6);
    CHECK(test::relative_error(d.dtau_dloads, test::central_difference(fl, x0)) < 1e-6);
  }
}

TEST_CASE("a model with wrap objects imports with a warning naming each wrap", "[models]") {
  const auto spec = model::read_osim(test::data_path("rajagopal2016_run/Rajagopal2016.osim"));
  bool named = false;
  for (const auto& w : spec.warnings) named |= w.find("wrap object") != std::string::npos;
  CHECK(named);
}
