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
      // Known misses (issue 3 stays open for them): glut_max1-3, iliacus and psoas, whose paths
      // switch a ConditionalPathPoint inside the sampled hip range or bend sharply at 120° flexion.
      CHECK(p.validation_length_rms <= 2e-3);
      CHECK(p.validation_moment_arm_rms <= 3e-3);
    }
  }
  CHECK(within >= 82);
  WARN(within << " of 92 MTUs within 1 mm RMS (length and moment arm) on held-out poses");
}
