// The tape-based reverse-mode scalars: gradients with Rev<double> and
// forward-over-reverse Hessian-vector products with Rev<Dual<2>>
// (src/core/reverse.hpp), second-order adjoints with Rev2
// (src/core/second_order.hpp), of a small function against its derivatives by
// hand and against central differences.
#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

#include "../../src/core/reverse.hpp"
#include "../../src/core/second_order.hpp"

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

namespace {
// ∇f and the Hessian-vector products along the lanes of `seed` (2 × lanes) by Rev2.
void second_order(double x0, double y0, int lanes, const std::vector<double>& seed, std::vector<double>& gradient,
                  std::vector<double>& hv) {
  sprintsim::detail::Tape2 tape;
  const sprintsim::detail::Tape2Scope scope(tape);
  const auto x = sprintsim::detail::make_input2(x0), y = sprintsim::detail::make_input2(y0);
  const auto r = f(x, y);
  CHECK(r.v == Approx(f(x0, y0)).epsilon(1e-15));
  tape.calc_second_order_adjoints(r.index, 2, lanes, seed, gradient, hv);
}
}  // namespace

TEST_CASE("Rev2 gives the gradient and Hessian-vector products (second-order adjoints)", "[unit]") {
  // Lanes: e_x, e_y, (1, −2); seed rows are the inputs x, y.
  const std::vector<double> seed{1.0, 0.0, 1.0, 0.0, 1.0, -2.0};
  std::vector<double> g, hv;
  second_order(kX, kY, 3, seed, g, hv);
  CHECK(g[0] == Approx(f_x).epsilon(1e-14));
  CHECK(g[1] == Approx(f_y).epsilon(1e-14));
  CHECK(hv[0] == Approx(f_xx).epsilon(1e-13));  // (H e_x)_x
  CHECK(hv[1] == Approx(f_xy).epsilon(1e-13));  // (H e_y)_x
  CHECK(hv[3] == Approx(f_xy).epsilon(1e-13));  // (H e_x)_y
  CHECK(hv[4] == Approx(f_yy).epsilon(1e-13));
  CHECK(hv[2] == Approx(f_xx - 2 * f_xy).epsilon(1e-13));
  CHECK(hv[5] == Approx(f_xy - 2 * f_yy).epsilon(1e-13));
  // The Hessian against central differences of the tape's own gradient.
  const double h = 1e-6;
  std::vector<double> gp, gm, unused;
  for (int j = 0; j < 2; ++j) {
    second_order(kX + (j == 0 ? h : 0), kY + (j == 1 ? h : 0), 3, seed, gp, unused);
    second_order(kX - (j == 0 ? h : 0), kY - (j == 1 ? h : 0), 3, seed, gm, unused);
    for (int k = 0; k < 2; ++k) CHECK((gp[k] - gm[k]) / (2 * h) == Approx(hv[3 * k + j]).epsilon(1e-7));
  }
}

TEST_CASE("Rev2: constants fold, an input as the output, a tape is needed", "[unit]") {
  sprintsim::detail::Tape2 tape;
  {
    const sprintsim::detail::Tape2Scope scope(tape);
    const sprintsim::detail::Rev2 a(2.0), b(3.0);
    const auto c = sin(a) * b + a / b - 1.0;
    CHECK(tape.size() == 0);
    CHECK(c.index == -1);
    const auto x = sprintsim::detail::make_input2(0.5), y = sprintsim::detail::make_input2(0.25);
    CHECK((x * 1.0).index == x.index);
    CHECK((x + 0.0).index == x.index);
    CHECK((x * 0.0).index == -1);
    CHECK(tape.size() == 2);
    std::vector<double> g, hv;
    tape.calc_second_order_adjoints(y.index, 2, 1, {1.0, 0.0}, g, hv);  // f = y
    CHECK(g == std::vector<double>{0.0, 1.0});
    CHECK(hv == std::vector<double>{0.0, 0.0});
    const auto z = x * x * y;  // coinciding parents: ∂²/∂x² = 2y, ∂²/∂x∂y = 2x
    tape.calc_second_order_adjoints(z.index, 2, 2, {1.0, 0.0, 0.0, 1.0}, g, hv);
    CHECK(g[0] == Approx(2 * 0.5 * 0.25));
    CHECK(g[1] == Approx(0.25));
    CHECK(hv[0] == Approx(2 * 0.25));
    CHECK(hv[1] == Approx(2 * 0.5));
    CHECK(hv[2] == Approx(2 * 0.5));
    CHECK(hv[3] == Approx(0.0).margin(1e-15));
    CHECK_THROWS_AS(tape.calc_second_order_adjoints(z.index, 2, 2, {1.0}, g, hv), std::invalid_argument);
  }
  CHECK(sprintsim::detail::Tape2::active() == nullptr);
  CHECK_THROWS_AS(sprintsim::detail::make_input2(1.0), std::logic_error);
}
