#pragma once
/// Smooth sphere–half-space contact (Serrancolí et al. 2019) exactly as
/// Simbody 3.7's SmoothSphereHalfSpaceForce computes it: smoothed Hertz normal
/// force, Hunt–Crossley damping, smooth Stribeck friction, the contact point
/// midway between the surfaces (docs/theory.md section 6, eqs. 30–37).
/// Returns the force on the sphere and its point with first and, on request,
/// second derivatives with respect to the kernel inputs
///   x = [p_C (3), v_C (3), ω_B (3), stiffness, dissipation]
/// (sphere centre position and velocity and the sphere body's angular
/// velocity, all in ground).
#include <Eigen/Core>
#include <array>

namespace sprintsim::contact {

struct SmoothContactParameters {
  double radius = 0.02;                ///< R [m]
  double static_friction = 0.95;       ///< μ_s [-]
  double dynamic_friction = 0.3;       ///< μ_d [-]
  double viscous_friction = 0.3;       ///< μ_v [s/m]
  double transition_velocity = 0.001;  ///< v_t [m/s]
  /// ε of the smooth min(v_r, 1) of eq. 37a; 0: Simbody's exact min (a kink at v_s = v_t).
  double friction_smoothing = 0;
  double cf = 1e-5;                    ///< constant keeping derivatives non-null
  double bd = 300;                     ///< Hertz smoothing [1/m]
  double bv = 50;                      ///< Hunt–Crossley smoothing [s/m]
  /// The half-space: points p with n·(p − plane_point) < 0 are inside.
  Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitY();  ///< unit, pointing out of the ground
  Eigen::Vector3d plane_point = Eigen::Vector3d::Zero();
};

constexpr int kContactInputs = 11;
using ContactJacobian = Eigen::Matrix<double, 6, kContactInputs>;
using ContactHessian = Eigen::Matrix<double, kContactInputs, kContactInputs>;

struct ContactKernelResult {
  Eigen::Vector3d force;   ///< on the sphere, ground frame [N]
  Eigen::Vector3d point;   ///< where it acts, ground [m]
  double indentation = 0;  ///< δ [m] (> 0 in contact)
  /// Rows: force x,y,z then point x,y,z; columns: the inputs x.
  ContactJacobian jacobian = ContactJacobian::Zero();
  /// Hessian of each of the six outputs (when requested).
  std::array<ContactHessian, 6> hessian{};
  bool has_hessian = false;
};

/// Value only (no derivatives).
ContactKernelResult calc_smooth_contact_value(const Eigen::Vector3d& p_C, const Eigen::Vector3d& v_C,
                                              const Eigen::Vector3d& w_B, double stiffness, double dissipation,
                                              const SmoothContactParameters& params);

/// Value, Jacobian and optionally the six Hessians (forward-mode dual
/// numbers, nested for the second order: exact to rounding).
ContactKernelResult calc_smooth_contact(const Eigen::Vector3d& p_C, const Eigen::Vector3d& v_C,
                                        const Eigen::Vector3d& w_B, double stiffness, double dissipation,
                                        const SmoothContactParameters& params, bool with_hessian = false);

}  // namespace sprintsim::contact
