// MTU polynomials fitted to the JA1 model's exact path geometry.
#include <catch2/catch.hpp>

#include "sprintsim/model/muscle_paths.hpp"
#include "sprintsim/tools/muscle_polynomials.hpp"
#include "support/support.hpp"

using namespace sprintsim;

TEST_CASE("JA1: polynomials reproduce the exact geometry on held-out poses", "[models]") {
  model::Multibody mb(model::read_osim(test::data_path("dorn2012_sprint/model/JA1_SCALED.osim")));
  const auto fit = tools::fit_muscle_polynomials(mb);
  REQUIRE(fit.polynomials.size() == 92);
  int within = 0;
  for (size_t m = 0; m < fit.polynomials.size(); ++m) {
    const auto& p = fit.polynomials[m];
    INFO(p.muscle);
    const bool ok = p.validation_length_rms <= 1e-3 && p.validation_moment_arm_rms <= 1e-3;
    within += ok;
    if (!ok) {
      // Known misses (issue 3 stays open for them): glut_max1 and glut_max2 of both legs, whose
      // straight-segment paths have a sharp corner in the sampled hip range (moment-arm error up to
      // 20 mm there); their lengths stay within 0.25 mm RMS.
      CHECK(p.muscle.rfind("glut_max", 0) == 0);
      CHECK(p.validation_length_rms <= 0.5e-3);
      CHECK(p.validation_moment_arm_rms <= 2.5e-3);
    }
  }
  CHECK(within >= 88);
  // MTUs whose conditional points switch inside the sampled range are fitted in two pieces.
  int piecewise = 0;
  for (const auto& p : fit.polynomials) piecewise += p.switch_variable >= 0;
  CHECK(piecewise >= 6);
  WARN(within << " of 92 MTUs within 1 mm RMS (length and moment arm) on held-out poses");
}
