#include <catch2/catch.hpp>

#include "sprintsim/core/interpolate.hpp"

using sprintsim::interpolate_linear;

TEST_CASE("linear interpolation: exact on straight lines, held beyond the ends", "[unit]") {
  Eigen::VectorXd t(4), y(4);
  t << 0.0, 0.1, 0.25, 0.4;
  y = 3.0 * t.array() - 1.0;  // a straight line is reproduced exactly
  for (double s : {0.0, 0.03, 0.1, 0.2, 0.399, 0.4}) CHECK(interpolate_linear(t, y, s) == Approx(3 * s - 1).margin(1e-14));
  CHECK(interpolate_linear(t, y, -1.0) == y[0]);
  CHECK(interpolate_linear(t, y, 2.0) == y[3]);
  Eigen::VectorXd kink(4);
  kink << 0, 1, 0, 2;
  CHECK(interpolate_linear(t, kink, 0.05) == Approx(0.5));
  CHECK(interpolate_linear(t, kink, 0.175) == Approx(0.5));
  CHECK(interpolate_linear(t, kink, 0.325) == Approx(1.0));
  Eigen::VectorXd at(3);
  at << -0.1, 0.05, 0.5;
  const Eigen::VectorXd v = interpolate_linear(t, kink, at);
  CHECK(v[0] == 0.0);
  CHECK(v[1] == Approx(0.5));
  CHECK(v[2] == 2.0);
  const Eigen::VectorXd one = Eigen::VectorXd::Constant(1, 0.3), val = Eigen::VectorXd::Constant(1, 7.0);
  CHECK(interpolate_linear(one, val, 5.0) == 7.0);
}
