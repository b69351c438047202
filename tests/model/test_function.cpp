#include <catch2/catch.hpp>

#include <random>

#include "sprintsim/core/error.hpp"
#include "sprintsim/model/function.hpp"
#include "support/support.hpp"

using sprintsim::InputError;
using sprintsim::model::Function;

namespace {
const std::vector<double> kx{-2.0944, -1.7453, -1.3963, -1.0472, -0.69813, -0.34907, -0.17453, 0.19734, 0.33739, 0.49018, 1.5215, 2.0944};
const std::vector<double> ky{-0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435, -0.005574, -0.005435, -0.00525};

void check_derivatives(const Function& f, double x) {
  const double h = 1e-5;
  const auto v = f.calc(x), vp = f.calc(x + h), vm = f.calc(x - h);
  CHECK(v.df == Approx((vp.f - vm.f) / (2 * h)).margin(1e-7));
  CHECK(v.d2f == Approx((vp.df - vm.df) / (2 * h)).margin(1e-6));
  CHECK(v.d3f == Approx((vp.d2f - vm.d2f) / (2 * h)).margin(1e-4));
}
}  // namespace

TEST_CASE("SimmSpline interpolates its knots and extrapolates linearly", "[unit]") {
  const Function f = Function::simm_spline(kx, ky);
  for (size_t i = 0; i < kx.size(); ++i) CHECK(f.value(kx[i]) == Approx(ky[i]).margin(1e-12));
  const auto end = f.calc(kx.back());
  CHECK(f.value(kx.back() + 0.5) == Approx(ky.back() + 0.5 * end.df).margin(1e-12));
  CHECK(f.calc(kx.front() - 1.0).d2f == 0.0);
  // A cubic is reproduced exactly: the end conditions match third divided differences.
  std::vector<double> x{0, 0.3, 0.7, 1.2, 2.0, 2.1}, y;
  for (double xi : x) y.push_back(1 - 2 * xi + 0.5 * xi * xi * xi);
  const Function c = Function::simm_spline(x, y);
  CHECK(c.value(1.5) == Approx(1 - 3 + 0.5 * 3.375).margin(1e-12));
  CHECK(c.calc(0.9).d3f == Approx(3.0).margin(1e-9));
}

TEST_CASE("function derivatives agree with central differences", "[derivative]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  const Function s = Function::simm_spline(kx, ky);
  const Function p = Function::polynomial({0.3, -1.2, 0.5, 2.0, -0.7});
  const Function m = Function::multiplier(1.0688, s);
  const Function l = Function::linear(1.7, -0.2);
  for (int i = 0; i < 200; ++i) {
    double x = U(rng);
    // keep away from knots, where the spline's third derivative jumps
    bool near_knot = false;
    for (double k : kx) near_knot |= std::abs(x - k) < 1e-3;
    if (near_knot) continue;
    check_derivatives(s, x);
    check_derivatives(p, x);
    check_derivatives(m, x);
    check_derivatives(l, x);
  }
  CHECK(p.value(2.0) == Approx(0.3 * 16 - 1.2 * 8 + 0.5 * 4 + 4 - 0.7));
}

TEST_CASE("bad spline input is refused with the reason", "[unit]") {
  CHECK_THROWS_WITH(Function::simm_spline({0, 1, 1}, {0, 1, 2}), Catch::Contains("increase strictly"));
  CHECK_THROWS_WITH(Function::simm_spline({0, 1}, {0}), Catch::Contains("expected equal counts"));
}
