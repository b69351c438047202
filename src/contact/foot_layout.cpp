#include "sprintsim/contact/foot_layout.hpp"

#include <tinyxml2.h>

#include <iomanip>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::contact {

FootLayout default_foot_layout(const std::string& side) {
  if (side != "r" && side != "l") throw InputError("foot side '" + side + "', expected r or l");
  const double s = side == "r" ? 1.0 : -1.0;
  FootLayout L;
  // name, body, centre (x, y, z right-foot), box half-widths in x and z.
  struct Row {
    const char* name;
    const char* body;
    double x, y, z, lx, ux, lz, uz;
  };
  const Row rows[] = {
      {"s1", "toes", 0.040, -0.010, -0.020, 0.000, 0.080, -0.040, -0.001},
      {"s2", "toes", 0.040, -0.010, 0.030, 0.000, 0.080, 0.001, 0.060},
      {"s3", "calcn", 0.030, -0.010, -0.005, -0.010, 0.070, -0.040, 0.010},
      {"s4", "calcn", 0.030, -0.010, 0.030, -0.010, 0.070, 0.011, 0.060},
      {"s5", "calcn", 0.130, -0.010, -0.020, 0.071, 0.200, -0.050, 0.000},
      {"s6", "calcn", 0.130, -0.010, 0.040, 0.071, 0.200, 0.001, 0.070},
  };
  for (const Row& r : rows) {
    ContactSphereSpec c;
    c.name = r.name;
    c.body = std::string(r.body) + "_" + side;
    c.location = {r.x, r.y, s * r.z};
    // The vertical bound: up to the segment origin, down by spike and sole height.
    c.lower = {r.lx, -0.05, s > 0 ? r.lz : -r.uz};
    c.upper = {r.ux, 0.0, s > 0 ? r.uz : -r.lz};
    L.spheres.push_back(c);
  }
  return L;
}

void check_foot_layout(const FootLayout& L) {
  const std::string where_ = L.file.empty() ? "contact layout" : L.file;
  static const char* axis = "xyz";
  for (const auto& c : L.spheres) {
    for (int k = 0; k < 3; ++k) {
      if (!(c.lower[k] <= c.upper[k]))
        throw InputError(where_ + ": sphere '" + c.name + "': lower bound " + std::to_string(c.lower[k]) + " of " +
                         axis[k] + " exceeds its upper bound " + std::to_string(c.upper[k]));
      if (c.location[k] < c.lower[k] || c.location[k] > c.upper[k]) {
        std::ostringstream m;
        m << where_ << ": sphere '" << c.name << "' " << axis[k] << " = " << c.location[k] << " m lies outside its bounds ["
          << c.lower[k] << ", " << c.upper[k] << "]";
        throw InputError(m.str());
      }
    }
  }
  for (size_t i = 0; i < L.spheres.size(); ++i)
    for (size_t j = i + 1; j < L.spheres.size(); ++j) {
      const auto &a = L.spheres[i], &b = L.spheres[j];
      if (a.body != b.body) continue;
      bool overlap = true;
      for (int k : {0, 2}) overlap &= a.lower[k] < b.upper[k] && b.lower[k] < a.upper[k];
      if (overlap)
        throw InputError(where_ + ": the position boxes of spheres '" + a.name + "' and '" + b.name +
                         "' overlap in x and z; expected disjoint boxes so that their centres stay apart");
    }
  for (const auto* v : {&L.stiffness, &L.dissipation}) {
    const char* n = v == &L.stiffness ? "stiffness" : "dissipation";
    if (!(v->value > 0) || v->value < v->lower || v->value > v->upper)
      throw InputError(where_ + ": " + n + " " + std::to_string(v->value) + " outside its bounds [" +
                       std::to_string(v->lower) + ", " + std::to_string(v->upper) + "] or not positive");
  }
  if (!(L.params.radius > 0)) throw InputError(where_ + ": sphere radius must be > 0");
}

namespace {
using El = const tinyxml2::XMLElement;
std::string at(const std::string& f, El* e) { return where(f, e ? e->GetLineNum() : 0); }
double num(const std::string& f, El* parent, const char* tag, double fallback, bool required = false) {
  El* e = parent->FirstChildElement(tag);
  if (!e || !e->GetText()) {
    if (required) throw InputError(at(f, parent) + ": <" + parent->Name() + "> has no <" + tag + ">, expected one");
    return fallback;
  }
  return text::parse_double(e->GetText(), at(f, e), std::string("<") + tag + ">");
}
Eigen::Vector3d vec(const std::string& f, El* parent, const char* tag) {
  El* e = parent->FirstChildElement(tag);
  if (!e || !e->GetText())
    throw InputError(at(f, parent) + ": <" + parent->Name() + "> has no <" + tag + ">, expected three numbers");
  const auto v = text::parse_doubles(e->GetText(), at(f, e), std::string("<") + tag + ">", 3);
  return {v[0], v[1], v[2]};
}
BoundedValue bounded(const std::string& f, El* root, const char* tag, BoundedValue fallback) {
  El* e = root->FirstChildElement(tag);
  if (!e) return fallback;
  return {num(f, e, "value", fallback.value, true), num(f, e, "lower", fallback.lower), num(f, e, "upper", fallback.upper)};
}
}  // namespace

