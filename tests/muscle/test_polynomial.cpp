#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <random>

#include "sprintsim/core/error.hpp"
#include "sprintsim/muscle/polynomial.hpp"

using namespace sprintsim;

TEST_CASE("monomials are enumerated in Falisse's order", "[unit]") {
  const auto E = muscle::polynomial_exponents(3, 4);
  REQUIRE(E.rows() == 35);  // C(3 + 4, 3)
  // First terms as in MuscleInfo_subject1.json: [0,0,0], [0,0,1], [0,0,2], [0,0,3], [0,0,4], [0,1,0], ...
  CHECK(E.row(0) == Eigen::RowVector3i(0, 0, 0));
  CHECK(E.row(1) == Eigen::RowVector3i(0, 0, 1));
  CHECK(E.row(4) == Eigen::RowVector3i(0, 0, 4));
  CHECK(E.row(5) == Eigen::RowVector3i(0, 1, 0));
  CHECK(E.row(34) == Eigen::RowVector3i(4, 0, 0));
  CHECK(muscle::polynomial_exponents(4, 9).rows() == 715);
}

TEST_CASE("polynomial first and second derivatives agree with central differences", "[derivative]") {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-1, 1);
  muscle::MtuPolynomial p;
  p.muscle = "test";
  p.coordinates = {"a", "b", "c"};
  p.order = 5;
  p.exponents = muscle::polynomial_exponents(3, 5);
  p.coefficients.resize(p.exponents.rows());
  for (Eigen::Index i = 0; i < p.coefficients.size(); ++i) p.coefficients[i] = 0.1 * U(rng);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d q(U(rng), U(rng), U(rng));
    const auto v = muscle::calc_polynomial(p, q, true);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const auto vp = muscle::calc_polynomial(p, qp), vm = muscle::calc_polynomial(p, qm);
      CHECK(v.dlength[j] == Approx((vp.length - vm.length) / (2 * h)).epsilon(1e-7).margin(1e-9));
      const Eigen::Vector3d col = (vp.dlength - vm.dlength) / (2 * h);
      for (int i = 0; i < 3; ++i) CHECK(v.d2length(i, j) == Approx(col[i]).epsilon(1e-6).margin(1e-8));
    }
  }
}

TEST_CASE("a polynomial fit recovers a polynomial and round-trips through its file", "[unit]") {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  // Truth: a known cubic in two variables.
  auto L = [](double a, double b) { return 0.3 + 0.02 * a - 0.01 * b + 0.005 * a * b + 0.003 * a * a * a; };
  auto dLa = [](double a, double b) { return 0.02 + 0.005 * b + 0.009 * a * a; };
  auto dLb = [](double a, double) { return -0.01 + 0.005 * a; };
  const int s = 200;
  Eigen::MatrixXd Q(s, 2), R(s, 2);
  Eigen::VectorXd l(s);
  for (int k = 0; k < s; ++k) {
    Q(k, 0) = U(rng);
    Q(k, 1) = U(rng);
    l[k] = L(Q(k, 0), Q(k, 1));
    R(k, 0) = -dLa(Q(k, 0), Q(k, 1));
    R(k, 1) = -dLb(Q(k, 0), Q(k, 1));
  }
  auto p = muscle::fit_polynomial("m1", {"a", "b"}, Q, l, R, 3);
  CHECK(p.length_rms < 1e-12);
  CHECK(p.moment_arm_rms < 1e-11);
  CHECK(muscle::calc_polynomial(p, Eigen::Vector2d(0.7, -0.2)).length == Approx(L(0.7, -0.2)).epsilon(1e-12));
  muscle::write_polynomials("poly_rt.txt", {p});
  const auto back = muscle::read_polynomials("poly_rt.txt");
  REQUIRE(back.size() == 1);
  CHECK(back[0].muscle == "m1");
  CHECK(back[0].coordinates == std::vector<std::string>{"a", "b"});
  CHECK((back[0].coefficients - p.coefficients).norm() < 1e-15);
  CHECK(back[0].exponents == p.exponents);
  {
    std::ofstream f("poly_bad.txt");
    f << "muscle m1\ncoordinates a b\norder 1\nsamples 3\nerrors 0 0 0 0 0 0\nterms 3\n0 0 1.0\n0 1\n";
  }
  CHECK_THROWS_WITH(muscle::read_polynomials("poly_bad.txt"),
                    Catch::Contains("poly_bad.txt:8: term of m1 has 2 fields, expected 3"));
  std::remove("poly_rt.txt");
  std::remove("poly_bad.txt");
}

TEST_CASE("a piecewise polynomial dispatches on its switch and round-trips", "[unit]") {
  muscle::MtuPolynomial lo, hi, p;
  for (auto* q : {&lo, &hi}) {
    q->muscle = "pw";
    q->coordinates = {"a"};
    q->order = 1;
    q->exponents = muscle::polynomial_exponents(1, 1);
  }
  lo.coefficients = Eigen::Vector2d(0.30, 0.01);
  hi.coefficients = Eigen::Vector2d(0.29, 0.02);
  p.muscle = "pw";
  p.coordinates = {"a"};
  p.switch_variable = 0;
  p.switch_value = 0.5;
  p.pieces = {lo, hi};
  p.order = 1;
  CHECK(muscle::calc_polynomial(p, Eigen::VectorXd::Constant(1, 0.4)).length == Approx(0.304));
  CHECK(muscle::calc_polynomial(p, Eigen::VectorXd::Constant(1, 0.6)).length == Approx(0.302));
  CHECK(muscle::calc_polynomial(p, Eigen::VectorXd::Constant(1, 0.6)).dlength[0] == Approx(0.02));
  muscle::write_polynomials("pw.txt", {p});
  const auto back = muscle::read_polynomials("pw.txt");
  REQUIRE(back.size() == 1);
  CHECK(back[0].switch_variable == 0);
  CHECK(back[0].switch_value == 0.5);
  CHECK(muscle::calc_polynomial(back[0], Eigen::VectorXd::Constant(1, 0.6)).length == Approx(0.302));
  std::remove("pw.txt");
}
