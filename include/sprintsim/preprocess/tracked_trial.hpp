#pragma once
/// From a processed trial (preprocess::Trial) to the tracking problem's view of it
/// (problem::TrackedTrial): the window, the stance foot's GRF as force and
/// moment about its mean centre of pressure, the experimental joint moments.
#include <string>

#include "sprintsim/problem/tracking_problem.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"

namespace sprintsim::preprocess {

/// `intervals` mesh intervals over the trial's window. The moment point is the
/// force-weighted mean centre of pressure of the chosen stance (so the tracked
/// moment is small and well scaled; docs/theory.md section 14).
problem::TrackedTrial make_tracked_trial(const Trial& trial, int intervals = 80, const std::string& name = "");

}  // namespace sprintsim::preprocess
