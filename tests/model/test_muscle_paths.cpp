#include <catch2/catch.hpp>

#include <fstream>
#include <random>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/model/muscle_paths.hpp"
#include "support/support.hpp"

using namespace sprintsim;
using Eigen::VectorXd;

namespace {
// The bundled model with three muscles added: a plain two-joint path, one with
// a ConditionalPathPoint and one with a MovingPathPoint on the knee.
std::string muscled_model() {
  std::ifstream in(test::source_path("data/models/sprintsim_demo.osim"));
  std::stringstream s;
  s << in.rdbuf();
  std::string xml = s.str();
  const std::string forces = R"(<ForceSet><objects>
<Thelen2003Muscle name="rect_fem_r"><max_isometric_force>1200</max_isometric_force><optimal_fiber_length>0.08</optimal_fiber_length>
<tendon_slack_length>0.35</tendon_slack_length><pennation_angle_at_optimal>0.087</pennation_angle_at_optimal>
<GeometryPath><PathPointSet><objects>
<PathPoint name="p1"><socket_parent_frame>/bodyset/pelvis</socket_parent_frame><location>-0.03 -0.03 0.1</location></PathPoint>
<PathPoint name="p2"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame><location>0.04 -0.40 0.0</location></PathPoint>
<PathPoint name="p3"><socket_parent_frame>/bodyset/tibia_r</socket_parent_frame><location>0.06 -0.05 0.0</location></PathPoint>
</objects></PathPointSet></GeometryPath></Thelen2003Muscle>
<Thelen2003Muscle name="cond_r"><max_isometric_force>800</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>
<tendon_slack_length>0.3</tendon_slack_length><pennation_angle_at_optimal>0</pennation_angle_at_optimal>
<GeometryPath><PathPointSet><objects>
<PathPoint name="a"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame><location>-0.02 -0.1 0.0</location></PathPoint>
<ConditionalPathPoint name="b"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame><location>-0.03 -0.38 0.0</location>
<range>-2.5 -0.8</range><socket_coordinate>/jointset/knee_r/knee_angle_r</socket_coordinate></ConditionalPathPoint>
<PathPoint name="c"><socket_parent_frame>/bodyset/tibia_r</socket_parent_frame><location>-0.03 -0.06 0.0</location></PathPoint>
</objects></PathPointSet></GeometryPath></Thelen2003Muscle>
<Thelen2003Muscle name="moving_r"><max_isometric_force>900</max_isometric_force><optimal_fiber_length>0.09</optimal_fiber_length>
<tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0.05</pennation_angle_at_optimal>
<GeometryPath><PathPointSet><objects>
<PathPoint name="a"><socket_parent_frame>/bodyset/femur_r</socket_parent_frame><location>0.03 -0.2 0.02</location></PathPoint>
<MovingPathPoint name="b"><socket_parent_frame>/bodyset/tibia_r</socket_parent_frame>
<x_location><SimmSpline><x>-2.1 -1.0 0 0.2</x><y>0.01 0.03 0.04 0.035</y></SimmSpline></x_location>
<socket_x_coordinate>/jointset/knee_r/knee_angle_r</socket_x_coordinate>
<y_location><Constant><value>0.02</value></Constant></y_location>
<z_location><Constant><value>0.0</value></Constant></z_location></MovingPathPoint>
</objects></PathPointSet></GeometryPath></Thelen2003Muscle>
</objects></ForceSet>)";
  xml.insert(xml.find("<MarkerSet"), forces);
  return xml;
}
}  // namespace

TEST_CASE("muscle lengths and moment arms: r = -dL/dq agrees with differences", "[derivative]") {
  model::Multibody mb(model::read_osim_string(muscled_model(), "muscled.osim"));
  REQUIRE(mb.spec().muscles.size() == 3);
  std::mt19937 rng(12);
  const int knee = mb.spec().find_coordinate("knee_angle_r");
  for (int k = 0; k < 20; ++k) {
    auto s = test::random_state(mb.default_q(), rng, 0.6, 2.0, 0);
    // keep clear of the conditional point's switch at knee = −0.8, where L has a kink
    if (std::abs(s.q[knee] + 0.8) < 0.02) continue;
    const auto g = model::calc_muscle_paths(mb, s.q, s.v);
    const auto L = [&](const VectorXd& q) -> VectorXd { return model::calc_muscle_paths(mb, q, s.v, false).length; };
    CHECK(test::relative_error(g.moment_arms, -test::central_difference(L, s.q)) < 1e-7);
    // Lengthening speed = dL/dt along q + v t.
    const auto Lt = [&](const VectorXd& t) -> VectorXd { return L(s.q + s.v * t[0]); };
    CHECK(test::relative_error(g.speed, test::central_difference(Lt, VectorXd::Zero(1))) < 1e-7);
  }
}

