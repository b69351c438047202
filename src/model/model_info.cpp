#include "sprintsim/model/model_info.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace sprintsim::model {

std::string json_escape(const std::string& s) {
  std::ostringstream o;
  o << '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': o << "\\\""; break;
      case '\\': o << "\\\\"; break;
      case '\n': o << "\\n"; break;
      case '\t': o << "\\t"; break;
      default:
        if (c < 0x20) o << "\\u" << std::hex << std::setw(4) << std::setfill('0') << static_cast<int>(c) << std::dec;
        else o << c;
    }
  }
  o << '"';
  return o.str();
}

namespace {
const char* motion_name(MotionType m) {
  return m == MotionType::Translational ? "translational" : (m == MotionType::Coupled ? "coupled" : "rotational");
}
std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream o;
  o << std::setprecision(12) << v;
  return o.str();
}
}  // namespace

std::string model_summary_json(const ModelSpec& s) {
  std::ostringstream o;
  o << "{\"name\":" << json_escape(s.name) << ",\"file\":" << json_escape(s.file)
    << ",\"document_version\":" << s.document_version << ",\"total_mass\":" << num(s.total_mass())
    << ",\"gravity\":[" << num(s.gravity[0]) << "," << num(s.gravity[1]) << "," << num(s.gravity[2]) << "]";
  o << ",\"num_coordinates\":" << s.coordinates.size() << ",\"coordinates\":[";
  for (size_t i = 0; i < s.coordinates.size(); ++i) {
    const auto& c = s.coordinates[i];
    o << (i ? "," : "") << "{\"name\":" << json_escape(c.name) << ",\"joint\":" << json_escape(s.joints[c.joint].name)
      << ",\"default\":" << num(c.default_value) << ",\"range\":[" << num(c.range_min) << "," << num(c.range_max)
      << "],\"locked\":" << (c.locked ? "true" : "false") << ",\"clamped\":" << (c.clamped ? "true" : "false")
      << ",\"motion\":\"" << motion_name(c.motion) << "\"}";
  }
  o << "],\"num_bodies\":" << s.bodies.size() << ",\"bodies\":[";
  for (size_t i = 0; i < s.bodies.size(); ++i) {
    const auto& b = s.bodies[i];
    const auto& j = s.joints[b.joint];
    o << (i ? "," : "") << "{\"name\":" << json_escape(b.name) << ",\"mass\":" << num(b.mass)
      << ",\"parent\":" << json_escape(j.parent == kGround ? "ground" : s.bodies[j.parent].name)
      << ",\"joint\":" << json_escape(j.name) << ",\"joint_type\":" << json_escape(j.type) << "}";
  }
  o << "],\"num_muscles\":" << s.muscles.size() << ",\"muscles\":[";
  for (size_t i = 0; i < s.muscles.size(); ++i) o << (i ? "," : "") << json_escape(s.muscles[i].name);
  o << "],\"num_markers\":" << s.markers.size() << ",\"markers\":[";
  for (size_t i = 0; i < s.markers.size(); ++i) o << (i ? "," : "") << json_escape(s.markers[i].name);
  o << "],\"contact_forces\":[";
  for (size_t i = 0; i < s.contact_forces.size(); ++i)
    o << (i ? "," : "") << "{\"name\":" << json_escape(s.contact_forces[i].name) << ",\"type\":"
      << json_escape(s.contact_forces[i].type) << "}";
  o << "],\"warnings\":[";
  for (size_t i = 0; i < s.warnings.size(); ++i) o << (i ? "," : "") << json_escape(s.warnings[i]);
  o << "]}";
  return o.str();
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