FootLayout read_foot_layout(const std::string& path) {
  const std::string content = text::read_file(path, "contact layout file");
  tinyxml2::XMLDocument doc;
  const auto rc = doc.Parse(content.data(), content.size());
  if (rc != tinyxml2::XML_SUCCESS)
    throw InputError(where(path, doc.ErrorLineNum()) + ": malformed XML (" + doc.ErrorName() + ")");
  El* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "ContactLayout")
    throw InputError(where(path, root ? root->GetLineNum() : 1) + ": root element is <" +
                     std::string(root ? root->Name() : "") + ">, expected <ContactLayout>");
  FootLayout L;
  L.file = path;
  L.params.radius = num(path, root, "radius", L.params.radius);
  L.params.static_friction = num(path, root, "static_friction", L.params.static_friction);
  L.params.dynamic_friction = num(path, root, "dynamic_friction", L.params.dynamic_friction);
  L.params.viscous_friction = num(path, root, "viscous_friction", L.params.viscous_friction);
  L.params.transition_velocity = num(path, root, "transition_velocity", L.params.transition_velocity);
  L.params.friction_smoothing = num(path, root, "friction_smoothing", L.params.friction_smoothing);
  if (!(L.params.friction_smoothing >= 0))
    throw InputError(path + ": <friction_smoothing> " + std::to_string(L.params.friction_smoothing) +
                     ", expected >= 0 (0: Simbody's exact friction law)");
  L.stiffness = bounded(path, root, "stiffness", L.stiffness);
  L.dissipation = bounded(path, root, "dissipation", L.dissipation);
  for (El* s = root->FirstChildElement("Sphere"); s; s = s->NextSiblingElement("Sphere")) {
    ContactSphereSpec c;
    c.name = s->Attribute("name") ? s->Attribute("name") : "";
    c.body = s->Attribute("body") ? s->Attribute("body") : "";
    if (c.name.empty() || c.body.empty())
      throw InputError(at(path, s) + ": <Sphere> needs name=\"...\" and body=\"...\" attributes");
    c.location = vec(path, s, "location");
    c.lower = vec(path, s, "lower");
    c.upper = vec(path, s, "upper");
    L.spheres.push_back(c);
  }
  if (L.spheres.empty()) throw InputError(path + ": no <Sphere> elements, expected at least one");
  check_foot_layout(L);
  return L;
}

void write_foot_layout(const std::string& path, const FootLayout& L) {
  std::ostringstream o;
  o << std::setprecision(12);
  auto v3 = [&](const Eigen::Vector3d& v) { o << v[0] << " " << v[1] << " " << v[2]; };
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ContactLayout>\n";
  o << "  <radius>" << L.params.radius << "</radius>\n";
  o << "  <static_friction>" << L.params.static_friction << "</static_friction>\n";
  o << "  <dynamic_friction>" << L.params.dynamic_friction << "</dynamic_friction>\n";
  o << "  <viscous_friction>" << L.params.viscous_friction << "</viscous_friction>\n";
  o << "  <transition_velocity>" << L.params.transition_velocity << "</transition_velocity>\n";
  if (L.params.friction_smoothing > 0) o << "  <friction_smoothing>" << L.params.friction_smoothing << "</friction_smoothing>\n";
  for (const auto* b : {&L.stiffness, &L.dissipation})
    o << "  <" << (b == &L.stiffness ? "stiffness" : "dissipation") << "><value>" << b->value << "</value><lower>"
      << b->lower << "</lower><upper>" << b->upper << "</upper></" << (b == &L.stiffness ? "stiffness" : "dissipation")
      << ">\n";
  for (const auto& c : L.spheres) {
    o << "  <Sphere name=\"" << c.name << "\" body=\"" << c.body << "\">\n    <location>";
    v3(c.location);
    o << "</location>\n    <lower>";
    v3(c.lower);
    o << "</lower>\n    <upper>";
    v3(c.upper);
    o << "</upper>\n  </Sphere>\n";
  }
  o << "</ContactLayout>\n";
  text::write_file_atomic(path, o.str());
}

}  // namespace sprintsim::contact
