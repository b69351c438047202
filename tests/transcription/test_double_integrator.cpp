// A closed-form optimal control problem through the flipped Radau
// transcription, the Layout and the Ipopt adapter: the double integrator
// min ∫₀¹ u² dt, ẍ = u, x(0) = v(0) = 0, x(1) = 1, v(1) = 0, whose optimum is
// u(t) = 6 − 12 t, x(t) = 3t² − 2t³, J = 12. The control is constant per
// mesh interval (as the tracking problem's controls): the transcribed optimum
// is then exactly J_N = 12 N²/(N² − 1), converging to 12.
#include <catch2/catch.hpp>

#include <cmath>

#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/transcription/layout.hpp"
#include "sprintsim/transcription/radau.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
class DoubleIntegrator : public nlp::SparseNlp {
public:
  explicit DoubleIntegrator(int intervals) : N(intervals), rc(transcription::make_flipped_radau(3)) {
    const int nodes = 3 * N + 1;
    L.add_variables("x", {"x", "v"}, "trial0", nodes);
    L.add_variables("u", {"u"}, "trial0", N);
    L.add_constraints("defect", {"x", "v"}, "trial0", 3 * N);
    L.add_constraints("boundary", {"x0", "v0", "x1", "v1"}, "trial0", 1);
    h = 1.0 / N;
    build_pattern();
  }
  int num_variables() const override { return L.num_variables(); }
  int num_constraints() const override { return L.num_constraints(); }
  void bounds(VectorXd& xl, VectorXd& xu, VectorXd& gl, VectorXd& gu) const override {
    xl = VectorXd::Constant(num_variables(), -1e3);
    xu = VectorXd::Constant(num_variables(), 1e3);
    gl = VectorXd::Zero(num_constraints());
    gu = VectorXd::Zero(num_constraints());
    gl[L.constraint("boundary", "trial0", 0, "x1")] = gu[L.constraint("boundary", "trial0", 0, "x1")] = 1.0;
  }
  VectorXd initial_guess() const override { return VectorXd::Zero(num_variables()); }
  int X(int node, int k) const { return L.variable("x", "trial0", node, k == 0 ? "x" : "v"); }
  int U(int i) const { return L.variable("u", "trial0", i, "u"); }
  double objective(const VectorXd& z) const override {
    double J = 0;
    for (int i = 0; i < N; ++i) J += h * rc.weights.sum() * z[U(i)] * z[U(i)];  // ∫ u² with u constant
    return J;
  }
  void gradient(const VectorXd& z, VectorXd& g) const override {
    g = VectorXd::Zero(num_variables());
    for (int i = 0; i < N; ++i) g[U(i)] = 2 * h * rc.weights.sum() * z[U(i)];
  }
  // Defects at collocation point j of interval i: Σ_k D_jk x_k − h f(x_j, u_i) = 0 (eq. 93).
  void constraints(const VectorXd& z, VectorXd& c) const override {
    c = VectorXd::Zero(num_constraints());
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < 3; ++j) {
        const int node = 3 * i + j + 1;
        double dx = 0, dv = 0;
        for (int k = 0; k < 4; ++k) {
          dx += rc.D(j, k) * z[X(3 * i + k, 0)];
          dv += rc.D(j, k) * z[X(3 * i + k, 1)];
        }
        c[L.constraint("defect", "trial0", 3 * i + j, "x")] = dx - h * z[X(node, 1)];
        c[L.constraint("defect", "trial0", 3 * i + j, "v")] = dv - h * z[U(i)];
      }
    const int last = 3 * N;
    c[L.constraint("boundary", "trial0", 0, "x0")] = z[X(0, 0)];
    c[L.constraint("boundary", "trial0", 0, "v0")] = z[X(0, 1)];
    c[L.constraint("boundary", "trial0", 0, "x1")] = z[X(last, 0)];
    c[L.constraint("boundary", "trial0", 0, "v1")] = z[X(last, 1)];
  }
  nlp::SparsityPattern jacobian_pattern() const override { return jac; }
  void jacobian_values(const VectorXd&, VectorXd& v) const override { v = jac_values; }  // linear: constant
  bool has_hessian() const override { return true; }
  nlp::SparsityPattern hessian_pattern() const override {
    nlp::SparsityPattern p;
    for (int i = 0; i < N; ++i) {
      p.rows.push_back(U(i));
      p.cols.push_back(U(i));
    }
    return p;
  }
  void hessian_values(const VectorXd&, double s, const VectorXd&, VectorXd& v) const override {
    v = VectorXd::Constant(N, 2 * h * rc.weights.sum() * s);
  }

  int N;
  double h;
  transcription::RadauCollocation rc;
  transcription::Layout L;

