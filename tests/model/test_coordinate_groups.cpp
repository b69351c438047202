// Coordinate groups from the kinematic tree: on the bundled 37-DOF sprinter they agree with
// the names the paper's tables use (pelvis, lumbar, arms, legs, MTP), found without the names.
#include <catch2/catch.hpp>

#include <string>

#include "sprintsim/model/coordinate_groups.hpp"
#include "sprintsim/model/model.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using model::CoordinateGroup;

namespace {
CoordinateGroup by_name(const std::string& n, bool translational) {
  if (n.rfind("pelvis_", 0) == 0) return translational ? CoordinateGroup::PelvisTranslation : CoordinateGroup::PelvisRotation;
  if (n.rfind("lumbar", 0) == 0) return CoordinateGroup::Trunk;
  for (const char* u : {"arm", "elbow", "pro_sup", "wrist"})
    if (n.find(u) != std::string::npos) return CoordinateGroup::UpperLimb;
  return CoordinateGroup::LowerLimb;
}
}  // namespace

TEST_CASE("coordinate groups come from the tree: the bundled sprinter", "[unit]") {
  for (const char* file : {"data/models/sprintsim_sprinter.osim", "data/models/sprintsim_demo.osim"}) {
    const model::Multibody mb(model::read_osim(test::source_path(file)));
    const auto& spec = mb.spec();
    const auto g = model::find_coordinate_groups(mb);
    REQUIRE(g.group.size() == spec.coordinates.size());
    int mtps = 0;
    for (size_t c = 0; c < spec.coordinates.size(); ++c) {
      const auto& co = spec.coordinates[c];
      INFO(file << ": " << co.name);
      CHECK(g.group[c] == by_name(co.name, co.motion == model::MotionType::Translational));
      CHECK(g.mtp[c] == (co.name.rfind("mtp_angle", 0) == 0));
      mtps += g.mtp[c];
    }
    if (std::string(file).find("sprinter") != std::string::npos) CHECK(mtps == 2);
  }
}

TEST_CASE("segment groups come from the tree: pelvis, trunk with arms, thighs, shanks, feet", "[unit]") {
  const model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_sprinter.osim")));
  const auto& spec = mb.spec();
  const auto g = model::find_coordinate_groups(mb);
  REQUIRE(g.segment.size() == spec.bodies.size());
  auto group_of = [&](const std::string& body) {
    const int b = spec.find_body(body);
    REQUIRE(b >= 0);
    return std::string(model::segment_group_name(g.segment[static_cast<size_t>(b)]));
  };
  CHECK(group_of("pelvis") == "pelvis");
  for (const char* side : {"_r", "_l"}) {
    const std::string s = side;
    CHECK(group_of("femur" + s) == "thighs");
    CHECK(group_of("tibia" + s) == "shanks");
    for (const char* f : {"talus", "calcn", "toes"}) CHECK(group_of(f + s) == "feet");
    for (const char* a : {"humerus", "ulna", "radius", "hand"}) CHECK(group_of(a + s) == "trunk");
  }
  CHECK(group_of("torso") == "trunk");
  REQUIRE(g.trunk_body >= 0);
  CHECK(spec.bodies[static_cast<size_t>(g.trunk_body)].name == "torso");
}
