#pragma once
/// The project's own small trial for the quick-start demo: a known motion of
/// the bundled model, the markers it produces (.trc), a ground reaction force
/// under the right foot (.mot + ExternalLoads .xml), and the motion itself as
/// the truth IK must recover.
#include <string>

#include "sprintsim/model/multibody.hpp"

namespace sprintsim::synth {

struct DemoTrialFiles {
  std::string markers, grf_mot, grf_xml, truth_mot;
};

/// Writes the four files into `folder` (which must exist).
DemoTrialFiles make_demo_trial(const model::Multibody& model, const std::string& folder);

}  // namespace sprintsim::synth
