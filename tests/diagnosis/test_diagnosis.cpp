// The gap diagnosis: the optimal objective's slope and curvature from one KKT point (eqs.
// 160–163) against central differences of re-solved optima; the where-table's phases.
#include <catch2/catch.hpp>
#include <cmath>

#include "sprintsim/diagnosis/diagnosis.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"

using namespace sprintsim;

namespace {

/// min (x0 − p)² + 2(x1 − 1)² + x0 x1 + ½ x2² + 0.1 sin(p x0)
/// s.t. x0 + x1 + x2 + 0.1 x0² − p² = 1, x0 − x1 ≥ lower1, 0.2 ≤ x2 ≤ 10 (others in ±10):
/// a nonlinear equality, an inequality and a bound that is active, all depending on p.
class Parametric : public nlp::SparseNlp {
public:
  Parametric(double p, double lower1) : p_(p), lower1_(lower1) {}
  int num_variables() const override { return 3; }
  int num_constraints() const override { return 2; }
  void bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl, Eigen::VectorXd& gu) const override {
    xl = Eigen::Vector3d(-10, -10, 0.2);
    xu = Eigen::Vector3d(10, 10, 10);
    gl = Eigen::Vector2d(1, lower1_);
    gu = Eigen::Vector2d(1, 2e19);
  }
  Eigen::VectorXd initial_guess() const override { return Eigen::Vector3d(0.5, 0.5, 0.5); }
  double objective(const Eigen::VectorXd& x) const override {
    return std::pow(x[0] - p_, 2) + 2 * std::pow(x[1] - 1, 2) + x[0] * x[1] + 0.5 * x[2] * x[2] + 0.1 * std::sin(p_ * x[0]);
  }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    g = Eigen::Vector3d(2 * (x[0] - p_) + x[1] + 0.1 * p_ * std::cos(p_ * x[0]), 4 * (x[1] - 1) + x[0], x[2]);
  }
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override {
    g = Eigen::Vector2d(x[0] + x[1] + x[2] + 0.1 * x[0] * x[0] - p_ * p_, x[0] - x[1]);
  }
  nlp::SparsityPattern jacobian_pattern() const override { return {{0, 0, 0, 1, 1}, {0, 1, 2, 0, 1}}; }
  void jacobian_values(const Eigen::VectorXd& x, Eigen::VectorXd& v) const override {
    v.resize(5);
    v << 1 + 0.2 * x[0], 1, 1, 1, -1;
  }
  bool has_hessian() const override { return true; }
  nlp::SparsityPattern hessian_pattern() const override { return {{0, 1, 1, 2}, {0, 0, 1, 2}}; }
  void hessian_values(const Eigen::VectorXd& x, double s, const Eigen::VectorXd& l, Eigen::VectorXd& v) const override {
    v.resize(4);
    v << s * (2 - 0.1 * p_ * p_ * std::sin(p_ * x[0])) + 0.2 * l[0], s * 1.0, s * 4.0, s * 1.0;
  }

private:
  double p_, lower1_;
};

nlp::SolveResult solve(const Parametric& P) {
  const auto scaled = nlp::ScaledNlp::from_bounds(P, Eigen::VectorXd::Ones(2));
  nlp::SolverOptions o;
  o.tolerance = 1e-12;
  o.ipopt["acceptable_tol"] = "1e-12";
  auto r = nlp::solve(scaled, o);
  REQUIRE(r.converged);
  return r;
}

}  // namespace

TEST_CASE("the optimal objective's slope and curvature from the KKT point match re-solved optima", "[derivative]") {
  // lower1 = −0.5: the inequality inactive; lower1 = 0.3: active (its multiplier nonzero).
  for (double lower1 : {-0.5, 0.3})
    for (double p0 : {0.7, 1.3}) {
      CAPTURE(lower1, p0);
      const Parametric P0(p0, lower1);
      const auto r0 = solve(P0);
      const diagnosis::KktSystem kkt(P0, Eigen::VectorXd::Ones(2), r0);
      REQUIRE(kkt.ok());
      CHECK(kkt.stationarity() < 1e-6);
      if (p0 < 1) CHECK(kkt.x()[2] == Approx(0.2).margin(1e-8));  // the bound is active there
      const auto pr = diagnosis::predict_from(
          [&](double p) { return diagnosis::lagrangian_at(Parametric(p, lower1), kkt.x(), kkt.lambda()); }, p0, p0 - 0.03, p0 + 0.03, 1e-4,
          kkt);
      const double d = 1e-3;
      const double vm = solve(Parametric(p0 - d, lower1)).objective, v0 = r0.objective,
                   vp = solve(Parametric(p0 + d, lower1)).objective;
      CHECK(pr.slope == Approx((vp - vm) / (2 * d)).epsilon(1e-5));
      CHECK(pr.curvature == Approx((vp - 2 * v0 + vm) / (d * d)).epsilon(1e-3));
      // Within a small range the quadratic model's decrease is what a re-solve at its step gains.
      const double v1 = solve(Parametric(p0 + pr.step, lower1)).objective;
      CHECK(std::abs(pr.step) > 0);
      CHECK(v0 - v1 == Approx(pr.decrease).epsilon(0.05).margin(1e-6));
    }
}