private:
  void add(int r, int c, double v) {
    jac.rows.push_back(r);
    jac.cols.push_back(c);
    values.push_back(v);
  }
  void build_pattern() {
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < 3; ++j) {
        const int node = 3 * i + j + 1;
        const int rx = L.constraint("defect", "trial0", 3 * i + j, "x"), rv = L.constraint("defect", "trial0", 3 * i + j, "v");
        for (int k = 0; k < 4; ++k) {
          add(rx, X(3 * i + k, 0), rc.D(j, k) + 0.0);
          add(rv, X(3 * i + k, 1), rc.D(j, k));
        }
        add(rx, X(node, 1), -h);
        add(rv, U(i), -h);
      }
    add(L.constraint("boundary", "trial0", 0, "x0"), X(0, 0), 1);
    add(L.constraint("boundary", "trial0", 0, "v0"), X(0, 1), 1);
    add(L.constraint("boundary", "trial0", 0, "x1"), X(3 * N, 0), 1);
    add(L.constraint("boundary", "trial0", 0, "v1"), X(3 * N, 1), 1);
    jac_values = Eigen::Map<VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  }
  nlp::SparsityPattern jac;
  std::vector<double> values;
  VectorXd jac_values;
};
}  // namespace

TEST_CASE("double integrator: whole-NLP derivatives and structure are consistent", "[derivative]") {
  DoubleIntegrator p(5);
  VectorXd z = VectorXd::LinSpaced(p.num_variables(), -1, 1), lambda = VectorXd::LinSpaced(p.num_constraints(), 0.5, -0.5);
  const auto r = nlp::check_derivatives(p, z, 0.7, lambda);
  CHECK(r.gradient_error < 1e-9);
  CHECK(r.jacobian_error < 1e-9);
  CHECK(r.hessian_error < 1e-7);
  CHECK(r.structure_violations == 0);
  CHECK(p.L.variable_name(p.U(2)) == "u[u]@trial0.node2");
}

TEST_CASE("double integrator: the transcribed optimum converges to the closed form", "[unit]") {
  double previous_error = 1e9;
  for (int N : {5, 10, 20}) {
    DoubleIntegrator p(N);
    nlp::SolverOptions o;
    o.tolerance = 1e-10;
    const auto r = nlp::solve(p, o);
    REQUIRE(r.converged);
    // With u constant on each of N intervals the exact optimum is J_N = 12 N²/(N² − 1)
    // (the best piecewise-constant control meeting both end conditions), → 12.
    INFO("N = " << N << " J = " << r.objective);
    CHECK(r.objective == Approx(12.0 * N * N / (N * N - 1.0)).epsilon(1e-8));
    const double err = std::abs(r.objective - 12.0);
    CHECK(err < previous_error);
    previous_error = err;
    // States: x at the interval ends close to 3t² − 2t³.
    for (int i = 0; i <= N; ++i) {
      const double t = double(i) / N;
      CHECK(r.x[p.X(3 * i, 0)] == Approx(3 * t * t - 2 * t * t * t).margin(2.0 / (N * N)));
    }
  }
}
