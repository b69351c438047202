#pragma once
// The small muscle-driven tracking problem the problem and analysis tests share: the demo
// model with two muscles, its demo trial on a few intervals, the contact and effects.
#include <sys/stat.h>

#include <memory>
#include <string>
#include <vector>

#include "sprintsim/effects/builtin.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "sprintsim/preprocess/tracked_trial.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/problem/tracking_problem.hpp"
#include "sprintsim/synth/demo_trial.hpp"
#include "support/support.hpp"

namespace sprintsim::test {

struct TrackingFixture {
  model::Multibody mb;
  muscle::MuscleSet muscles;
  problem::TrackedTrial trial;
  explicit TrackingFixture(int intervals) : mb(two_muscle_demo_model()) {
    preprocess::PolynomialFitOptions fo;
    fo.samples = 300;
    fo.validation_samples = 50;
    muscles = preprocess::make_muscle_set(mb.spec(), preprocess::fit_muscle_polynomials(mb, fo).polynomials, 1.0);
    mkdir("tracking_fixture", 0755);
    const auto files = synth::make_demo_trial(mb, "tracking_fixture");
    trial = preprocess::make_tracked_trial(preprocess::make_trial(mb, files.truth_mot, files.grf_xml), intervals, "demo");
  }
  effects::FootContact contact(bool calibrate) const {
    auto layout = contact::default_foot_layout("r");
    layout.spheres.erase(layout.spheres.begin(), layout.spheres.begin() + 2);  // the demo foot has no toes
    effects::FootContact fc(mb.spec(), layout);
    if (calibrate)
      for (const auto& p : fc.parameters()) fc.set_calibrate(p.name, true);
    return fc;
  }
  /// Drag with its coefficient calibrated and an MTP-type spring on the left ankle with its
  /// stiffness calibrated: the effects the derivative checks run with.
  std::vector<std::shared_ptr<effects::Effect>> calibrated_effects() const {
    effects::AerodynamicDrag::Options d;
    auto drag = std::make_shared<effects::AerodynamicDrag>(mb, d);
    drag->set_calibrate("drag_coefficient", true);
    auto spring = std::make_shared<effects::MtpSpring>(mb.spec(), std::vector<std::string>{"ankle_angle_l"}, 30.0);
    spring->set_calibrate("stiffness", true);
    return {drag, spring};
  }
};

}  // namespace sprintsim::test