TEST_CASE("the where-table splits a trial into its five phases and measures each channel there", "[diagnosis]") {
  problem::TrialSolution s;
  const int n = 11;
  s.time = Eigen::VectorXd::LinSpaced(n, 0.0, 0.2);  // 20 ms apart; stance 0.05–0.15 s
  s.q = Eigen::MatrixXd::Zero(n, 1);
  s.q_exp = Eigen::MatrixXd::Zero(n, 1);
  s.q_exp(n - 1, 0) = 1.0;  // the data's range: 1 rad
  s.q(1, 0) = 0.01;         // an error in flight before (t = 0.02)
  s.q(3, 0) = 0.02;         // at t = 0.06: impact (within 30 ms of touchdown)
  s.grf_force = s.grf_moment = s.grf_force_exp = s.grf_moment_exp = Eigen::MatrixXd::Zero(n, 3);
  s.grf_force(5, 1) = 100;  // t = 0.10: mid-stance ((0.08 + 0.15)/2 = 0.115)
  s.grf_force_exp(4, 1) = 1000;
  s.joint_moments = s.joint_moments_exp = Eigen::MatrixXd::Zero(n, 1);
  const auto cells = diagnosis::where_table(s, 0.05, 0.15, {"hip"}, {false}, {true});
  auto cell = [&](const std::string& ch, const std::string& ph) {
    for (const auto& c : cells)
      if (c.channel == ch && c.phase == ph) return c;
    FAIL("no cell " + ch + " / " + ph);
    return diagnosis::WhereCell{};
  };
  const double deg = 180 / M_PI;
  CHECK(cell("q.hip", "flight_before").samples == 3);  // t = 0, 0.02, 0.04
  CHECK(cell("q.hip", "flight_before").rmsd == Approx(0.01 * deg / std::sqrt(3.0)));
  CHECK(cell("q.hip", "impact").samples == 1);  // t = 0.06
  CHECK(cell("q.hip", "impact").rmsd == Approx(0.02 * deg));
  CHECK(cell("q.hip", "impact").relative == Approx(0.02));
  CHECK(cell("q.hip", "mid_stance").rmsd == 0);
  CHECK(cell("q.hip", "flight_after").samples == 3);  // t = 0.16, 0.18, 0.20 (take-off 0.15 excluded from stance)
  CHECK(cell("grf.fy", "mid_stance").samples == 2);   // t = 0.08, 0.10
  CHECK(cell("grf.fy", "mid_stance").rmsd == Approx(std::sqrt((1000.0 * 1000 + 100.0 * 100) / 2)));
  CHECK(cell("grf.fy", "push_off").rmsd == 0);
  for (const auto& c : cells) CHECK(c.channel.rfind("moment.", 0) != 0);  // no moment data: no moment channel
}

TEST_CASE("the mesh check keeps an effect that stays and drops one that shrinks with the mesh", "[diagnosis]") {
  // An estimate p(h) = p_true + a h on meshes of h and h/factor: the extrapolation recovers p_true.
  for (int factor : {2, 3}) {
    const double h = 0.02, a = 0.3;
    auto p = [&](double p_true, double step) { return p_true + a * step; };
    // A first-order discretisation error alone (p_true at the null value 0): not an effect.
    auto v = diagnosis::mesh_verdict(0.0, p(0.0, h), p(0.0, h / factor), factor, 1e-4, true);
    CHECK(v.extrapolated == Approx(0.0).margin(1e-12));
    CHECK_FALSE(v.persists);
    // A true offset of 5 ms with the same error on top: kept, and extrapolated to its value.
    v = diagnosis::mesh_verdict(0.0, p(0.005, h), p(0.005, h / factor), factor, 1e-4, true);
    CHECK(v.extrapolated == Approx(0.005));
    CHECK(v.persists);
    // The same, but its interval on the finer mesh reaches the null value: not kept.
    CHECK_FALSE(diagnosis::mesh_verdict(0.0, p(0.005, h), p(0.005, h / factor), factor, 0.006, true).persists);
    // Not accepted on the finer mesh (e.g. its decrease fell under the threshold): not kept.
    CHECK_FALSE(diagnosis::mesh_verdict(0.0, p(0.005, h), p(0.005, h / factor), factor, 1e-4, false).persists);
  }
  // An estimate that crosses the null value when extrapolated is not kept (null value 1).
  CHECK_FALSE(diagnosis::mesh_verdict(1.0, 0.7, 0.9, 2, 0.01, true).persists);  // p₀ = 1.1
  CHECK(diagnosis::mesh_verdict(1.0, 0.7, 0.9, 2, 0.01, true).extrapolated == Approx(1.1));
  CHECK(diagnosis::mesh_verdict(1.0, 0.8, 0.8, 2, 0.01, true).persists);  // mesh-independent
  CHECK_THROWS_AS(diagnosis::mesh_verdict(0.0, 1.0, 1.0, 1, 0.01, true), std::invalid_argument);
}

