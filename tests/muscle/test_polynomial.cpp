#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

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
    f << "# sprintsim MTU length polynomials, version 1\n"
         "muscle m1\ncoordinates a b\norder 1\nsamples 3\nerrors 0 0 0 0 0 0\nterms 3\n0 0 1.0\n0 1\n";
  }
  CHECK_THROWS_WITH(muscle::read_polynomials("poly_bad.txt"),
                    Catch::Contains("poly_bad.txt:9: term of m1 has 2 fields, expected 3"));
  auto bad = [](const std::string& content) {
    std::ofstream("poly_bad.txt") << content;
    return "poly_bad.txt";
  };
  const std::string head = "# sprintsim MTU length polynomials, version 1\n";
  const std::string body = "muscle m1\ncoordinates a b\norder 1\nsamples 3\nerrors 0 0 0 0 0 0\nterms 1\n0 0 1.0\nend\n";
  CHECK(muscle::read_polynomials(bad(head + body)).size() == 1);
  CHECK_THROWS_WITH(muscle::read_polynomials(bad(body)), Catch::Contains("poly_bad.txt:1: not a polynomial file"));
  CHECK_THROWS_WITH(muscle::read_polynomials(bad("# sprintsim MTU length polynomials, version 2\n" + body)),
                    Catch::Contains("poly_bad.txt:1: polynomial file version '2', expected version 1"));
  std::string twice = body;
  twice.replace(twice.find("coordinates a b"), 15, "coordinates a a");
  CHECK_THROWS_WITH(muscle::read_polynomials(bad(head + twice)), Catch::Contains("poly_bad.txt:3: coordinate 'a' is named twice"));
  std::string nan_errors = body;
  nan_errors.replace(nan_errors.find("errors 0"), 8, "errors nan");
  CHECK_THROWS_WITH(muscle::read_polynomials(bad(head + nan_errors)), Catch::Contains("poly_bad.txt:6: errors: found 'nan'"));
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

namespace {
// L = P + √(S + ε²) with S the squared distance of a point (a, b) from (0.05, −0.02)
// plus a small offset, as a short path segment gives (eq. 78a).
muscle::MtuPolynomial short_segment_polynomial() {
  muscle::MtuPolynomial p, S;
  p.muscle = S.muscle = "seg";
  p.coordinates = S.coordinates = {"a", "b"};
  p.order = 1;
  p.exponents = muscle::polynomial_exponents(2, 1);  // 1, b, a
  p.coefficients = Eigen::Vector3d(0.2, -0.01, 0.03);
  S.order = 2;
  S.exponents = muscle::polynomial_exponents(2, 2);  // 1, b, b², a, ab, a²
  // (a − 0.05)² + (b + 0.02)² + 1e-5 = a² − 0.1a + b² + 0.04b + 0.0029 + 1e-5
  S.coefficients.resize(6);
  S.coefficients << 0.0029 + 1e-5, 0.04, 1.0, -0.1, 0.0, 1.0;
  p.segment = {S};
  p.segment_from = "P2";
  p.segment_to = "P3";
  p.segment_smoothing = 2e-3;
  return p;
}
}  // namespace

TEST_CASE("a short-segment polynomial: value, first and second derivatives against central differences", "[derivative]") {
  const auto p = short_segment_polynomial();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-0.2, 0.2);
  for (int k = 0; k < 30; ++k) {
    // Half the points close to the segment's near-zero length.
    const Eigen::Vector2d q = k % 2 ? Eigen::Vector2d(U(rng), U(rng)) : Eigen::Vector2d(0.05 + 0.05 * U(rng), -0.02 + 0.05 * U(rng));
    const auto v = muscle::calc_polynomial(p, q, true);
    const double d2 = (q[0] - 0.05) * (q[0] - 0.05) + (q[1] + 0.02) * (q[1] + 0.02) + 1e-5;
    CHECK(v.length == Approx(0.2 - 0.01 * q[1] + 0.03 * q[0] + std::sqrt(d2 + 4e-6)).epsilon(1e-13));
    const double h = 1e-7;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const auto vp = muscle::calc_polynomial(p, qp), vm = muscle::calc_polynomial(p, qm);
      CHECK(v.dlength[j] == Approx((vp.length - vm.length) / (2 * h)).epsilon(1e-6).margin(1e-9));
      const Eigen::Vector2d col = (vp.dlength - vm.dlength) / (2 * h);
      for (int i = 0; i < 2; ++i) CHECK(v.d2length(i, j) == Approx(col[i]).epsilon(1e-5).margin(1e-6));
    }
  }
}

