// The tracking solve on the full model (issue 6's benchmark): per-callback cost of the NLP
// (objective, gradient, constraints, Jacobian, differenced Hessian) and, with --solve, the whole
// solve with each Hessian mode: wall time, iterations, time inside our callbacks versus inside
// Ipopt. Usage:
//   build/bench/bench_tracking [STUDY.toml] [--intervals N] [--solve] [--max-iterations K]
// Default study: examples/dorn_sprint_track.toml (reads ../shared/data). Results: docs/benchmarks.md.
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "bench_util.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/study/study.hpp"

using namespace sprintsim;

namespace {
// Accumulates the wall time spent in the wrapped NLP's callbacks.
class TimedNlp : public nlp::SparseNlp {
public:
  explicit TimedNlp(const nlp::SparseNlp& in) : in_(in) {}
  mutable double seconds = 0;
  int num_variables() const override { return in_.num_variables(); }
  int num_constraints() const override { return in_.num_constraints(); }
  void bounds(Eigen::VectorXd& a, Eigen::VectorXd& b, Eigen::VectorXd& c, Eigen::VectorXd& d) const override { in_.bounds(a, b, c, d); }
  Eigen::VectorXd initial_guess() const override { return in_.initial_guess(); }
  double objective(const Eigen::VectorXd& x) const override { return timed([&] { return in_.objective(x); }); }
  void gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override { timed([&] { in_.gradient(x, g); return 0.0; }); }
  void constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) const override { timed([&] { in_.constraints(x, g); return 0.0; }); }
  nlp::SparsityPattern jacobian_pattern() const override { return in_.jacobian_pattern(); }
  void jacobian_values(const Eigen::VectorXd& x, Eigen::VectorXd& v) const override { timed([&] { in_.jacobian_values(x, v); return 0.0; }); }
  bool has_hessian() const override { return in_.has_hessian(); }
  nlp::SparsityPattern hessian_pattern() const override { return in_.hessian_pattern(); }
  void hessian_values(const Eigen::VectorXd& x, double s, const Eigen::VectorXd& l, Eigen::VectorXd& v) const override {
    timed([&] { in_.hessian_values(x, s, l, v); return 0.0; });
  }

private:
  template <class F>
  double timed(F&& f) const {
    const auto t0 = std::chrono::steady_clock::now();
    const double r = f();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  const nlp::SparseNlp& in_;
};
}  // namespace

int main(int argc, char** argv) {
  std::string study_file = SPRINTSIM_BENCH_DEFAULT_STUDY;
  int intervals = 80, max_iterations = 3000;
  bool solve = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--intervals") && i + 1 < argc) intervals = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-iterations") && i + 1 < argc) max_iterations = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--solve")) solve = true;
    else study_file = argv[i];
  }
  try {
    auto study = study::read_study(study_file, {"trial.0.intervals=" + std::to_string(intervals)});
    study::RunOptions ro;
    const std::string out = "/tmp/sprintsim_bench_tracking";
    std::system(("mkdir -p " + out).c_str());
    const auto ps = study::prepare_study(study, study.trials.size() > 1 ? study::StudyMode::Calibrate : study::StudyMode::Track, ro, out);
    const auto& P = *ps.problem;
    const auto S = nlp::ScaledNlp::from_bounds(P, P.row_scale());
    std::printf("study %s, %d intervals: %d variables, %d constraints, %zu Jacobian, %zu Hessian entries\n",
                study_file.c_str(), intervals, P.num_variables(), P.num_constraints(), P.jacobian_pattern().size(),
                P.hessian_pattern().size());
    std::printf("differenced Hessian: %d node evaluations per interval start (eq. 110b)\n", P.hessian_directions());
    Eigen::VectorXd y = S.initial_guess(), g, jv, hv;
    const Eigen::VectorXd lambda = Eigen::VectorXd::Constant(P.num_constraints(), 0.1);
    int k = 0;
    auto fresh = [&] { y[0] += 1e-12 * (++k); };  // defeat the per-x cache: a new point each call
    const double t_f = bench::time_us([&] { fresh(); (void)S.objective(y); }, 5);
    const double t_g = bench::time_us([&] { fresh(); S.gradient(y, g); }, 5);
    const double t_c = bench::time_us([&] { fresh(); S.constraints(y, g); }, 5);
    const double t_j = bench::time_us([&] { fresh(); S.jacobian_values(y, jv); }, 5);
    const double t_h = bench::time_us([&] { fresh(); S.hessian_values(y, 1.0, lambda, hv); }, 2);
    std::printf("per call [ms]: objective %.1f, gradient %.1f, constraints %.1f, Jacobian %.1f, Hessian %.1f\n",
                t_f / 1e3, t_g / 1e3, t_c / 1e3, t_j / 1e3, t_h / 1e3);
    {  // The same Hessian with its node gradients from the full first-order ID block (eq. 14), the reference.
      auto ref_study = study;
      ref_study.options.hessian_reverse_gradient = false;
      const auto ref = study::prepare_study(ref_study, study.trials.size() > 1 ? study::StudyMode::Calibrate : study::StudyMode::Track, ro, out);
      const auto R = nlp::ScaledNlp::from_bounds(*ref.problem, ref.problem->row_scale());
      Eigen::VectorXd hr;
      const double t_href = bench::time_us([&] { fresh(); R.hessian_values(y, 1.0, lambda, hr); }, 2);
      S.hessian_values(y, 1.0, lambda, hv);
      std::printf("differenced Hessian, node gradients from the full ID block (reference): %.1f ms; ratio reference / "
                  "reverse sweep %.2f; max difference %.1e of the largest entry\n",
                  t_href / 1e3, t_href / t_h, (hr - hv).cwiseAbs().maxCoeff() / hv.cwiseAbs().maxCoeff());
    }
    if (!solve) return 0;
    for (const char* mode : {"exact", "limited-memory"}) {
      TimedNlp T(S);
      auto so = study.solver;
      so.hessian = mode;
      so.max_iterations = max_iterations;
      so.print_level = 0;
      const auto r = nlp::solve(T, so);
      std::printf("hessian %-15s: %s, %d iterations, %.1f s wall, %.1f s in our callbacks, %.1f s in Ipopt, objective %.4e\n",
                  std::strcmp(mode, "exact") == 0 ? "differenced" : mode, r.status.c_str(), r.iterations, r.elapsed_s,
                  T.seconds, r.elapsed_s - T.seconds, r.objective);
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_tracking: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
