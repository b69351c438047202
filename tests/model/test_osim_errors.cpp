#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/model/model.hpp"
#include "support/support.hpp"

using namespace sprintsim;

namespace {
std::string bundled() {
  std::ifstream in(test::source_path("data/models/sprintsim_demo.osim"));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("the bundled model imports", "[unit]") {
  const auto spec = model::read_osim(test::source_path("data/models/sprintsim_demo.osim"));
  CHECK(spec.coordinates.size() == 18);
  CHECK(spec.bodies.size() == 8);
  CHECK(spec.total_mass() == Approx(70.2));
  CHECK(spec.markers.size() == 25);
  CHECK(spec.find_coordinate("knee_angle_r") >= 0);
}

TEST_CASE("a truncated .osim gives one clear error with a line", "[unit]") {
  const std::string xml = bundled();
  const std::string cut = xml.substr(0, xml.size() / 2);
  try {
    model::read_osim_string(cut, "truncated.osim");
    FAIL("no throw");
  } catch (const InputError& e) {
    const std::string m = e.what();
    CHECK(m.find("truncated.osim:") == 0);
    CHECK(m.find("malformed XML") != std::string::npos);
  }
}

TEST_CASE("a joint naming a missing body is refused", "[unit]") {
  std::string xml = bundled();
  const auto p = xml.find("<socket_parent>/bodyset/femur_r</socket_parent>");
  REQUIRE(p != std::string::npos);
  xml.replace(p, std::string("<socket_parent>/bodyset/femur_r</socket_parent>").size(),
              "<socket_parent>/bodyset/femurr_r</socket_parent>");
  CHECK_THROWS_WITH(model::read_osim_string(xml, "bad.osim"),
                    Catch::Contains("bad.osim:") && Catch::Contains("names body 'femurr_r', which the model does not have") &&
                        Catch::Contains("did you mean 'femur_r'"));
}

TEST_CASE("unknown components are listed in one warning, not dropped silently", "[unit]") {
  std::string xml = bundled();
  const auto p = xml.find("<MarkerSet");
  xml.insert(p, "<ForceSet><objects><CoordinateActuator name=\"reserve_x\"/><PointActuator name=\"pa\"/></objects></ForceSet>");
  const auto spec = model::read_osim_string(xml, "extra.osim");
  REQUIRE(!spec.warnings.empty());
  CHECK(spec.warnings[0].find("CoordinateActuator 'reserve_x'") != std::string::npos);
  CHECK(spec.warnings[0].find("PointActuator 'pa'") != std::string::npos);
}

TEST_CASE("unsupported joint types and functions are refused by name", "[unit]") {
  std::string xml = bundled();
  const auto p = xml.find("<PinJoint name=\"ankle_r\">");
  REQUIRE(p != std::string::npos);
  std::string bad = xml;
  bad.replace(p, 9, "<EllipsoidJoint");
  const auto q = bad.find("</PinJoint>", p);
  bad.replace(q, 11, "</EllipsoidJoint>");
  CHECK_THROWS_WITH(model::read_osim_string(bad, "e.osim"), Catch::Contains("is a EllipsoidJoint"));
}

TEST_CASE("masses, inertias and default values must be finite and physical", "[unit]") {
  const std::string xml = bundled();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = xml;
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
  };
  for (const char* m : {"nan", "inf", "1e308", "-3", "0"})
    CHECK_THROWS_WITH(model::read_osim_string(with("<mass>11.0</mass>", std::string("<mass>") + m + "</mass>"), "m.osim"),
                      Catch::Contains("m.osim:") && (Catch::Contains("expected a mass in [1e-9, 1e6] kg") ||
                                                     Catch::Contains("expected a finite number") ||
                                                     Catch::Contains("magnitude at most 1e9")));
  const std::string inertia = "<inertia>0.1 0.09 0.06 0 0 0</inertia>";
  CHECK_THROWS_WITH(model::read_osim_string(with(inertia, "<inertia>-0.1 0.09 0.06 0 0 0</inertia>"), "m.osim"),
                    Catch::Contains("body 'pelvis' has inertia") && Catch::Contains("expected a positive definite"));
  {  // a lab model's rounded inertia that no rigid body has: read, with a warning naming it
    const auto spec = model::read_osim_string(with(inertia, "<inertia>0.01 0.01 1 0 0 0</inertia>"), "m.osim");
    bool warned = false;
    for (const auto& w : spec.warnings) warned |= w.find("m.osim:") != std::string::npos && w.find("triangle inequality") != std::string::npos;
    CHECK(warned);
  }
  CHECK_THROWS_WITH(model::read_osim_string(with(inertia, "<inertia>0.1 0.09 0.06 0.5 0 0</inertia>"), "m.osim"),
                    Catch::Contains("expected a positive definite"));
  CHECK_THROWS_WITH(model::read_osim_string(with(inertia, "<inertia>0.1 nan 0.06 0 0 0</inertia>"), "m.osim"),
                    Catch::Contains("found 'nan', expected a finite number"));
  CHECK_THROWS_WITH(model::read_osim_string(with("<default_value>0</default_value>", "<default_value>nan</default_value>"),
                                            "m.osim"),
                    Catch::Contains("m.osim:17: <default_value>: found 'nan', expected a finite number"));
}