TEST_CASE("a short-segment polynomial round-trips through its file; a bad smoothing is named", "[unit]") {
  const auto p = short_segment_polynomial();
  muscle::write_polynomials("seg.txt", {p});
  const auto back = muscle::read_polynomials("seg.txt");
  REQUIRE(back.size() == 1);
  REQUIRE(back[0].segment.size() == 1);
  CHECK(back[0].segment_from == "P2");
  CHECK(back[0].segment_to == "P3");
  CHECK(back[0].segment_smoothing == 2e-3);
  const Eigen::Vector2d q(0.04, -0.01);
  CHECK(muscle::calc_polynomial(back[0], q).length == muscle::calc_polynomial(p, q).length);
  {
    std::ifstream in("seg.txt");
    std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = all.find("segment P2 P3 ");
    REQUIRE(at != std::string::npos);
    all.replace(at, all.find('\n', at) - at, "segment P2 P3 -1");
    std::ofstream out("seg_bad.txt");
    out << all;
  }
  CHECK_THROWS_WITH(muscle::read_polynomials("seg_bad.txt"), Catch::Contains("segment smoothing of seg must be > 0, found -1"));
  std::remove("seg.txt");
  std::remove("seg_bad.txt");
}

TEST_CASE("polynomial derivatives at a coordinate of exactly zero", "[derivative]") {
  // L = 2 a² b + 3 a b² c at a = 0: ∂L/∂a = 3 b² c, ∂²L/∂a² = 4 b, ∂²L/∂a∂b = 6 b c, ∂²L/∂a∂c = 3 b².
  muscle::MtuPolynomial p;
  p.muscle = "zero";
  p.coordinates = {"a", "b", "c"};
  p.order = 4;
  p.exponents = muscle::polynomial_exponents(3, 4);
  p.coefficients = Eigen::VectorXd::Zero(p.exponents.rows());
  for (Eigen::Index t = 0; t < p.exponents.rows(); ++t) {
    if (p.exponents.row(t) == Eigen::RowVector3i(2, 1, 0)) p.coefficients[t] = 2;
    if (p.exponents.row(t) == Eigen::RowVector3i(1, 2, 1)) p.coefficients[t] = 3;
  }
  const double b = 0.7, c = -0.4;
  const auto v = muscle::calc_polynomial(p, Eigen::Vector3d(0.0, b, c), true);
  CHECK(v.length == 0.0);
  CHECK(v.dlength[0] == Approx(3 * b * b * c));
  CHECK(v.dlength[1] == 0.0);
  CHECK(v.d2length(0, 0) == Approx(4 * b));
  CHECK(v.d2length(0, 1) == Approx(6 * b * c));
  CHECK(v.d2length(1, 0) == Approx(6 * b * c));
  CHECK(v.d2length(0, 2) == Approx(3 * b * b));
  CHECK(v.d2length(1, 1) == 0.0);
}

namespace {
muscle::MtuPolynomial random_polynomial(int n, int order, std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  muscle::MtuPolynomial p;
  p.muscle = "random" + std::to_string(n);
  for (int j = 0; j < n; ++j) p.coordinates.push_back("q" + std::to_string(j));
  p.order = order;
  p.exponents = muscle::polynomial_exponents(n, order);
  p.coefficients.resize(p.exponents.rows());
  for (Eigen::Index i = 0; i < p.coefficients.size(); ++i) p.coefficients[i] = 0.1 * U(rng);
  return p;
}
// The kernel's L, ∂L and ∂²L at q against calc_polynomial's (the term-by-term form).
void check_kernel(const muscle::MtuPolynomial& p, const Eigen::VectorXd& q) {
  const auto k = muscle::make_path_kernel(p);
  const auto n = q.size();
  double L, dL[8], d2L[64];
  muscle::calc_path_kernel(k, q.data(), L, dL, d2L);
  const auto ref = muscle::calc_polynomial(p, q, true);
  const double scale = 1.0 + ref.d2length.cwiseAbs().maxCoeff();
  CHECK(L == Approx(ref.length).epsilon(1e-12).margin(1e-13 * scale));
  for (Eigen::Index i = 0; i < n; ++i) {
    CHECK(dL[i] == Approx(ref.dlength[i]).epsilon(1e-12).margin(1e-13 * scale));
    for (Eigen::Index j = 0; j < n; ++j) CHECK(d2L[i * n + j] == Approx(ref.d2length(i, j)).epsilon(1e-12).margin(1e-13 * scale));
  }
}
}  // namespace

