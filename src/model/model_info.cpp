#include "sprintsim/model/model_info.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <iomanip>
#include <sstream>

namespace sprintsim::model {

namespace {
const char* motion_name(MotionType m) {
  return m == MotionType::Translational ? "translational" : (m == MotionType::Coupled ? "coupled" : "rotational");
}
}  // namespace

std::string model_summary_json(const ModelSpec& s) {
  using nlohmann::ordered_json;
  auto num = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  ordered_json o;
  o["name"] = s.name;
  o["file"] = s.file;
  o["document_version"] = s.document_version;
  o["total_mass"] = num(s.total_mass());
  o["gravity"] = {num(s.gravity[0]), num(s.gravity[1]), num(s.gravity[2])};
  o["num_coordinates"] = s.coordinates.size();
  o["coordinates"] = ordered_json::array();
  for (const auto& c : s.coordinates)
    o["coordinates"].push_back({{"name", c.name}, {"joint", s.joints[c.joint].name}, {"default", num(c.default_value)},
                                {"range", {num(c.range_min), num(c.range_max)}}, {"locked", c.locked},
                                {"clamped", c.clamped}, {"motion", motion_name(c.motion)}});
  o["num_bodies"] = s.bodies.size();
  o["bodies"] = ordered_json::array();
  for (const auto& b : s.bodies) {
    const auto& j = s.joints[b.joint];
    o["bodies"].push_back({{"name", b.name}, {"mass", num(b.mass)},
                           {"parent", j.parent == kGround ? std::string("ground") : s.bodies[j.parent].name},
                           {"joint", j.name}, {"joint_type", j.type}});
  }
  o["num_muscles"] = s.muscles.size();
  o["muscles"] = ordered_json::array();
  for (const auto& m : s.muscles) o["muscles"].push_back(m.name);
  o["num_markers"] = s.markers.size();
  o["markers"] = ordered_json::array();
  for (const auto& m : s.markers) o["markers"].push_back(m.name);
  o["contact_forces"] = ordered_json::array();
  for (const auto& f : s.contact_forces) o["contact_forces"].push_back({{"name", f.name}, {"type", f.type}});
  o["warnings"] = s.warnings;
  // Invalid UTF-8 in a name (a hand-edited model) is replaced, never an exception.
  return o.dump(-1, ' ', false, ordered_json::error_handler_t::replace);
}

std::string model_summary_text(const ModelSpec& s) {
  std::ostringstream o;
  o << "model " << s.name << " (" << s.file << ", OpenSim document version " << s.document_version << ")\n";
  o << std::fixed << std::setprecision(3);
  o << "  total mass " << s.total_mass() << " kg, " << s.bodies.size() << " bodies, " << s.coordinates.size()
    << " coordinates, " << s.muscles.size() << " muscles, " << s.markers.size() << " markers, "
    << s.contact_forces.size() << " contact forces\n";
  o << "  coordinates (model order):\n";
  for (const auto& c : s.coordinates) {
    const bool rot = c.motion != MotionType::Translational;
    const double k = rot ? 180.0 / M_PI : 1.0;
    o << "    " << std::left << std::setw(20) << c.name << std::right << " " << std::setw(9) << c.range_min * k
      << " .. " << std::setw(9) << c.range_max * k << (rot ? " deg" : " m  ") << "  default " << std::setw(8)
      << c.default_value * k << (c.locked ? "  locked" : "") << (c.clamped ? "  clamped" : "") << "  ("
      << s.joints[c.joint].name << ")\n";
  }
  o << "  bodies:\n";
  for (const auto& b : s.bodies) {
    const auto& j = s.joints[b.joint];
    o << "    " << std::left << std::setw(12) << b.name << std::right << std::setw(9) << b.mass << " kg  joint "
      << j.name << " (" << j.type << ") to " << (j.parent == kGround ? "ground" : s.bodies[j.parent].name) << "\n";
  }
  for (const auto& w : s.warnings) o << "  warning: " << w << "\n";
  return o.str();
}

}  // namespace sprintsim::model
