// MTU polynomials fitted to the JA1 model's exact path geometry.
#include <catch2/catch.hpp>

#include <random>

#include "sprintsim/model/muscle_paths.hpp"
#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "support/support.hpp"

using namespace sprintsim;

TEST_CASE("JA1: polynomials reproduce the exact geometry on held-out poses", "[models]") {
  model::Multibody mb(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED.osim")));
  const auto fit = preprocess::fit_muscle_polynomials(mb);
  REQUIRE(fit.polynomials.size() == 92);
  int within = 0, segments = 0;
  for (size_t m = 0; m < fit.polynomials.size(); ++m) {
    const auto& p = fit.polynomials[m];
    INFO(p.muscle);
    CHECK(p.validation_length_rms <= 1e-3);
    CHECK(p.validation_moment_arm_rms <= 1e-3);
    within += p.validation_length_rms <= 1e-3 && p.validation_moment_arm_rms <= 1e-3;
    segments += !p.segment.empty();
  }
  CHECK(within == 92);
  // glut_max1 and glut_max2 of both legs: their pelvis-to-femur segment comes within 7 mm
  // of zero length, so that segment is represented as √(S + ε²) (eq. 78a); the erector
  // spinae's plain fits miss the training tolerance too and get one.
  CHECK(segments == 6);
  for (const auto& p : fit.polynomials)
    if (p.muscle.rfind("glut_max1", 0) == 0 || p.muscle.rfind("glut_max2", 0) == 0) CHECK(p.segment.size() == 1);
  // MTUs whose conditional points switch inside the sampled range are fitted in two pieces.
  int piecewise = 0;
  for (const auto& p : fit.polynomials) piecewise += p.switch_variable >= 0;
  CHECK(piecewise >= 6);
  WARN(within << " of 92 MTUs within 1 mm RMS (length and moment arm) on held-out poses");
  // The evaluation's kernels on shared monomial bases (eq. 77a) equal the term-by-term
  // polynomials, pieces and segments included, at random poses.
  const auto set = preprocess::make_muscle_set(mb.spec(), fit.polynomials, 1.0);
  CHECK(set.bases.size() < 92);  // MTUs spanning the same coordinates share one
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-0.8, 0.8);
  muscle::PathGeometry g;
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q(mb.nq());
    for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = U(rng);
    muscle::calc_path_geometry(set, q, g, true);
    double worst = 0;
    for (size_t m = 0; m < set.paths.size(); ++m) {
      const auto& p = set.paths[m];
      const auto n = static_cast<Eigen::Index>(p.coordinate_index.size());
      Eigen::VectorXd x(n);
      for (Eigen::Index j = 0; j < n; ++j) x[j] = q[p.coordinate_index[static_cast<size_t>(j)]];
      const auto ref = muscle::calc_polynomial(p, x, true);
      worst = std::max(worst, std::abs(g.length[m] - ref.length));
      for (Eigen::Index i = 0; i < n; ++i) {
        worst = std::max(worst, std::abs(g.dlength(m)[i] - ref.dlength[i]));
        for (Eigen::Index j = 0; j < n; ++j) worst = std::max(worst, std::abs(g.d2length(m)[i * n + j] - ref.d2length(i, j)));
      }
    }
    CHECK(worst < 1e-9);
  }
}