TEST_CASE("polynomial kernels equal the term-by-term polynomial for 1 to 8 coordinates, pieces and segments", "[derivative]") {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int n = 1; n <= 8; ++n)
    for (int order : {0, 1, 2, 3, 5}) {
      if (n >= 6 && order > 3) continue;  // keeps the test fast
      INFO("n = " << n << ", order " << order);
      const auto p = random_polynomial(n, order, rng);
      for (int r = 0; r < 3; ++r) {
        Eigen::VectorXd q(n);
        for (int j = 0; j < n; ++j) q[j] = U(rng);
        check_kernel(p, q);
      }
    }
  // Two pieces, each side of the switch; and a short segment (eq. 78a).
  muscle::MtuPolynomial pw;
  pw.muscle = "pieces";
  pw.coordinates = {"a", "b", "c"};
  pw.switch_variable = 1;
  pw.switch_value = 0.1;
  pw.pieces = {random_polynomial(3, 4, rng), random_polynomial(3, 2, rng)};
  check_kernel(pw, Eigen::Vector3d(0.3, -0.5, 0.2));
  check_kernel(pw, Eigen::Vector3d(0.3, 0.5, 0.2));
  check_kernel(short_segment_polynomial(), Eigen::Vector2d(0.05, -0.02));
  check_kernel(short_segment_polynomial(), Eigen::Vector2d(-0.1, 0.15));
}

TEST_CASE("a polynomial kernel's derivatives agree with central differences", "[derivative]") {
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> U(-1, 1);
  const auto p = random_polynomial(4, 6, rng);
  const auto k = muscle::make_path_kernel(p);
  for (int r = 0; r < 10; ++r) {
    double q[4], L, dL[4], d2L[16];
    for (double& x : q) x = U(rng);
    muscle::calc_path_kernel(k, q, L, dL, d2L);
    const double h = 1e-6;
    for (int j = 0; j < 4; ++j) {
      double qp[4], qm[4], Lp, Lm, gp[4], gm[4];
      std::copy(q, q + 4, qp);
      std::copy(q, q + 4, qm);
      qp[j] += h;
      qm[j] -= h;
      muscle::calc_path_kernel(k, qp, Lp, gp, nullptr);
      muscle::calc_path_kernel(k, qm, Lm, gm, nullptr);
      CHECK(dL[j] == Approx((Lp - Lm) / (2 * h)).epsilon(1e-7).margin(1e-9));
      for (int i = 0; i < 4; ++i) CHECK(d2L[i * 4 + j] == Approx((gp[i] - gm[i]) / (2 * h)).epsilon(1e-6).margin(1e-8));
    }
  }
}

TEST_CASE("graded monomial bases: a lower degree is a leading part of a higher", "[unit]") {
  const auto b4 = muscle::make_monomial_basis(3, 4), b6 = muscle::make_monomial_basis(3, 6);
  REQUIRE(b4.size() == 35);
  REQUIRE(b6.size() == 84);
  for (int t = 0; t < b4.size(); ++t) {
    CHECK(b4.parent[static_cast<size_t>(t)] == b6.parent[static_cast<size_t>(t)]);
    CHECK(b4.variable[static_cast<size_t>(t)] == b6.variable[static_cast<size_t>(t)]);
  }
  const double q[3] = {0.5, -2.0, 3.0};
  std::vector<double> m(84);
  muscle::calc_monomials(b6, q, m.data());
  CHECK(m[0] == 1.0);
  CHECK(m[1] * m[2] * m[3] == Approx(0.5 * -2.0 * 3.0));  // degree 1: the three variables in some order
  CHECK(m[83] == Approx(std::pow(q[b6.variable[83]], 6)).epsilon(1e-14));  // the last: one variable to the 6th
  CHECK_THROWS_WITH(muscle::make_monomial_basis(9, 2), Catch::Contains("expected 1 to 8 variables"));
}
