#pragma once
/// The skeletal-dynamics path constraint of the tracking problem at one node
/// (DESIGN.md): τ_ID(q, q̇, q̈, u_GRF at the contact points) − τ_muscles(q, F̃ᵀ)
/// − τ_reserves − τ_torques − τ_effects(q) = 0, pelvis rows included (there
/// only the inverse dynamics acts, so they are the residuals constrained to
/// zero). With its exact first derivatives with respect to every node
/// variable and the contact parameters (docs/theory.md eq. 95).
#include <Eigen/Core>
#include <vector>

#include "sprintsim/effects/builtin.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/muscle/muscle_set.hpp"

namespace sprintsim::problem {

struct NodeVariables {
  Eigen::VectorXd q, v, a;    ///< nq each; a = the control v̇
  Eigen::VectorXd F;          ///< normalised tendon forces (nm; empty without muscles)
  Eigen::VectorXd u_grf;      ///< 3 per contact sphere, ground frame [N]
  Eigen::VectorXd actuators;  ///< one per actuated coordinate (reserves and torque actuators) [N m]
};

struct SkeletalResidual {
  Eigen::VectorXd value;  ///< nq [N m, N]
  Eigen::MatrixXd d_q, d_v, d_a, d_F, d_ugrf, d_actuators, d_contact_parameters, d_spring_parameters;
};

struct SkeletalModel {
  const model::Multibody* model = nullptr;
  const muscle::MuscleSet* muscles = nullptr;     ///< may be null
  const effects::FootContact* contact = nullptr;  ///< supplies the points where u_GRF act; may be null
  const effects::MtpSpring* spring = nullptr;     ///< may be null
  std::vector<int> actuated;                      ///< coordinates with a reserve or torque actuator
};

SkeletalResidual calc_skeletal_residual(const SkeletalModel& m, const NodeVariables& x);

}  // namespace sprintsim::problem
