#pragma once
/// Effects: the physical or processing phenomena a model may or may not
/// contain (foot contact, aerodynamic drag, the MTP spring, ...), each a small
/// component with named parameters that can be fixed, switched off or marked
/// for calibration. The tracking problem and the gap diagnosis use them
/// through this one interface (DESIGN.md, "Effects").
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "sprintsim/model/multibody.hpp"

namespace sprintsim::effects {

struct Parameter {
  std::string name;   ///< e.g. "s3_x", "stiffness", "drag_coefficient"
  std::string unit;
  double value = 0, lower = 0, upper = 0;
  bool calibrate = false;  ///< free for calibration (otherwise fixed at value)
};

/// A force an effect applies at a body point (ground frame), with partials
/// with respect to q, v and the effect's parameters p.
struct AppliedLoad {
  int body = 0;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), point = Eigen::Vector3d::Zero();
  Eigen::MatrixXd dforce_dq, dforce_dv, dforce_dp, dpoint_dq, dpoint_dv, dpoint_dp;  ///< 3 × (nq | np)
  std::string name;
};

/// What an effect contributes: loads at body points and/or generalized forces
/// τ_e (added to the applied side of the equations of motion).
struct EffectOutput {
  std::vector<AppliedLoad> loads;
  Eigen::VectorXd tau;                         ///< nq (zero when none)
  Eigen::MatrixXd dtau_dq, dtau_dv, dtau_dp;   ///< nq × (nq | np)
  /// The loads as the inverse dynamics takes them (force at point, no moment).
  std::vector<model::ExternalLoad> as_external_loads() const;
};

class Effect {
public:
  virtual ~Effect() = default;
  virtual std::string name() const = 0;
  /// Evaluate on a model state. Switched off: an empty output of the right sizes.
  virtual EffectOutput calc(const model::Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v) const = 0;

  bool enabled() const { return enabled_; }
  void set_enabled(bool on) { enabled_ = on; }
  const std::vector<Parameter>& parameters() const { return parameters_; }
  /// InputError naming the effect, the unknown key and the nearest valid one.
  const Parameter& parameter(const std::string& name) const;
  /// Set a value (checked against its bounds), mark for calibration, or fix.
  void set_value(const std::string& name, double value);
  void set_calibrate(const std::string& name, bool calibrate);
  int parameter_index(const std::string& name) const;
  /// Set parameter `index` without the bounds check: for solvers, whose iterates
  /// may lie a relaxation (Ipopt: 1e-8 relative) outside the bounds.
  void assign(int index, double value) { parameters_.at(static_cast<size_t>(index)).value = value; }

protected:
  Parameter& upd(const std::string& name);
  EffectOutput empty_output(int nq) const;
  std::vector<Parameter> parameters_;
  bool enabled_ = true;
};

}  // namespace sprintsim::effects
