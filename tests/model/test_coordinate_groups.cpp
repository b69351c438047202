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
