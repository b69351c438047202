// Reader for OpenSim model files, both the OpenSim 4 layout (JointSet,
// PhysicalOffsetFrames, sockets) and the older 2.x/3.x layout (document
// versions 20000–30000: joints nested in their child body, location_in_parent).
#include <tinyxml2.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/model.hpp"

namespace sprintsim::model {

namespace xml = tinyxml2;

Eigen::Matrix3d rotation_body_xyz(const Eigen::Vector3d& a) {
  return (Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

double ModelSpec::total_mass() const {
  double m = 0;
  for (const auto& b : bodies) m += b.mass;
  return m;
}
int ModelSpec::find_body(const std::string& n) const {
  if (n == "ground") return kGround;
  for (size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].name == n) return static_cast<int>(i);
  return -2;
}
int ModelSpec::find_coordinate(const std::string& n) const {
  for (size_t i = 0; i < coordinates.size(); ++i)
    if (coordinates[i].name == n) return static_cast<int>(i);
  return -1;
}
int ModelSpec::find_marker(const std::string& n) const {
  for (size_t i = 0; i < markers.size(); ++i)
    if (markers[i].name == n) return static_cast<int>(i);
  return -1;
}
std::vector<std::string> ModelSpec::coordinate_names() const {
  std::vector<std::string> out;
  for (const auto& c : coordinates) out.push_back(c.name);
  return out;
}

namespace {

using El = const xml::XMLElement;

struct Reader {
  std::string file;
  ModelSpec spec;
  std::vector<std::string> not_understood;

  std::string at(El* e) const { return where(file, e ? e->GetLineNum() : 0); }

  [[noreturn]] void fail(El* e, const std::string& msg) const {
    throw InputError(at(e) + ": " + msg);
  }

  static El* child(El* e, const char* name) { return e ? e->FirstChildElement(name) : nullptr; }

  El* need(El* e, const char* name, const std::string& owner) const {
    El* c = child(e, name);
    if (!c) fail(e, "<" + owner + "> has no <" + name + ">, expected one");
    return c;
  }

  static std::string text(El* e) {
    if (!e || !e->GetText()) return "";
    return text::trim(e->GetText());
  }

  static std::string name_of(El* e) {
    const char* n = e->Attribute("name");
    return n ? n : "";
  }

  double number(El* e, const std::string& what) const {
    return text::parse_finite(text(e), at(e), what);
  }
  double number_or(El* parent, const char* tag, double fallback) const {
    El* c = child(parent, tag);
    if (!c || text(c).empty()) return fallback;
    return number(c, std::string("<") + tag + ">");
  }
  Eigen::Vector3d vec3(El* e, const std::string& what) const {
    const auto v = text::parse_finite_doubles(text(e), at(e), what, 3);
    return {v[0], v[1], v[2]};
  }
  Eigen::Vector3d vec3_or(El* parent, const char* tag, const Eigen::Vector3d& fallback) const {
    El* c = child(parent, tag);
    if (!c || text(c).empty()) return fallback;
    return vec3(c, std::string("<") + tag + ">");
  }
  bool boolean_or(El* parent, const char* tag, bool fallback) const {
    El* c = child(parent, tag);
    if (!c) return fallback;
    const std::string t = text::lower(text(c));
    if (t == "true" || t == "1") return true;
    if (t == "false" || t == "0") return false;
    fail(c, std::string("<") + tag + ">: found '" + t + "', expected true or false");
  }

  static std::vector<El*> objects(El* set) {
    std::vector<El*> out;
    El* objs = child(set, "objects");
    for (El* e = objs ? objs->FirstChildElement() : nullptr; e; e = e->NextSiblingElement())
      out.push_back(e);
    return out;
  }

  // ---- functions -----------------------------------------------------------
  static bool is_function_tag(const std::string& t) {
    return t == "Constant" || t == "LinearFunction" || t == "SimmSpline" ||
           t == "NaturalCubicSpline" || t == "PolynomialFunction" || t == "MultiplierFunction" ||
           t == "GCVSpline" || t == "PiecewiseLinearFunction" || t == "PiecewiseConstantFunction" ||
           t == "StepFunction" || t == "Sine" || t == "LinearFunctionOpenSim";
  }

  Function function(El* e) const {
    const std::string tag = e->Name();
    if (!is_function_tag(tag)) {
      // A wrapper such as <function>, <x_location>: the function is inside.
      for (El* c = e->FirstChildElement(); c; c = c->NextSiblingElement())
        if (is_function_tag(c->Name())) return function(c);
      fail(e, "<" + tag + "> holds no function, expected Constant, LinearFunction, SimmSpline, "
              "NaturalCubicSpline, PolynomialFunction or MultiplierFunction");
    }
    if (tag == "Constant") return Function::constant(number(need(e, "value", tag), "<value>"));
    if (tag == "LinearFunction") {
      const auto c = text::parse_finite_doubles(text(need(e, "coefficients", tag)), at(e),
                                         "LinearFunction <coefficients>", 2);
      return Function::linear(c[0], c[1]);
    }
    if (tag == "SimmSpline" || tag == "NaturalCubicSpline") {
      // OpenSim 4 reads a 2.x/3.x NaturalCubicSpline as a SimmSpline; so do we.
      auto x = text::parse_finite_doubles(text(need(e, "x", tag)), at(child(e, "x")), tag + " <x>");
      auto y = text::parse_finite_doubles(text(need(e, "y", tag)), at(child(e, "y")), tag + " <y>");
      try {
        return Function::simm_spline(std::move(x), std::move(y));
      } catch (const InputError& err) {
        fail(e, err.what());
      }
    }
    if (tag == "PolynomialFunction") {
      auto c = text::parse_finite_doubles(text(need(e, "coefficients", tag)), at(e),
                                   "PolynomialFunction <coefficients>");
      if (c.empty()) fail(e, "PolynomialFunction has no coefficients, expected at least one");
      return Function::polynomial(std::move(c));
    }
    if (tag == "MultiplierFunction") {
      El* inner = need(e, "function", tag);
      return Function::multiplier(number_or(e, "scale", 1.0), function(inner));
    }
    fail(e, "function type <" + tag + "> is not supported here; expected Constant, LinearFunction, "
            "SimmSpline, NaturalCubicSpline, PolynomialFunction or MultiplierFunction");
  }

  // ---- frames and bodies ---------------------------------------------------
  struct FrameRef {
    int body = kGround;
    Transform X_BF;
  };
  std::map<std::string, FrameRef> frames;  // by frame name (and body names)

  int body_by_name(El* where_el, const std::string& raw) const {
    const std::string n = leaf(raw);
    const int b = spec.find_body(n);
    if (b == -2) {
      std::vector<std::string> names{"ground"};
      for (const auto& bb : spec.bodies) names.push_back(bb.name);
      const std::string hint = text::nearest(n, names);
      fail(where_el, "names body '" + n + "', which the model does not have" +
                         (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
    }
    return b;
  }

  static std::string leaf(const std::string& path) {
    const auto p = path.find_last_of('/');
    return p == std::string::npos ? path : path.substr(p + 1);
  }

  FrameRef resolve_frame(El* where_el, const std::string& path) const {
    const std::string n = leaf(path);
    auto it = frames.find(n);
    if (it != frames.end()) return it->second;
    FrameRef r;
    r.body = body_by_name(where_el, n);
    return r;
  }

  Body read_body(El* e, bool v4, std::vector<std::string>& warnings) const {
    Body b;
    b.name = name_of(e);
    b.mass = number_or(e, "mass", 0.0);
    b.com = vec3_or(e, "mass_center", Eigen::Vector3d::Zero());
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    if (v4 || child(e, "inertia")) {
      El* in = child(e, "inertia");
      if (in) {
        const auto v = text::parse_finite_doubles(text(in), at(in), "<inertia> (Ixx Iyy Izz Ixy Ixz Iyz)", 6);
        I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
      }
    } else {
      const double xx = number_or(e, "inertia_xx", 0), yy = number_or(e, "inertia_yy", 0),
                   zz = number_or(e, "inertia_zz", 0), xy = number_or(e, "inertia_xy", 0),
                   xz = number_or(e, "inertia_xz", 0), yz = number_or(e, "inertia_yz", 0);
      I << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    }
    b.inertia = I;
    check_mass_properties(e, b, warnings);
    return b;
  }

  // A body's mass in [1e-9, 1e6] kg and its inertia about the centre of mass a physical one:
  // symmetric positive definite. Principal moments that break the triangle inequality
  // (I1 + I2 >= I3, within a relative 1e-9) cannot belong to a rigid body; models as labs have
  // them do (rounded toe inertias), so that is a warning, not an error.
  void check_mass_properties(El* e, const Body& b, std::vector<std::string>& warnings) const {
    constexpr double kMinMass = 1e-9, kMaxMass = 1e6;  // [kg]; below a microgram no body of a model is meant
    El* m = child(e, "mass");
    if (!(b.mass >= kMinMass && b.mass <= kMaxMass))
      fail(m ? m : e, "body '" + b.name + "' has mass " + (m ? text::format_number(b.mass) : "(none given)") +
                          ", expected a mass in [1e-9, 1e6] kg");
    El* in = child(e, "inertia");
    El* at_el = in ? in : e;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(b.inertia, Eigen::EigenvaluesOnly);
    const Eigen::Vector3d p = eig.eigenvalues();  // ascending
    const std::string found = "body '" + b.name + "' has inertia (Ixx Iyy Izz Ixy Ixz Iyz) " +
                              text::format_number(b.inertia(0, 0)) + " " + text::format_number(b.inertia(1, 1)) +
                              " " + text::format_number(b.inertia(2, 2)) + " " +
                              text::format_number(b.inertia(0, 1)) + " " + text::format_number(b.inertia(0, 2)) +
                              " " + text::format_number(b.inertia(1, 2));
    if (!(p.allFinite() && p.maxCoeff() <= 1e6))
      fail(at_el, found + ", expected finite moments of at most 1e6 kg m^2");
    if (!(p[0] > 0))
      fail(at_el, found + " with principal moments " + text::format_number(p[0]) + " " + text::format_number(p[1]) +
                      " " + text::format_number(p[2]) + ", expected a positive definite inertia [kg m^2]");
    if (p[0] + p[1] < p[2] * (1 - 1e-9))
      warnings.push_back(at(at_el) + ": " + found + " with principal moments " + text::format_number(p[0]) + " " +
                         text::format_number(p[1]) + " " + text::format_number(p[2]) +
                         ", which break the triangle inequality I1 + I2 >= I3 of a rigid body");
  }

  // ---- coordinates and joints ---------------------------------------------
  Coordinate read_coordinate(El* e) const {
    Coordinate c;
    c.name = name_of(e);
    if (c.name.empty()) fail(e, "<Coordinate> without a name attribute");
    c.default_value = number_or(e, "default_value", 0.0);
    if (El* r = child(e, "range")) {
      const auto v = text::parse_finite_doubles(text(r), at(r), "coordinate '" + c.name + "' <range>", 2);
      if (!(v[0] <= v[1]))
        fail(r, "coordinate '" + c.name + "' has <range> " + text::format_number(v[0]) + " " + text::format_number(v[1]) +
                    ", expected lower <= upper");
      c.range_min = v[0];
      c.range_max = v[1];
    }
    c.locked = boolean_or(e, "locked", false);
    c.clamped = boolean_or(e, "clamped", false);
    if (El* mt = child(e, "motion_type")) {
      const std::string t = text(mt);
      c.motion = t == "translational" ? MotionType::Translational
                 : t == "coupled"     ? MotionType::Coupled
                                      : MotionType::Rotational;
    }
    return c;
  }

  void add_joint(El* e, int child_body, bool v4) {
    Joint j;
    j.name = name_of(e);
    j.type = e->Name();
    j.child = child_body;
    j.line = e->GetLineNum();
    static const std::set<std::string> known{"CustomJoint", "PinJoint",  "WeldJoint",
                                             "UniversalJoint", "BallJoint", "FreeJoint",
                                             "SliderJoint", "GimbalJoint", "PlanarJoint"};
    if (!known.count(j.type)) {
      fail(e, "joint '" + j.name + "' is a " + j.type +
                  ", which sprintsim does not import; expected one of CustomJoint, PinJoint, "
                  "WeldJoint, UniversalJoint, BallJoint, FreeJoint, SliderJoint, GimbalJoint, "
                  "PlanarJoint");
    }
    if (boolean_or(e, "reverse", false))
      fail(child(e, "reverse"), "joint '" + j.name + "' is reversed; reversed joints are not supported");

    // Frames.
    if (v4) {
      // PhysicalOffsetFrames declared inside the joint.
      if (El* fr = child(e, "frames")) {
        for (El* f = fr->FirstChildElement(); f; f = f->NextSiblingElement()) {
          FrameRef ref;
          El* sp = child(f, "socket_parent");
          if (!sp) fail(f, "frame '" + name_of(f) + "' has no <socket_parent>, expected one");
          const FrameRef base = resolve_frame(sp, text(sp));
          Transform X_BaseF{rotation_body_xyz(vec3_or(f, "orientation", Eigen::Vector3d::Zero())),
                            vec3_or(f, "translation", Eigen::Vector3d::Zero())};
          ref.body = base.body;
          ref.X_BF = base.X_BF * X_BaseF;
          frames[name_of(f)] = ref;
        }
      }
      El* pf = need(e, "socket_parent_frame", j.type);
      El* cf = need(e, "socket_child_frame", j.type);
      const FrameRef P = resolve_frame(pf, text(pf));
      const FrameRef C = resolve_frame(cf, text(cf));
      j.parent = P.body;
      j.child = C.body;
      j.X_PF = P.X_BF;
      j.X_BM = C.X_BF;
      if (j.child == kGround) fail(cf, "joint '" + j.name + "' has ground as its child frame");
    } else {
      El* pb = need(e, "parent_body", j.type);
      j.parent = body_by_name(pb, text(pb));
      j.X_PF = {rotation_body_xyz(vec3_or(e, "orientation_in_parent", Eigen::Vector3d::Zero())),
                vec3_or(e, "location_in_parent", Eigen::Vector3d::Zero())};
      j.X_BM = {rotation_body_xyz(vec3_or(e, "orientation", Eigen::Vector3d::Zero())),
                vec3_or(e, "location", Eigen::Vector3d::Zero())};
    }

    // Coordinates: <coordinates> (v4) or <CoordinateSet> (older).
    std::vector<El*> coord_elems;
    if (El* cs = child(e, "coordinates")) {
      for (El* c = cs->FirstChildElement("Coordinate"); c; c = c->NextSiblingElement("Coordinate"))
        coord_elems.push_back(c);
    }
    if (El* cs = child(e, "CoordinateSet")) {
      for (El* c : objects(cs))
        if (std::string(c->Name()) == "Coordinate") coord_elems.push_back(c);
    }
    const int joint_index = static_cast<int>(spec.joints.size());
    std::map<std::string, int> local;
    for (El* ce : coord_elems) {
      Coordinate c = read_coordinate(ce);
      if (spec.find_coordinate(c.name) >= 0)
        fail(ce, "coordinate '" + c.name + "' is defined twice, expected unique names");
      c.joint = joint_index;
      local[c.name] = static_cast<int>(spec.coordinates.size());
      j.coordinates.push_back(static_cast<int>(spec.coordinates.size()));
      spec.coordinates.push_back(c);
    }

    // Spatial transform.
    auto set_axis = [&](int k, const Eigen::Vector3d& axis, int coord) {
      j.axes[k].axis = axis;
      j.axes[k].coordinate = coord;
      j.axes[k].function = coord >= 0 ? Function::linear(1.0, 0.0) : Function::constant(0.0);
    };
    const auto nc = j.coordinates.size();
    auto need_coords = [&](size_t n) {
      if (nc != n)
        fail(e, j.type + " '" + j.name + "' has " + std::to_string(nc) + " coordinates, expected " +
                    std::to_string(n));
    };
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                          Z = Eigen::Vector3d::UnitZ();
    for (int k = 0; k < 6; ++k) set_axis(k, k % 3 == 0 ? X : (k % 3 == 1 ? Y : Z), -1);
    const auto& jc = j.coordinates;
    if (j.type == "CustomJoint") {
      El* st = need(e, "SpatialTransform", "CustomJoint");
      static const char* names[6] = {"rotation1", "rotation2", "rotation3",
                                     "translation1", "translation2", "translation3"};
      for (El* ta = st->FirstChildElement("TransformAxis"); ta; ta = ta->NextSiblingElement("TransformAxis")) {
        const std::string an = name_of(ta);
        int k = -1;
        for (int i = 0; i < 6; ++i)
          if (an == names[i]) k = i;
        if (k < 0) fail(ta, "TransformAxis named '" + an + "', expected rotation1..3 or translation1..3");
        TransformAxis& axis = j.axes[k];
        axis.axis = vec3(need(ta, "axis", "TransformAxis"), "TransformAxis <axis>");
        if (axis.axis.norm() < 1e-12) fail(child(ta, "axis"), "TransformAxis '" + an + "' has a zero axis");
        axis.axis.normalize();
        const auto cn = text::split_ws(text(child(ta, "coordinates")));
        if (cn.size() > 1)
          fail(ta, "TransformAxis '" + an + "' of joint '" + j.name + "' depends on " +
                       std::to_string(cn.size()) + " coordinates; expected at most one");
        axis.coordinate = -1;
        if (cn.size() == 1) {
          auto it = local.find(cn[0]);
          if (it == local.end())
            fail(ta, "TransformAxis '" + an + "' names coordinate '" + cn[0] +
                         "', which joint '" + j.name + "' does not define");
          axis.coordinate = it->second;
        }
        El* fe = nullptr;
        for (El* c = ta->FirstChildElement(); c; c = c->NextSiblingElement()) {
          const std::string t = c->Name();
          if (t == "function" || is_function_tag(t)) fe = c;
          else if (c->Attribute("name") && std::string(c->Attribute("name")) == "function")
            fail(c, "function type <" + t + "> is not supported here; expected Constant, LinearFunction, SimmSpline, "
                    "NaturalCubicSpline, PolynomialFunction or MultiplierFunction");
        }
        axis.function = fe ? function(fe) : Function::constant(0.0);
        if (axis.coordinate < 0 && !axis.function.is_constant())
          fail(ta, "TransformAxis '" + an + "' has a non-constant function but no coordinate");
      }
    } else if (j.type == "PinJoint") {
      need_coords(1);
      set_axis(2, Z, jc[0]);
    } else if (j.type == "SliderJoint") {
      need_coords(1);
      set_axis(3, X, jc[0]);
    } else if (j.type == "UniversalJoint") {
      need_coords(2);
      set_axis(0, X, jc[0]);
      set_axis(1, Y, jc[1]);
    } else if (j.type == "BallJoint" || j.type == "GimbalJoint") {
      need_coords(3);
      for (int k = 0; k < 3; ++k) set_axis(k, k == 0 ? X : (k == 1 ? Y : Z), jc[k]);
    } else if (j.type == "FreeJoint") {
      need_coords(6);
      for (int k = 0; k < 6; ++k) set_axis(k, k % 3 == 0 ? X : (k % 3 == 1 ? Y : Z), jc[k]);
    } else if (j.type == "PlanarJoint") {
      need_coords(3);
      set_axis(0, Z, jc[0]);
      set_axis(3, X, jc[1]);
      set_axis(4, Y, jc[2]);
    } else if (j.type == "WeldJoint") {
      need_coords(0);
      j.weld = true;
    }
    // Translations along a coordinate: mark them translational.
    for (int k = 3; k < 6; ++k) {
      const int c = j.axes[k].coordinate;
      if (c >= 0) {
        bool also_rot = false;
        for (int r = 0; r < 3; ++r) also_rot |= j.axes[r].coordinate == c;
        if (!also_rot) spec.coordinates[c].motion = MotionType::Translational;
      }
    }
    for (int c : j.coordinates) {
      bool used = false;
      for (const auto& a : j.axes) used |= a.coordinate == c;
      if (!used && !j.weld)
        spec.warnings.push_back(at(e) + ": coordinate '" + spec.coordinates[c].name +
                                "' of joint '" + j.name + "' drives no axis");
    }
    if (j.parent == kGround && spec.bodies.empty()) fail(e, "no bodies");
    spec.bodies[j.child].joint = joint_index;
    for (const auto& other : spec.joints)
      if (other.name == j.name) fail(e, "joint '" + j.name + "' is defined twice, expected unique names");
    spec.joints.push_back(std::move(j));
  }

  // ---- markers, muscles, contact --------------------------------------------
  void read_markers(El* model) {
    for (El* m : objects(child(model, "MarkerSet"))) {
      Marker mk;
      mk.name = name_of(m);
      if (El* s = child(m, "socket_parent_frame")) {
        const FrameRef f = resolve_frame(s, text(s));
        mk.body = f.body;
        mk.location = f.X_BF * vec3_or(m, "location", Eigen::Vector3d::Zero());
      } else {
        El* b = need(m, "body", "Marker");
        mk.body = body_by_name(b, text(b));
        mk.location = vec3_or(m, "location", Eigen::Vector3d::Zero());
      }
      mk.fixed = boolean_or(m, "fixed", false);
      for (const auto& other : spec.markers)
        if (other.name == mk.name) fail(m, "marker '" + mk.name + "' is defined twice, expected unique names");
      spec.markers.push_back(mk);
    }
  }

  int coordinate_ref(El* owner, const char* old_tag, const char* new_tag, bool required) const {
    El* c = child(owner, new_tag);
    if (!c) c = child(owner, old_tag);
    if (!c || text(c).empty()) {
      if (required) fail(owner, std::string("has no <") + new_tag + "> or <" + old_tag + ">");
      return -1;
    }
    const std::string n = leaf(text(c));
    const int i = spec.find_coordinate(n);
    if (i < 0) fail(c, "names coordinate '" + n + "', which the model does not have");
    return i;
  }

  PathPoint read_path_point(El* p, const std::string& muscle) const {
    PathPoint pp;
    pp.name = name_of(p);
    const std::string t = p->Name();
    if (El* s = child(p, "socket_parent_frame")) {
      const FrameRef f = resolve_frame(s, text(s));
      pp.body = f.body;
      pp.location = f.X_BF * vec3_or(p, "location", Eigen::Vector3d::Zero());
    } else {
      El* b = need(p, "body", t);
      pp.body = body_by_name(b, text(b));
      pp.location = vec3_or(p, "location", Eigen::Vector3d::Zero());
    }
    if (t == "ConditionalPathPoint") {
      pp.type = PathPoint::Type::Conditional;
      pp.coordinate = coordinate_ref(p, "coordinate", "socket_coordinate", true);
      El* r = need(p, "range", t);
      const auto v = text::parse_finite_doubles(text(r), at(r), "ConditionalPathPoint <range>", 2);
      pp.range_min = v[0];
      pp.range_max = v[1];
    } else if (t == "MovingPathPoint") {
      pp.type = PathPoint::Type::Moving;
      static const char* loc[3] = {"x_location", "y_location", "z_location"};
      static const char* oldc[3] = {"x_coordinate", "y_coordinate", "z_coordinate"};
      static const char* newc[3] = {"socket_x_coordinate", "socket_y_coordinate", "socket_z_coordinate"};
      for (int k = 0; k < 3; ++k) {
        El* f = child(p, loc[k]);
        if (f) {
          pp.functions[k] = function(f);
          pp.coordinates[k] = coordinate_ref(p, oldc[k], newc[k], !pp.functions[k].is_constant());
        } else {
          pp.functions[k] = Function::constant(pp.location[k]);
        }
      }
    } else if (t != "PathPoint") {
      fail(p, "muscle '" + muscle + "' has a path point of type " + t +
                  ", expected PathPoint, ConditionalPathPoint or MovingPathPoint");
    }
    return pp;
  }

  // A muscle's parameters in their physical ranges (as OpenSim's Muscle requires them).
  void check_muscle(El* f, const Muscle& m) const {
    auto positive = [&](const char* tag, double v) {
      if (v > 0) return;
      if (El* e = child(f, tag))
        fail(e, "muscle '" + m.name + "' has <" + tag + "> " + text::format_number(v) + ", expected a value > 0");
      fail(f, "muscle '" + m.name + "' has no <" + tag + ">, expected a value > 0");
    };
    positive("max_isometric_force", m.max_isometric_force);
    positive("optimal_fiber_length", m.optimal_fiber_length);
    positive("tendon_slack_length", m.tendon_slack_length);
    positive("max_contraction_velocity", m.max_contraction_velocity);
    if (!(m.pennation_angle >= 0 && m.pennation_angle < M_PI / 2)) {
      El* pe = child(f, "pennation_angle_at_optimal") ? child(f, "pennation_angle_at_optimal") : child(f, "pennation_angle");
      fail(pe ? pe : f, "muscle '" + m.name + "' has pennation angle " + text::format_number(m.pennation_angle) +
                            " rad, expected 0 <= angle < pi/2");
    }
  }

  static bool is_muscle_type(const std::string& t) {
    for (const char* k : {"DeGrooteFregly2016Muscle", "Thelen2003Muscle", "Millard2012EquilibriumMuscle",
                          "Millard2012AccelerationMuscle", "RigidTendonMuscle", "Schutte1993Muscle", "Delp1990Muscle"})
      if (t == k || t == std::string(k) + "_Deprecated") return true;
    return false;
  }

  void read_forces(El* model) {
    for (El* f : objects(child(model, "ForceSet"))) {
      const std::string t = f->Name();
      const std::string n = name_of(f);
      const bool muscle = t.size() >= 6 && t.find("Muscle") != std::string::npos;
      if (muscle && !is_muscle_type(t))
        fail(f, "muscle type <" + t + "> is not supported; expected DeGrooteFregly2016Muscle, Thelen2003Muscle, "
                "Millard2012EquilibriumMuscle, Millard2012AccelerationMuscle, RigidTendonMuscle, Schutte1993Muscle or "
                "Delp1990Muscle (their parameters become De Groote et al. 2016 MTUs)");
      if (muscle) {
        if (n.empty()) fail(f, "a <" + t + "> without a name, expected name=\"...\"");
        for (const auto& other : spec.muscles)
          if (other.name == n) fail(f, "muscle '" + n + "' is defined twice, expected unique names");
        Muscle m;
        m.name = n;
        m.type = t;
        m.max_isometric_force = number_or(f, "max_isometric_force", 0);
        m.optimal_fiber_length = number_or(f, "optimal_fiber_length", 0);
        m.tendon_slack_length = number_or(f, "tendon_slack_length", 0);
        m.pennation_angle = number_or(f, "pennation_angle_at_optimal", number_or(f, "pennation_angle", 0));
        m.max_contraction_velocity = number_or(f, "max_contraction_velocity", 10);
        check_muscle(f, m);
        El* gp = child(f, "GeometryPath");
        if (!gp) fail(f, "muscle '" + n + "' has no <GeometryPath>");
        for (El* p : objects(child(gp, "PathPointSet"))) {
          try {
            m.path.push_back(read_path_point(p, n));
          } catch (const InputError& e) {
            throw InputError(std::string(e.what()) + " (muscle '" + n + "', path point '" + name_of(p) + "')");
          }
        }
        for (El* w : objects(child(gp, "PathWrapSet"))) {
          El* wo = child(w, "wrap_object");
          m.wraps.push_back(wo ? text(wo) : name_of(w));
        }
        if (m.path.size() < 2) fail(gp, "muscle '" + n + "' has " + std::to_string(m.path.size()) + " path points, expected at least 2");
        spec.muscles.push_back(std::move(m));
      } else if (t == "SmoothSphereHalfSpaceForce" || t == "HuntCrossleyForce" ||
                 t == "ElasticFoundationForce") {
        ContactForce c;
        c.name = n;
        c.type = t;
        c.line = f->GetLineNum();
        El* s1 = child(f, "socket_sphere");
        if (!s1) s1 = child(f, "socket_sphere_frame");
        El* s2 = child(f, "socket_half_space");
        if (!s2) s2 = child(f, "socket_half_space_frame");
        c.sphere = s1 ? leaf(text(s1)) : "";
        c.half_space = s2 ? leaf(text(s2)) : "";
        c.stiffness = number_or(f, "stiffness", 0);
        c.dissipation = number_or(f, "dissipation", 0);
        c.static_friction = number_or(f, "static_friction", 0);
        c.dynamic_friction = number_or(f, "dynamic_friction", 0);
        c.viscous_friction = number_or(f, "viscous_friction", 0);
        c.transition_velocity = number_or(f, "transition_velocity", 0);
        spec.contact_forces.push_back(c);
      } else {
        not_understood.push_back(t + " '" + n + "' (" + at(f) + ")");
      }
    }
    for (El* g : objects(child(model, "ContactGeometrySet"))) {
      ContactGeometry cg;
      cg.name = name_of(g);
      cg.type = g->Name();
      El* s = child(g, "socket_frame");
      if (!s) s = child(g, "body_name");
      if (s) {
        const FrameRef fr = resolve_frame(s, text(s));
        cg.body = fr.body;
        cg.X_BG = fr.X_BF * Transform{rotation_body_xyz(vec3_or(g, "orientation", Eigen::Vector3d::Zero())),
                                      vec3_or(g, "location", Eigen::Vector3d::Zero())};
      }
      cg.radius = number_or(g, "radius", 0);
      if (cg.type != "ContactSphere" && cg.type != "ContactHalfSpace")
        not_understood.push_back(cg.type + " '" + cg.name + "' (" + at(g) + ")");
      else
        spec.contact_geometry.push_back(cg);
    }
    for (El* c : objects(child(model, "ConstraintSet")))
      not_understood.push_back(std::string(c->Name()) + " '" + name_of(c) + "' (" + at(c) + ")");
    for (El* c : objects(child(model, "ControllerSet")))
      not_understood.push_back(std::string(c->Name()) + " '" + name_of(c) + "' (" + at(c) + ")");
    for (const auto& m : spec.muscles)
      for (const auto& w : m.wraps)
        spec.warnings.push_back("muscle '" + m.name + "': wrap object '" + w +
                                "' is not supported; the path ignores it");
  }
};

/// Put joints in an order where every parent body comes before its child.
void sort_joints(ModelSpec& spec, const std::string& file) {
  std::vector<Joint> sorted;
  std::vector<bool> placed(spec.bodies.size(), false), used(spec.joints.size(), false);
  bool progress = true;
  while (sorted.size() < spec.joints.size() && progress) {
    progress = false;
    for (size_t i = 0; i < spec.joints.size(); ++i) {
      if (used[i]) continue;
      const Joint& j = spec.joints[i];
      if (j.parent == kGround || placed[j.parent]) {
        sorted.push_back(j);
        placed[j.child] = true;
        used[i] = true;
        progress = true;
      }
    }
  }
  if (sorted.size() < spec.joints.size()) {
    for (size_t i = 0; i < spec.joints.size(); ++i)
      if (!used[i])
        throw InputError(where(file, spec.joints[i].line) + ": joint '" + spec.joints[i].name +
                         "' is part of a loop or hangs from a body that is never connected to ground");
  }
  // Remap joint indices.
  std::map<std::string, int> index;
  for (size_t i = 0; i < sorted.size(); ++i) index[sorted[i].name] = static_cast<int>(i);
  for (auto& c : spec.coordinates) c.joint = index[spec.joints[c.joint].name];
  for (auto& b : spec.bodies) b.joint = b.joint >= 0 ? index[spec.joints[b.joint].name] : -1;
  spec.joints = std::move(sorted);
  std::vector<int> child_count(spec.bodies.size(), 0);
  for (const auto& j : spec.joints) child_count[j.child]++;
  for (size_t b = 0; b < spec.bodies.size(); ++b) {
    if (child_count[b] == 0)
      throw InputError(file + ": body '" + spec.bodies[b].name +
                       "' is not connected by any joint, expected every body to have one");
    if (child_count[b] > 1)
      throw InputError(file + ": body '" + spec.bodies[b].name +
                       "' is the child of several joints (kinematic loop), expected a tree");
  }
}

}  // namespace

ModelSpec read_osim_string(const std::string& content, const std::string& file) {
  xml::XMLDocument doc;
  if (doc.Parse(content.c_str(), content.size()) != xml::XML_SUCCESS) {
    throw InputError(where(file, doc.ErrorLineNum()) + ": malformed XML (" +
                     std::string(doc.ErrorName()) + "), expected a complete OpenSim model document");
  }
  Reader r;
  r.file = file;
  El* root = doc.RootElement();
  if (!root || std::string(root->Name()) != "OpenSimDocument")
    throw InputError(where(file, root ? root->GetLineNum() : 1) + ": root element is <" +
                     std::string(root ? root->Name() : "") + ">, expected <OpenSimDocument>");
  r.spec.file = file;
  r.spec.document_version = root->IntAttribute("Version", 0);
  El* model = root->FirstChildElement("Model");
  if (!model) throw InputError(where(file, root->GetLineNum()) + ": <OpenSimDocument> has no <Model>");
  r.spec.name = Reader::name_of(model);
  r.spec.gravity = r.vec3_or(model, "gravity", Eigen::Vector3d(0, -9.80665, 0));
  const bool v4 = r.spec.document_version >= 30500 || model->FirstChildElement("JointSet");

  El* bodyset = model->FirstChildElement("BodySet");
  if (!bodyset) throw InputError(where(file, model->GetLineNum()) + ": <Model> has no <BodySet>");
  std::vector<El*> body_elems;
  for (El* b : Reader::objects(bodyset)) {
    if (std::string(b->Name()) != "Body") {
      r.not_understood.push_back(std::string(b->Name()) + " '" + Reader::name_of(b) + "'");
      continue;
    }
    if (Reader::name_of(b) == "ground") continue;  // 3.x ground body
    // A whole-body model has tens of bodies; the derivative structures grow with the cube of
    // the tree's size, so a limit keeps a malformed or generated file from running for hours.
    constexpr size_t kMaxBodies = 500;
    if (r.spec.bodies.size() == kMaxBodies)
      throw InputError(where(file, b->GetLineNum()) + ": more than " + std::to_string(kMaxBodies) +
                       " bodies, expected a musculoskeletal model (tens of bodies)");
    r.spec.bodies.push_back(r.read_body(b, v4, r.spec.warnings));
    body_elems.push_back(b);
  }
  if (r.spec.bodies.empty()) throw InputError(where(file, bodyset->GetLineNum()) + ": the model has no bodies");
  // Bodies' own offset frames (OpenSim 4 <components>), usable by sockets.
  for (size_t i = 0; i < body_elems.size(); ++i) {
    Reader::FrameRef self;
    self.body = static_cast<int>(i);
    r.frames[r.spec.bodies[i].name] = self;
  }
  r.frames["ground"] = Reader::FrameRef{};

  if (v4) {
    El* js = model->FirstChildElement("JointSet");
    if (!js) throw InputError(where(file, model->GetLineNum()) + ": <Model> has no <JointSet>, expected one in an OpenSim 4 document");
    for (El* j : Reader::objects(js)) r.add_joint(j, 0, true);
  } else {
    for (size_t i = 0; i < body_elems.size(); ++i) {
      El* jw = Reader::child(body_elems[i], "Joint");
      El* je = jw ? jw->FirstChildElement() : nullptr;
      if (!je)
        throw InputError(where(file, body_elems[i]->GetLineNum()) + ": body '" + r.spec.bodies[i].name +
                         "' has no joint, expected a <Joint> element holding one");
      r.add_joint(je, static_cast<int>(i), false);
    }
  }
  sort_joints(r.spec, file);
  r.read_markers(model);
  r.read_forces(model);
  if (!r.not_understood.empty()) {
    std::string w = "not imported (" + std::to_string(r.not_understood.size()) + "): ";
    for (size_t i = 0; i < r.not_understood.size(); ++i) w += (i ? ", " : "") + r.not_understood[i];
    r.spec.warnings.insert(r.spec.warnings.begin(), w);
  }
  return r.spec;
}

ModelSpec read_osim(const std::string& path) {
  return read_osim_string(text::read_file(path, "model file"), path);
}

}  // namespace sprintsim::model