TEST_CASE("conditional points switch with their coordinate; spanned coordinates from the geometry", "[unit]") {
  model::Multibody mb(model::read_osim_string(muscled_model(), "muscled.osim"));
  const auto& spec = mb.spec();
  VectorXd q = VectorXd::Zero(mb.nq());
  const int knee = spec.find_coordinate("knee_angle_r");
  q[knee] = -1.5;  // point b active
  const double bent = model::calc_muscle_paths(mb, q, {}, false).length[1];
  const auto poses = mb.calc_body_poses(q);
  const Eigen::Vector3d a = poses[spec.find_body("femur_r")] * Eigen::Vector3d(-0.02, -0.1, 0.0);
  const Eigen::Vector3d b = poses[spec.find_body("femur_r")] * Eigen::Vector3d(-0.03, -0.38, 0.0);
  const Eigen::Vector3d c = poses[spec.find_body("tibia_r")] * Eigen::Vector3d(-0.03, -0.06, 0.0);
  CHECK(bent == Approx((b - a).norm() + (c - b).norm()).epsilon(1e-12));
  q[knee] = -0.2;  // inactive
  const auto poses2 = mb.calc_body_poses(q);
  const Eigen::Vector3d a2 = poses2[spec.find_body("femur_r")] * Eigen::Vector3d(-0.02, -0.1, 0.0);
  const Eigen::Vector3d c2 = poses2[spec.find_body("tibia_r")] * Eigen::Vector3d(-0.03, -0.06, 0.0);
  CHECK(model::calc_muscle_paths(mb, q, {}, false).length[1] == Approx((c2 - a2).norm()).epsilon(1e-12));
  const auto span = model::find_spanned_coordinates(spec, 0);
  std::vector<std::string> names;
  for (int i : span) names.push_back(spec.coordinates[i].name);
  CHECK(names == std::vector<std::string>{"hip_flexion_r", "hip_adduction_r", "hip_rotation_r", "knee_angle_r"});
  const auto span2 = model::find_spanned_coordinates(spec, 2);
  REQUIRE(span2.size() == 1);
  CHECK(spec.coordinates[span2[0]].name == "knee_angle_r");
}

TEST_CASE("bad muscle input names the muscle and the field", "[unit]") {
  std::string xml = muscled_model();
  std::string bad = xml;
  bad.replace(bad.find("<optimal_fiber_length>0.1</optimal_fiber_length>"), 48,
              "<optimal_fiber_length>0</optimal_fiber_length>");
  // The reader refuses them, with the line (check_muscle_parameters is the guard for built specs).
  CHECK_THROWS_WITH(model::read_osim_string(bad, "m.osim"),
                    Catch::Contains("m.osim:") &&
                        Catch::Contains("muscle 'cond_r' has <optimal_fiber_length> 0, expected a value > 0"));
  std::string missing = xml;
  const auto p = missing.find("<max_isometric_force>900</max_isometric_force>");
  missing.erase(p, std::string("<max_isometric_force>900</max_isometric_force>").size());
  CHECK_THROWS_WITH(model::read_osim_string(missing, "m.osim"),
                    Catch::Contains("muscle 'moving_r' has no <max_isometric_force>, expected a value > 0"));
  {  // a spec built or changed in code
    auto spec = model::read_osim_string(xml, "m.osim");
    for (auto& m : spec.muscles)
      if (m.name == "cond_r") m.optimal_fiber_length = 0;
    CHECK_THROWS_WITH(model::check_muscle_parameters(spec),
                      Catch::Contains("muscle 'cond_r': optimal_fiber_length = 0, expected a positive value"));
  }
  std::string body = xml;
  body.replace(body.find("<socket_parent_frame>/bodyset/tibia_r</socket_parent_frame><location>0.06"), 38,
               "<socket_parent_frame>/bodyset/shin_r</socket_parent_frame>");
  CHECK_THROWS_WITH(model::read_osim_string(body, "m.osim"),
                    Catch::Contains("names body 'shin_r'") && Catch::Contains("(muscle 'rect_fem_r', path point 'p3')"));
}
