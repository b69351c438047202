#pragma once
/// Simbody's own SmoothSphereHalfSpaceForce on a free body above a ground
/// half-space: the reference our contact kernel is tested against. Plain
/// Eigen and doubles in, no Simbody type out.
#include <Eigen/Core>

namespace sprintsim::model {

struct SimbodyContactCase {
  Eigen::Matrix3d R_GB = Eigen::Matrix3d::Identity();  ///< sphere body orientation
  Eigen::Vector3d p_GB = Eigen::Vector3d::Zero();      ///< body origin [m]
  Eigen::Vector3d w_B_G = Eigen::Vector3d::Zero();     ///< angular velocity, ground [rad/s]
  Eigen::Vector3d v_B_G = Eigen::Vector3d::Zero();     ///< body origin velocity, ground [m/s]
  Eigen::Vector3d sphere_B = Eigen::Vector3d::Zero();  ///< sphere centre in the body [m]
  double radius = 0.02, stiffness = 1e6, dissipation = 0.5, static_friction = 0.95, dynamic_friction = 0.3,
         viscous_friction = 0.3, transition_velocity = 0.001;
};

struct SimbodyContactResult {
  Eigen::Vector3d force_on_body;        ///< [N], ground
  Eigen::Vector3d moment_about_origin;  ///< about the body origin [N m], ground
  Eigen::Vector3d sphere_center;        ///< where Simbody puts the centre
  Eigen::Vector3d sphere_center_velocity;
};

/// The floor is the plane y = 0 with the solid below (Simbody half-space
/// rotated by −π/2 about z, so that its +x normal points down).
SimbodyContactResult calc_simbody_smooth_contact(const SimbodyContactCase& c);

}  // namespace sprintsim::model
