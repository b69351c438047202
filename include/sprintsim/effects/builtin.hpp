#pragma once
/// The built-in effects: foot–ground contact, aerodynamic drag, MTP spring.
#include <string>
#include <vector>

#include "sprintsim/contact/drag.hpp"
#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/effects/effect.hpp"

namespace sprintsim::effects {

/// Six (or any number of) smooth contact spheres with a common stiffness and
/// dissipation. Parameters, in order: <sphere>_x, _y, _z for each sphere, then
/// stiffness, dissipation. Checks at construction that every sphere's body
/// exists in the model and every value lies within its bounds.
class FootContact : public Effect {
public:
  FootContact(const model::ModelSpec& model, contact::FootLayout layout);
  std::string name() const override { return "foot_contact"; }
  EffectOutput calc(const model::Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const override;
  /// The layout with the current parameter values.
  contact::FootLayout layout() const;
  /// The paper's constraint: sphere centres in one horizontal plane at the
  /// neutral pose (every coordinate zero). Returns y_i − y_1 (i = 2..n) and
  /// its Jacobian with respect to this effect's parameters.
  void calc_plane_constraint(const model::Multibody& model, Eigen::VectorXd& residual, Eigen::MatrixXd& jacobian) const;

private:
  contact::FootLayout layout_;
  std::vector<int> bodies_;
};

/// Samozino drag at a pelvis station (the model's whole-body COM at its
/// default pose, expressed in the pelvis frame), along ground +x.
/// Parameters: drag_coefficient, frontal_area, air_density, wind_speed.
class AerodynamicDrag : public Effect {
public:
  struct Options {
    double height = 1.80;          ///< [m] (for the frontal area)
    double mass = -1;              ///< [kg]; < 0: the model's total mass
    double temperature = 20;       ///< [°C]
    double pressure = 760;         ///< [mmHg]
    double wind = 0;               ///< [m/s], tail wind positive
    double drag_coefficient = 0.9;
    std::string body = "pelvis";
  };
  AerodynamicDrag(const model::Multibody& model, const Options& options);
  std::string name() const override { return "aerodynamic_drag"; }
  EffectOutput calc(const model::Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const override;
  const Eigen::Vector3d& station() const { return station_; }

private:
  int body_ = 0;
  Eigen::Vector3d station_;
};

/// Linear rotational springs τ = −k q on the named coordinates (the MTPs).
/// Parameter: stiffness [N m/rad], 65 by default.
class MtpSpring : public Effect {
public:
  MtpSpring(const model::ModelSpec& model, std::vector<std::string> coordinates = {"mtp_angle_r", "mtp_angle_l"},
            double stiffness = 65.0);
  std::string name() const override { return "mtp_spring"; }
  EffectOutput calc(const model::Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const override;

private:
  std::vector<int> coordinates_;
};

}  // namespace sprintsim::effects
