#pragma once
/// The tracking errors of one trial's solution (the paper's Tables 1–3): RMSD per coordinate,
/// GRF component, GRF moment and joint moment, their means by category (coordinate groups from
/// the model's tree, model/coordinate_groups.hpp), and the largest pelvis residuals.
#include <string>
#include <utility>
#include <vector>

#include "sprintsim/model/coordinate_groups.hpp"
#include "sprintsim/problem/tracking_problem.hpp"

namespace sprintsim::analysis {

struct TrialRmsd {
  std::string name;
  /// Per variable, in table order: "q.<coordinate>_deg" (or "_cm"), "grf.f{x,y,z}_bw",
  /// "grf.f{x,y,z}_percent", "grf.m{x,y,z}_nm", "moment.<coordinate>_nm". NaN: undefined
  /// (an untracked coordinate; a GRF component below 1 % of body weight).
  std::vector<std::pair<std::string, double>> entries;
  /// Means: pelvis_angles_deg, pelvis_translations_cm, lower_limb_angles_deg, trunk_angles_deg,
  /// upper_limb_angles_deg, grf_bw, grf_percent, lower_limb_moments_nm.
  std::vector<std::pair<std::string, double>> categories;
  double vertical_grf_percent = 0;
  double max_pelvis_residual_force = 0, max_pelvis_residual_moment = 0;  ///< [N], [N m]

  double category(const std::string& key) const;
};

/// Coordinates in degrees (rotations) or cm, over every mesh point; GRF and moments over the
/// interval starts (where the controls and path constraints live). GRF % is of the component's
/// largest |value|.
TrialRmsd calc_trial_rmsd(const problem::TrialSolution& solution, const model::ModelSpec& spec,
                          const model::CoordinateGroups& groups, double body_weight);

}  // namespace sprintsim::analysis
