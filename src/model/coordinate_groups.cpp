#include "sprintsim/model/coordinate_groups.hpp"

#include <algorithm>
#include <limits>

namespace sprintsim::model {

const char* segment_group_name(SegmentGroup g) {
  switch (g) {
    case SegmentGroup::Pelvis: return "pelvis";
    case SegmentGroup::Trunk: return "trunk";
    case SegmentGroup::Thigh: return "thighs";
    case SegmentGroup::Shank: return "shanks";
    case SegmentGroup::Foot: return "feet";
    default: return "other";
  }
}

CoordinateGroups find_coordinate_groups(const Multibody& model) {
  const ModelSpec& spec = model.spec();
  const auto nb = static_cast<int>(spec.bodies.size());
  CoordinateGroups out;
  out.group.assign(spec.coordinates.size(), CoordinateGroup::LowerLimb);
  out.mtp.assign(spec.coordinates.size(), false);
  if (spec.joints.empty()) return out;
  const int root = spec.joints.front().child;  // joints are parents before children
  // Each body's branch (the root body's child it hangs from) and depth below the root body.
  std::vector<int> branch(static_cast<size_t>(nb), -1), depth(static_cast<size_t>(nb), 0);
  std::vector<bool> leaf(static_cast<size_t>(nb), true);
  for (const auto& j : spec.joints) {
    if (j.parent >= 0) leaf[static_cast<size_t>(j.parent)] = false;
    if (j.child == root || j.parent < 0) continue;
    const auto c = static_cast<size_t>(j.child);
    if (j.parent == root) {
      branch[c] = j.child, depth[c] = 1;
    } else {
      branch[c] = branch[static_cast<size_t>(j.parent)], depth[c] = depth[static_cast<size_t>(j.parent)] + 1;
    }
  }
  Eigen::VectorXd q0(model.nq());
  for (int c = 0; c < model.nq(); ++c) q0[c] = spec.coordinates[static_cast<size_t>(c)].default_value;
  const auto poses = model.calc_body_poses(q0);
  const double y_root = poses[static_cast<size_t>(root)].p.y();
  double y_lowest = y_root;
  std::vector<double> branch_lowest(static_cast<size_t>(nb), std::numeric_limits<double>::infinity());
  for (int b = 0; b < nb; ++b) {
    const double y = poses[static_cast<size_t>(b)].p.y();
    y_lowest = std::min(y_lowest, y);
    if (branch[static_cast<size_t>(b)] >= 0) {
      auto& low = branch_lowest[static_cast<size_t>(branch[static_cast<size_t>(b)])];
      low = std::min(low, y);
    }
  }
  const double leg_level = y_root - 0.5 * (y_root - y_lowest);
  out.segment.assign(static_cast<size_t>(nb), SegmentGroup::Other);
  out.segment[static_cast<size_t>(root)] = SegmentGroup::Pelvis;
  double trunk_mass = -1;
  for (int b = 0; b < nb; ++b) {
    const auto bi = static_cast<size_t>(b);
    if (branch[bi] < 0) continue;
    if (branch_lowest[static_cast<size_t>(branch[bi])] < leg_level)
      out.segment[bi] = depth[bi] == 1 ? SegmentGroup::Thigh : depth[bi] == 2 ? SegmentGroup::Shank : SegmentGroup::Foot;
    else
      out.segment[bi] = SegmentGroup::Trunk;
  }
  for (int b = 0; b < nb; ++b)  // the trunk branch's first body with the most mass below it
    if (out.segment[static_cast<size_t>(b)] == SegmentGroup::Trunk && depth[static_cast<size_t>(b)] == 1) {
      double m = 0;
      for (int d = 0; d < nb; ++d)
        if (branch[static_cast<size_t>(d)] == b) m += spec.bodies[static_cast<size_t>(d)].mass;
      if (m > trunk_mass) trunk_mass = m, out.trunk_body = b;
    }
  for (const auto& j : spec.joints) {
    const auto c = static_cast<size_t>(j.child);
    for (const int k : j.coordinates) {
      const auto ki = static_cast<size_t>(k);
      if (j.child == root) {
        out.group[ki] = spec.coordinates[ki].motion == MotionType::Translational ? CoordinateGroup::PelvisTranslation
                                                                                  : CoordinateGroup::PelvisRotation;
        continue;
      }
      if (branch[c] < 0) {  // a second tree on the ground (no branch of the root body): not a limb
        out.group[ki] = CoordinateGroup::Trunk;
        continue;
      }
      const bool leg = branch_lowest[static_cast<size_t>(branch[c])] < leg_level;
      if (leg) {
        out.group[ki] = CoordinateGroup::LowerLimb;
        out.mtp[ki] = depth[c] == 5 && leaf[c];
      } else {
        out.group[ki] = depth[c] == 1 ? CoordinateGroup::Trunk : CoordinateGroup::UpperLimb;
      }
    }
  }
  return out;
}

}  // namespace sprintsim::model
