#include <catch2/catch.hpp>

#include <fstream>
#include <random>

#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/analysis/solution_file.hpp"
#include "support/tracking_fixture.hpp"

using namespace sprintsim;
using Eigen::VectorXd;
using Fixture = test::TrackingFixture;

TEST_CASE("warm start: a solution written and read back, onto the same and onto a finer mesh", "[unit]") {
  Fixture f(2);
  problem::TrackingProblem p2(f.mb, &f.muscles, f.contact(true), {}, {f.trial});
  VectorXd x = p2.initial_guess();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += 1e-2 * U(rng);
  analysis::write_solution("tracking_fixture/solution.csv", p2, x);
  int matched = 0;
  const VectorXd same = analysis::warm_start_guess(p2, "tracking_fixture/solution.csv", &matched);
  CHECK(matched == p2.num_variables());
  CHECK((same - x).cwiseAbs().maxCoeff() <= 1e-15 * std::max(1.0, x.cwiseAbs().maxCoeff()));
  p2.set_initial_guess(same);
  CHECK(p2.initial_guess() == same);
  p2.set_initial_guess(VectorXd());
  CHECK(p2.initial_guess() != same);  // back to the default guess

  // Three intervals over the same window: values interpolated in time, parameters by name.
  problem::TrackedTrial t3 = f.trial;
  t3.intervals = 3;
  problem::TrackingProblem p3(f.mb, &f.muscles, f.contact(true), {}, {t3});
  const VectorXd y = analysis::warm_start_guess(p3, "tracking_fixture/solution.csv", &matched);
  CHECK(matched == p3.num_variables());
  const VectorXd t2 = p2.variable_times(), tt3 = p3.variable_times();
  const auto& L2 = p2.layout();
  const auto& L3 = p3.layout();
  for (const char* c : {"knee_angle_r", "pelvis_ty"}) {
    // Window ends coincide: equal there; inside, between the neighbouring old values.
    CHECK(y[L3.variable("q", "demo", 0, c)] == x[L2.variable("q", "demo", 0, c)]);
    CHECK(y[L3.variable("q", "demo", 9, c)] == Approx(x[L2.variable("q", "demo", 6, c)]).epsilon(1e-12));
    const int k = L3.variable("q", "demo", 4, c);
    double lo = 1e9, hi = -1e9;
    for (int p = 0; p <= 6; ++p) {
      const int j = L2.variable("q", "demo", p, c);
      if (std::abs(t2[j] - tt3[k]) <= 0.5 * (f.trial.tf - f.trial.t0)) lo = std::min(lo, x[j]), hi = std::max(hi, x[j]);
    }
    CHECK(y[k] >= lo);
    CHECK(y[k] <= hi);
  }
  const auto pn = p3.parameter_names();
  const VectorXd pv3 = p3.parameter_values(y), pv2 = p2.parameter_values(x);
  CHECK((pv3 - pv2).cwiseAbs().maxCoeff() == 0.0);
  CHECK(std::isnan(tt3[p3.num_variables() - 1]));
}

TEST_CASE("warm start from several runs: each trial from its own, parameters from the first", "[unit]") {
  Fixture f(2);
  problem::TrackedTrial tb = f.trial;
  tb.name = "demo_b";
  problem::TrackingProblem pa(f.mb, &f.muscles, f.contact(true), {}, {f.trial});
  problem::TrackingProblem pb(f.mb, &f.muscles, f.contact(true), {}, {tb});
  problem::TrackingProblem both(f.mb, &f.muscles, f.contact(true), {}, {f.trial, tb});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  VectorXd xa = pa.initial_guess(), xb = pb.initial_guess();
  for (Eigen::Index k = 0; k < xa.size(); ++k) xa[k] += 1e-2 * U(rng);
  for (Eigen::Index k = 0; k < xb.size(); ++k) xb[k] += 1e-2 * U(rng);
  analysis::write_solution("tracking_fixture/run_a.csv", pa, xa);
  analysis::write_solution("tracking_fixture/run_b.csv", pb, xb);
  int matched = 0;
  const VectorXd y = analysis::warm_start_guess(both, std::vector<std::string>{"tracking_fixture/run_a.csv", "tracking_fixture/run_b.csv"}, &matched);
  CHECK(matched == both.num_variables());
  const auto& L = both.layout();
  for (const char* c : {"knee_angle_r", "pelvis_ty"})
    for (int p : {0, 3, 6}) {
      CHECK(y[L.variable("q", "demo", p, c)] == xa[pa.layout().variable("q", "demo", p, c)]);
      CHECK(y[L.variable("q", "demo_b", p, c)] == xb[pb.layout().variable("q", "demo_b", p, c)]);
    }
  CHECK((both.parameter_values(y) - pa.parameter_values(xa)).cwiseAbs().maxCoeff() == 0.0);
  // The other order: the parameters now come from run b.
  const VectorXd z = analysis::warm_start_guess(both, std::vector<std::string>{"tracking_fixture/run_b.csv", "tracking_fixture/run_a.csv"});
  CHECK((both.parameter_values(z) - pb.parameter_values(xb)).cwiseAbs().maxCoeff() == 0.0);
  CHECK((both.parameter_values(z) - pa.parameter_values(xa)).cwiseAbs().maxCoeff() > 0.0);
  // One run alone covers only its trial.
  analysis::warm_start_guess(both, "tracking_fixture/run_a.csv", &matched);
  CHECK(matched < both.num_variables());
}

TEST_CASE("warm start: malformed or foreign solution files are named errors", "[unit]") {
  Fixture f(2);
  problem::TrackingProblem p(f.mb, &f.muscles, f.contact(false), {}, {f.trial});
  auto write = [](const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
    return path;
  };
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, "tracking_fixture/none.csv"), Catch::Contains("cannot open the warm-start solution"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/h.csv", "name,value\n")),
                    Catch::Contains("h.csv:1: expected the header 'variable,time,value'"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/v.csv", "variable,time,value\nq[knee_angle_r]@demo.node0,0.1,abc\n")),
                    Catch::Contains("v.csv:2:3: column 'value': found 'abc', expected a number"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/o.csv", "variable,time,value\nq[knee_angle_r]@other.node0,0.1,1\n")),
                    Catch::Contains("no variable of this problem"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/f.csv", "variable,time,value\nq[knee_angle_r]@demo.node0,0.1,1,7\n")),
                    Catch::Contains("f.csv:2: a row of 4 comma-separated fields, expected 3"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/e.csv", "variable,time,value\n")),
                    Catch::Contains("e.csv: no rows after the header"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/d.csv", "variable,time,value\nq[knee_angle_r]@demo.node0,0.1,1\n"
                                                                                    "q[knee_angle_r]@demo.node0,0.1,1\n")),
                    Catch::Contains("d.csv:3: variable 'q[knee_angle_r]@demo.node0' appears again (first on line 2)"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/s.csv", "variable,time,value\nq[knee_angle_r]@demo.node0,0.1,1\n"
                                                                                    "q[knee_angle_r]@demo.node1,0.1,2\n")),
                    Catch::Contains("s.csv:3: series 'q[knee_angle_r]@demo' has two values at time 0.1 (also line 2)"));
  CHECK_THROWS_WITH(analysis::warm_start_guess(p, write("tracking_fixture/t.csv", "variable,time,value\nq[knee_angle_r]@demo.node0,-5,1\n"
                                                                                    "q[knee_angle_r]@demo.node1,-4,2\n")),
                    Catch::Contains("t.csv: its times (-5 to -4 s) lie outside the problem's window"));
}

