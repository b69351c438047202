#pragma once
/// Which part of the body each coordinate moves, from the model's kinematic tree
/// (docs/theory.md, "Coordinate groups"): the tables of RMSD by category (the paper's
/// Tables 1–3) and the MTP rules read these, never the coordinates' names.
#include <vector>

#include "sprintsim/model/multibody.hpp"

namespace sprintsim::model {

enum class CoordinateGroup { PelvisRotation, PelvisTranslation, Trunk, UpperLimb, LowerLimb };
enum class SegmentGroup { Pelvis, Trunk, Thigh, Shank, Foot, Other };
/// "pelvis", "trunk", "thighs", "shanks", "feet", "other".
const char* segment_group_name(SegmentGroup g);

struct CoordinateGroups {
  std::vector<CoordinateGroup> group;  ///< per coordinate, model order
  /// Per coordinate: it belongs to a leg's fifth joint (hip, knee, ankle, subtalar, MTP),
  /// whose child is a leaf of the tree — the toes of a gait2392-type foot.
  std::vector<bool> mtp;
  /// Per body (model order), the segment group its mass belongs to: the root body is Pelvis; in
  /// a leg branch the first body is Thigh, the second Shank, deeper ones Foot; every body of
  /// another branch of the root body is Trunk (torso, head, arms); bodies on no branch Other.
  std::vector<SegmentGroup> segment;
  int trunk_body = -1;  ///< the first body of the (heaviest) trunk branch: the torso, -1 if none
};

/// The root joint's coordinates are the pelvis. Every other coordinate belongs to the branch
/// of the tree hanging from the root body that holds its joint: a branch reaching lower than
/// half-way from the root body's origin to the lowest body origin at the default pose is a
/// leg (its coordinates LowerLimb); any other branch is the trunk: the joints whose child is
/// the branch's first body are Trunk, deeper ones UpperLimb.
CoordinateGroups find_coordinate_groups(const Multibody& model);

}  // namespace sprintsim::model
