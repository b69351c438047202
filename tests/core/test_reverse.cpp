// The tape-based reverse-mode scalar (src/core/reverse.hpp): gradients with
// Rev<double> and forward-over-reverse Hessian-vector products with
// Rev<Dual<2>> of a small function, against its derivatives by hand.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "../../src/core/reverse.hpp"

using sprintsim::detail::Dual;
using sprintsim::detail::Rev;
using sprintsim::detail::Tape;
using sprintsim::detail::TapeScope;

namespace {
// f(x, y) = x² y + sin x cos y + eˣ/y + log x √y + tanh x · y^1.5 − 3 + 2x − y/4.
template <class T>
T f(const T& x, const T& y) {
  using std::cos; using std::exp; using std::log; using std::pow; using std::sin; using std::sqrt; using std::tanh;
  T r = x * x * y + sin(x) * cos(y);
  r += exp(x) / y + log(x) * sqrt(y);
  r += tanh(x) * pow(y, 1.5);
  r -= T(3.0);
  return r + 2.0 * x - y / 4.0;
}
constexpr double kX = 0.7, kY = 1.3;
double sech2(double x) { return 1.0 / (std::cosh(x) * std::cosh(x)); }
// The partials by hand.
const double f_x = 2 * kX * kY + std::cos(kX) * std::cos(kY) + std::exp(kX) / kY + std::sqrt(kY) / kX +
                   sech2(kX) * std::pow(kY, 1.5) + 2;
const double f_y = kX * kX - std::sin(kX) * std::sin(kY) - std::exp(kX) / (kY * kY) +
                   std::log(kX) / (2 * std::sqrt(kY)) + 1.5 * std::tanh(kX) * std::sqrt(kY) - 0.25;
const double f_xx = 2 * kY - std::sin(kX) * std::cos(kY) + std::exp(kX) / kY - std::sqrt(kY) / (kX * kX) -
                    2 * std::tanh(kX) * sech2(kX) * std::pow(kY, 1.5);
const double f_xy = 2 * kX - std::cos(kX) * std::sin(kY) - std::exp(kX) / (kY * kY) +
                    1 / (2 * kX * std::sqrt(kY)) + 1.5 * sech2(kX) * std::sqrt(kY);
const double f_yy = -std::sin(kX) * std::cos(kY) + 2 * std::exp(kX) / (kY * kY * kY) -
                    std::log(kX) / (4 * std::pow(kY, 1.5)) + 0.75 * std::tanh(kX) / std::sqrt(kY);
}  // namespace

TEST_CASE("Rev<double> gives the gradient of a small function", "[unit]") {
  Tape<double> tape;
  const TapeScope<double> scope(tape);
  const Rev<double> x = sprintsim::detail::make_input(kX), y = sprintsim::detail::make_input(kY);
  const Rev<double> r = f(x, y);
  CHECK(r.v == Approx(f(kX, kY)).epsilon(1e-15));
  std::vector<double> adjoint;
  tape.calc_adjoints(r.index, adjoint);
  CHECK(adjoint[x.index] == Approx(f_x).epsilon(1e-14));
  CHECK(adjoint[y.index] == Approx(f_y).epsilon(1e-14));
}

TEST_CASE("Rev<Dual<2>> gives Hessian-vector products (forward over reverse)", "[unit]") {
  using S = Dual<2>;
  Tape<S> tape;
  const TapeScope<S> scope(tape);
  S xs(kX), ys(kY);
  xs.d[0] = 1.0;  // lane 0: direction e_x
  ys.d[1] = 1.0;  // lane 1: direction e_y
  const Rev<S> x = sprintsim::detail::make_input(xs), y = sprintsim::detail::make_input(ys);
  const Rev<S> r = f(x, y);
  std::vector<S> adjoint;
  tape.calc_adjoints(r.index, adjoint);
  const S& gx = adjoint[x.index];
  const S& gy = adjoint[y.index];
  CHECK(gx.v == Approx(f_x).epsilon(1e-14));
  CHECK(gy.v == Approx(f_y).epsilon(1e-14));
  CHECK(gx.d[0] == Approx(f_xx).epsilon(1e-13));
  CHECK(gx.d[1] == Approx(f_xy).epsilon(1e-13));
  CHECK(gy.d[0] == Approx(f_xy).epsilon(1e-13));
  CHECK(gy.d[1] == Approx(f_yy).epsilon(1e-13));
  // A Hessian-vector product along (1, −2) in one lane.
  Tape<S> tape2;
  const TapeScope<S> scope2(tape2);
  S xu(kX), yu(kY);
  xu.d[0] = 1.0;
  yu.d[0] = -2.0;
  const Rev<S> x2 = sprintsim::detail::make_input(xu), y2 = sprintsim::detail::make_input(yu);
  tape2.calc_adjoints(f(x2, y2).index, adjoint);
  CHECK(adjoint[x2.index].d[0] == Approx(f_xx - 2 * f_xy).epsilon(1e-13));
  CHECK(adjoint[y2.index].d[0] == Approx(f_xy - 2 * f_yy).epsilon(1e-13));
}

TEST_CASE("constants record no nodes; a variable needs an active tape", "[unit]") {
  Tape<double> tape;
  {
    const TapeScope<double> scope(tape);
    const Rev<double> a(2.0), b(3.0);
    const Rev<double> c = sin(a) * b + a / b - 1.0;
    CHECK(tape.size() == 0);
    CHECK(c.index == -1);
    CHECK(c.v == Approx(std::sin(2.0) * 3.0 + 2.0 / 3.0 - 1.0));
    const Rev<double> x = sprintsim::detail::make_input(0.5);
    CHECK(tape.size() == 1);
    const Rev<double> y = x * b;  // one node, one parent
    CHECK(tape.size() == 2);
    CHECK((x * 1.0).index == x.index);  // exact ones and zeros fold
    CHECK((x + 0.0).index == x.index);
    CHECK((x * 0.0).index == -1);
    CHECK(tape.size() == 2);
    std::vector<double> adjoint;
    tape.calc_adjoints(y.index, adjoint);
    CHECK(adjoint[x.index] == 3.0);
    tape.calc_adjoints(c.index, adjoint);  // a constant output: no adjoints
    CHECK(adjoint.empty());
  }
  CHECK(Tape<double>::active() == nullptr);
  CHECK_THROWS_AS(sprintsim::detail::make_input(1.0), std::logic_error);
}
