#include <catch2/catch.hpp>

#include <cmath>

#include "sprintsim/core/error.hpp"
#include "sprintsim/transcription/layout.hpp"
#include "sprintsim/transcription/radau.hpp"

using namespace sprintsim;

TEST_CASE("flipped Radau of degree 3: the textbook nodes and weights", "[unit]") {
  const auto c = transcription::make_flipped_radau(3);
  REQUIRE(c.tau.size() == 4);
  CHECK(c.tau[0] == 0.0);
  CHECK(c.tau[1] == Approx((4 - std::sqrt(6.0)) / 10).epsilon(1e-14));
  CHECK(c.tau[2] == Approx((4 + std::sqrt(6.0)) / 10).epsilon(1e-14));
  CHECK(c.tau[3] == 1.0);
  CHECK(c.weights[0] == Approx((16 - std::sqrt(6.0)) / 36).epsilon(1e-13));
  CHECK(c.weights[1] == Approx((16 + std::sqrt(6.0)) / 36).epsilon(1e-13));
  CHECK(c.weights[2] == Approx(1.0 / 9).epsilon(1e-13));
}

TEST_CASE("Radau differentiation is exact to degree d and quadrature to degree 2d - 2", "[unit]") {
  for (int d = 1; d <= 6; ++d) {
    const auto c = transcription::make_flipped_radau(d);
    INFO("degree " << d);
    CHECK(c.weights.sum() == Approx(1.0).epsilon(1e-13));
    for (int k = 0; k <= d; ++k) {
      Eigen::VectorXd x(d + 1);
      for (int j = 0; j <= d; ++j) x[j] = std::pow(c.tau[j], k);
      const Eigen::VectorXd dx = c.D * x;
      for (int i = 0; i < d; ++i) CHECK(dx[i] == Approx(k == 0 ? 0.0 : k * std::pow(c.tau[i + 1], k - 1)).margin(1e-10));
    }
    for (int k = 0; k <= 2 * d - 2; ++k) {
      double q = 0;
      for (int j = 0; j < d; ++j) q += c.weights[j] * std::pow(c.tau[j + 1], k);
      CHECK(q == Approx(1.0 / (k + 1)).epsilon(1e-11));
    }
  }
  CHECK_THROWS_WITH(transcription::make_flipped_radau(0), Catch::Contains("Radau degree 0"));
}

TEST_CASE("the Layout names every index and finds it back", "[unit]") {
  transcription::Layout L;
  L.add_variables("q", {"pelvis_tx", "knee_angle_r"}, "trial0", 4);
  L.add_variables("p", {"stiffness", "dissipation"}, "", 1);
  L.add_constraints("defects", {"pelvis_tx", "knee_angle_r"}, "trial0", 3);
  CHECK(L.num_variables() == 10);
  CHECK(L.num_constraints() == 6);
  const int i = L.variable("q", "trial0", 3, "knee_angle_r");
  CHECK(i == 7);
  CHECK(L.variable_name(i) == "q[knee_angle_r]@trial0.node3");
  CHECK(L.variable_name(9) == "p[dissipation]");
  CHECK(L.constraint_name(L.constraint("defects", "trial0", 1, "pelvis_tx")) == "defects[pelvis_tx]@trial0.node1");
  CHECK_THROWS_WITH(L.variable("q", "trial0", 4, "pelvis_tx"), Catch::Contains("nodes 0..3"));
  CHECK_THROWS_WITH(L.variable("q", "trial0", 0, "hip"), Catch::Contains("no element 'hip'"));
  CHECK_THROWS_WITH(L.variable("v", "trial0", 0, "hip"), Catch::Contains("no variable block 'v'"));
}