TEST_CASE("the probe's wrench summary: per phase, flight against stance, and the fit to the GRF", "[diagnosis]") {
  problem::TrialSolution s;
  const int n = 11;
  s.time = Eigen::VectorXd::LinSpaced(n, 0.0, 0.2);  // stance 0.05–0.15 s: t = 0.06 … 0.14 (5 points)
  s.grf_force = Eigen::MatrixXd::Zero(n, 3);
  s.pelvis_residuals = Eigen::MatrixXd::Zero(n, 6);  // tilt, list, rotation, tx, ty, tz
  for (int i = 3; i <= 7; ++i) {
    s.grf_force(i, 0) = 100.0 * (i - 5);
    s.grf_force(i, 1) = 1000.0 + 100 * i;
    s.pelvis_residuals.row(i).segment(3, 3) = 0.05 * s.grf_force.row(i);  // a mass error: r = 5 % of G
  }
  const std::vector<std::string> names = {"pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz"};
  const std::vector<bool> tr = {false, false, false, true, true, true};
  auto w = diagnosis::wrench_summary(s, 0.05, 0.15, names, tr);
  CHECK(w.grf_fraction == Approx(0.05));
  CHECK(w.grf_fraction_r2 == Approx(1.0));
  CHECK(w.flight_force_rms == 0);
  CHECK(w.stance_force_rms > 0);
  // A constant fore-aft force in every phase (a missing drag): the same in flight as in stance,
  // and a poor fit to the GRF.
  s.pelvis_residuals.setZero();
  s.pelvis_residuals.col(3).setConstant(-20.0);
  w = diagnosis::wrench_summary(s, 0.05, 0.15, names, tr);
  CHECK(w.flight_force_rms == Approx(20.0));
  CHECK(w.stance_force_rms == Approx(20.0));
  CHECK(w.grf_fraction_r2 < 0.2);
  int cells = 0;
  for (const auto& c : w.cells)
    if (c.component == "pelvis_tx") {
      ++cells;
      CHECK(c.mean == Approx(-20.0));
      CHECK(c.rms == Approx(20.0));
      CHECK(c.unit == "N");
    } else {
      CHECK(c.rms == 0);
    }
  CHECK(cells == 5);  // one per phase
}

TEST_CASE("a solve whose objective has settled counts although Ipopt did not reach its tolerance", "[diagnosis]") {
  nlp::SolveResult s;
  s.objective = 1.7191;
  for (int k = 0; k < 200; ++k) {  // cycling by ±2.5e-5 around 1.7191, feasible at the end
    s.objective_history.push_back(1.7191 + (k % 2 ? 2.5e-5 : -2.5e-5));
    s.infeasibility_history.push_back(k % 3 ? 1e-5 : 1e-9);
  }
  s.infeasibility_history.back() = 2e-9;
  CHECK(diagnosis::objective_settled(s, 0.02));  // spread 5e-5 ≤ 5 % × 2 % × 1.72
  CHECK_FALSE(diagnosis::objective_settled(s, 0.0005));  // a threshold too fine for that spread
  auto t = s;
  t.infeasibility_history.back() = 1e-4;  // the last iterate infeasible
  CHECK_FALSE(diagnosis::objective_settled(t, 0.02));
  t = s;
  for (int k = 150; k < 200; ++k) t.objective_history[static_cast<size_t>(k)] = 1.7191 - 1e-4 * (k - 150);  // still descending
  CHECK_FALSE(diagnosis::objective_settled(t, 0.02));
  t = s;
  t.objective_history.resize(30);  // too few iterations to tell
  CHECK_FALSE(diagnosis::objective_settled(t, 0.02));
}
