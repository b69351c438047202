#pragma once
/// Whether a solved track is a right one (docs/theory.md "The verdict"): a converged solve can
/// still miss its data — a stance that starts early, leaves the floor or ends late, joint angles
/// off, the contact model pushed onto its bounds, muscles at full activation. Each check has a
/// stated limit; the verdict is "tracks the data" only when every check passes.
#include <string>
#include <vector>

#include "sprintsim/analysis/rmsd.hpp"
#include "sprintsim/problem/tracking_problem.hpp"

namespace sprintsim::analysis {

struct VerdictLimits {
  double vertical_grf_percent = 10.0;  ///< vertical GRF %RMSD (of its largest value)
  double lower_limb_angles_deg = 2.0;  ///< mean RMSD of the lower-limb angles
  double event_threshold_n = 20.0;     ///< the vertical GRF that marks touchdown and take-off [N]
  double bound_fraction = 1e-3;        ///< a parameter within this fraction of its range of a bound is on it
  double activation_margin = 1e-3;     ///< an activation within this of its upper bound is at it
};

struct VerdictCheck {
  std::string name;    ///< "vertical_grf", "touchdown", "takeoff", "lower_limb_angles", "contact_bounds", "activations"
  double value = 0;    ///< the measured quantity (%, s, deg, count)
  double limit = 0;    ///< its limit
  bool passed = true;
  std::string detail;  ///< one line for a person: what was found against what is expected
};

struct TrialVerdict {
  std::string trial;
  std::vector<VerdictCheck> checks;
  bool passed() const;
  /// "tracks the data", or "does not track the data: <failing details>; ...".
  std::string text() const;
};

/// The simulated touchdown and take-off [s]: where the vertical GRF at the mesh points first
/// rises to `threshold` and last falls below it (linear between mesh points); NaN when it never
/// does.
std::pair<double, double> simulated_events(const problem::TrialSolution& s, double threshold);

/// Every check of one trial. `data_dt`: the data's sample interval [s] (events must fall within
/// the larger of it and the mesh interval of the measured ones); `activation_upper`: the bound
/// (NaN without muscles).
TrialVerdict judge_trial(const problem::TrackingProblem& P, const Eigen::VectorXd& x, int trial,
                         const problem::TrialSolution& s, const TrialRmsd& rmsd, double data_dt,
                         const std::vector<std::string>& muscle_names, const VerdictLimits& limits = {});

}  // namespace sprintsim::analysis
