#include <catch2/catch.hpp>

#include <cmath>

#include "sprintsim/core/error.hpp"
#include "sprintsim/nlp/sparse_nlp.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
// Ipopt's hs071: min x1 x4 (x1 + x2 + x3) + x3, x1x2x3x4 ≥ 25, Σ x² = 40, 1 ≤ x ≤ 5.
class Hs071 : public nlp::SparseNlp {
public:
  int num_variables() const override { return 4; }
  int num_constraints() const override { return 2; }
  void bounds(VectorXd& xl, VectorXd& xu, VectorXd& gl, VectorXd& gu) const override {
    xl = VectorXd::Constant(4, 1.0);
    xu = VectorXd::Constant(4, 5.0);
    gl = Eigen::Vector2d(25.0, 40.0);
    gu = Eigen::Vector2d(2e19, 40.0);
  }
  VectorXd initial_guess() const override { return Eigen::Vector4d(1, 5, 5, 1); }
  double objective(const VectorXd& x) const override { return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]; }
  void gradient(const VectorXd& x, VectorXd& g) const override {
    g.resize(4);
    g << x[0] * x[3] + x[3] * (x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1, x[0] * (x[0] + x[1] + x[2]);
  }
  void constraints(const VectorXd& x, VectorXd& g) const override {
    g.resize(2);
    g << x[0] * x[1] * x[2] * x[3], x.squaredNorm();
  }
  nlp::SparsityPattern jacobian_pattern() const override { return {{0, 0, 0, 0, 1, 1, 1, 1}, {0, 1, 2, 3, 0, 1, 2, 3}}; }
  void jacobian_values(const VectorXd& x, VectorXd& v) const override {
    v.resize(8);
    v << x[1] * x[2] * x[3], x[0] * x[2] * x[3], x[0] * x[1] * x[3], x[0] * x[1] * x[2], 2 * x[0], 2 * x[1], 2 * x[2],
        2 * x[3];
  }
  bool has_hessian() const override { return true; }
  nlp::SparsityPattern hessian_pattern() const override {
    nlp::SparsityPattern p;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j <= i; ++j) {
        p.rows.push_back(i);
        p.cols.push_back(j);
      }
    return p;
  }
  void hessian_values(const VectorXd& x, double s, const VectorXd& l, VectorXd& v) const override {
    v.resize(10);
    // lower triangle, row by row: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3)
    v << s * 2 * x[3] + l[1] * 2, s * x[3] + l[0] * x[2] * x[3], l[1] * 2, s * x[3] + l[0] * x[1] * x[3],
        l[0] * x[0] * x[3], l[1] * 2, s * (2 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2], s * x[0] + l[0] * x[0] * x[2],
        s * x[0] + l[0] * x[0] * x[1], l[1] * 2;
  }
};
}  // namespace

TEST_CASE("hs071 through our Ipopt adapter: exact Hessian and limited memory", "[unit]") {
  Hs071 p;
  for (const char* h : {"exact", "limited-memory"}) {
    INFO(h);
    nlp::SolverOptions o;
    o.tolerance = 1e-8;
    o.hessian = h;
    int calls = 0;
    o.progress = [&](const nlp::IterationInfo&) { return ++calls > 0; };
    const auto r = nlp::solve(p, o);
    CHECK(r.converged);
    CHECK(r.objective == Approx(17.014017145).epsilon(1e-7));
    CHECK(r.x[0] == Approx(1.0).epsilon(1e-6));
    CHECK(r.x[1] == Approx(4.742999644).epsilon(1e-6));
    CHECK(r.x[2] == Approx(3.821149979).epsilon(1e-6));
    CHECK(r.x[3] == Approx(1.379408293).epsilon(1e-6));
    CHECK(calls > 3);
  }
}

TEST_CASE("the progress callback can stop a solve; bad options are refused", "[unit]") {
  Hs071 p;
  nlp::SolverOptions o;
  o.progress = [](const nlp::IterationInfo& i) { return i.iteration < 2; };
  const auto r = nlp::solve(p, o);
  CHECK_FALSE(r.converged);
  CHECK(r.status == "stopped by the progress callback");
  nlp::SolverOptions bad;
  bad.ipopt["no_such_option"] = "3";
  CHECK_THROWS_WITH(nlp::solve(p, bad), Catch::Contains("Ipopt option 'no_such_option'"));
  nlp::SolverOptions passthrough;
  passthrough.ipopt["max_iter"] = "1";
  CHECK_FALSE(nlp::solve(p, passthrough).converged);
}

TEST_CASE("the NLP derivative checker passes on hs071 and catches a wrong entry", "[derivative]") {
  Hs071 p;
  const VectorXd x = Eigen::Vector4d(1.3, 4.1, 3.7, 1.6), lambda = Eigen::Vector2d(-0.4, 0.7);
  const auto ok = nlp::check_derivatives(p, x, 1.3, lambda);
  CHECK(ok.gradient_error < 1e-8);
  CHECK(ok.jacobian_error < 1e-8);
  CHECK(ok.hessian_error < 1e-7);
  CHECK(ok.structure_violations == 0);
  struct Broken : Hs071 {
    void jacobian_values(const VectorXd& x, VectorXd& v) const override {
      Hs071::jacobian_values(x, v);
      v[5] *= 1.01;
    }
  } broken;
  const auto bad = nlp::check_derivatives(broken, x, 1.3, lambda);
  CHECK(bad.jacobian_error > 1e-3);
  CHECK(bad.worst.find("(1,1)") != std::string::npos);  // the wrong entry (it also spoils the Hessian FD)
}

TEST_CASE("a solve whose objective settles stops there, converged, with its history", "[unit]") {
  Hs071 p;
  nlp::SolverOptions o;
  o.tolerance = 1e-12;
  const auto full = nlp::solve(p, o);
  REQUIRE(full.converged);
  CHECK(static_cast<int>(full.objective_history.size()) == full.iterations + 1);  // iteration 0 included
  CHECK(full.infeasibility_history.size() == full.objective_history.size());
  // A loose settle rule stops it early, as converged, and says why.
  o.settle_tolerance = 1e-2;
  o.settle_window = 3;
  o.settle_after = 3;
  const auto r = nlp::solve(p, o);
  CHECK(r.converged);
  CHECK(r.status == "objective settled");
  CHECK(r.iterations < full.iterations);
  CHECK(nlp::objective_settled(r.objective_history, r.infeasibility_history, 1e-2, 3));
  CHECK(r.objective == Approx(full.objective).epsilon(1e-2));
  // The rule itself: too few iterations, or an infeasible last iterate, is not settled.
  CHECK_FALSE(nlp::objective_settled({1.0, 1.0}, {0.0, 0.0}, 1e-2, 3));
  CHECK_FALSE(nlp::objective_settled({1.0, 1.0, 1.0}, {0.0, 0.0, 1e-3}, 1e-2, 3));
  CHECK(nlp::objective_settled({5.0, 1.0, 1.005, 1.0}, {1.0, 0.0, 0.0, 0.0}, 1e-2, 3));
}
