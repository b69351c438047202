#pragma once
/// The imported model: everything read from an OpenSim .osim file, in plain
/// structs, before any multibody system is built from it. Units are SI
/// (metres, kilograms, radians). Body index −1 is ground.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "sprintsim/model/function.hpp"

namespace sprintsim::model {

constexpr int kGround = -1;

/// Rigid transform X_AB: R_AB (columns are B's axes in A) and p_AB_A.
struct Transform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Transform operator*(const Transform& o) const { return {R * o.R, p + R * o.p}; }
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const { return p + R * x; }
  Transform inverse() const { return {R.transpose(), -(R.transpose() * p)}; }
};

/// OpenSim orientation: body-fixed X-Y-Z rotation angles [rad].
Eigen::Matrix3d rotation_body_xyz(const Eigen::Vector3d& angles);

enum class MotionType { Rotational, Translational, Coupled };

struct Coordinate {
  std::string name;
  double default_value = 0;   ///< [rad] or [m]
  double range_min = -1e30, range_max = 1e30;
  bool locked = false;
  bool clamped = false;
  MotionType motion = MotionType::Rotational;
  int joint = -1;             ///< index into ModelSpec::joints
};

/// One of the six axes of an OpenSim SpatialTransform: rotation (first three)
/// or translation (last three) by f(q_c) about/along `axis` (joint frame F).
struct TransformAxis {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  Function function = Function::constant(0.0);
  int coordinate = -1;        ///< index into ModelSpec::coordinates, −1 if none
};

struct Joint {
  std::string name;
  std::string type;           ///< OpenSim type, e.g. "CustomJoint"
  int parent = kGround;       ///< parent body
  int child = 0;              ///< child body
  Transform X_PF;             ///< joint frame F in the parent body
  Transform X_BM;             ///< joint frame M in the child body
  std::array<TransformAxis, 6> axes;  ///< rotation1..3, translation1..3
  std::vector<int> coordinates;       ///< this joint's coordinates
  bool weld = false;
  int line = 0;               ///< line in the .osim file
};

struct Body {
  std::string name;
  double mass = 0;                               ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero(); ///< p_BC_B [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the COM, body axes [kg m²]
  int joint = -1;                                ///< the joint whose child it is
};

struct Marker {
  std::string name;
  int body = kGround;
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< in the body frame [m]
  bool fixed = false;
};

struct PathPoint {
  enum class Type { Fixed, Conditional, Moving };
  std::string name;
  Type type = Type::Fixed;
  int body = kGround;
  Eigen::Vector3d location = Eigen::Vector3d::Zero();
  // ConditionalPathPoint: active while range_min <= q[coordinate] <= range_max.
  int coordinate = -1;
  double range_min = 0, range_max = 0;
  // MovingPathPoint: location component k = functions[k](q[coordinates[k]]).
  std::array<Function, 3> functions;
  std::array<int, 3> coordinates{{-1, -1, -1}};
};

struct Muscle {
  std::string name;
  std::string type;                 ///< e.g. "Thelen2003Muscle"
  double max_isometric_force = 0;   ///< [N]
  double optimal_fiber_length = 0;  ///< [m]
  double tendon_slack_length = 0;   ///< [m]
  double pennation_angle = 0;       ///< at optimal fibre length [rad]
  double max_contraction_velocity = 10;  ///< [optimal fibre lengths / s]
  std::vector<PathPoint> path;
  std::vector<std::string> wraps;   ///< names of wrap objects on the path
};

struct ContactGeometry {
  std::string name;
  std::string type;                 ///< "ContactSphere" or "ContactHalfSpace"
  int body = kGround;
  Transform X_BG;                   ///< geometry frame in its body
  double radius = 0;
};

/// A force element kept as read (SmoothSphereHalfSpaceForce and kin): the
/// contact issue turns these into contact components.
struct ContactForce {
  std::string name;
  std::string type;
  std::string sphere, half_space;   ///< geometry names or socket paths
  double stiffness = 0, dissipation = 0, static_friction = 0, dynamic_friction = 0,
         viscous_friction = 0, transition_velocity = 0;
  int line = 0;
};

struct ModelSpec {
  std::string name;
  std::string file;
  int document_version = 0;
  Eigen::Vector3d gravity{0, -9.80665, 0};
  std::vector<Body> bodies;
  std::vector<Joint> joints;          ///< parents before children
  std::vector<Coordinate> coordinates;///< model order (q order)
  std::vector<Marker> markers;
  std::vector<Muscle> muscles;
  std::vector<ContactGeometry> contact_geometry;
  std::vector<ContactForce> contact_forces;
  std::vector<std::string> warnings;  ///< everything read but not understood

  double total_mass() const;
  int find_body(const std::string& name) const;        ///< −1 ground, −2 absent
  int find_coordinate(const std::string& name) const;  ///< −1 absent
  int find_marker(const std::string& name) const;      ///< −1 absent
  std::vector<std::string> coordinate_names() const;
};

/// Read an OpenSim model file (document version 20000–40000 and later).
/// Throws InputError naming file, line and element on anything malformed.
ModelSpec read_osim(const std::string& path);
/// The same from a string; `file` names it in messages.
ModelSpec read_osim_string(const std::string& xml, const std::string& file);

}  // namespace sprintsim::model
