#pragma once
// Shared helpers for the Catch2 tests: where the real data live, seeded
// random states, central differences with the step rule of STYLE.md.
#include <Eigen/Core>
#include <functional>
#include <map>
#include <random>
#include <string>

#include "sprintsim/model/model.hpp"

namespace sprintsim::test {

/// ../shared/data or $SPRINTSIM_DATA; "" when absent.
std::string data_dir();
bool have_data();
std::string data_path(const std::string& relative);
std::string source_path(const std::string& relative);

/// Central-difference Jacobian of f at x, step ∛ε·max(1, |xᵢ|).
Eigen::MatrixXd central_difference(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                   const Eigen::VectorXd& x);

/// A seeded random state around the model's default pose: q = q0 + dq·U,
/// v = dv·U, a = da·U with U uniform in [−1, 1].
struct RandomState {
  Eigen::VectorXd q, v, a;
};
RandomState random_state(const Eigen::VectorXd& q0, std::mt19937& rng, double dq, double dv, double da);

/// The coordinates the reference IK of the Dorn sprint locked (mtp, wrist at 0;
/// pro_sup at 60°), as name → value [rad].
std::map<std::string, double> reference_ik_locks();

/// max |A − B| / max(1e-300, max |B|).
double relative_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

/// The bundled demo model with `force_set_objects` (OpenSim muscle XML) inserted as its ForceSet.
model::ModelSpec demo_model_with_muscles(const std::string& force_set_objects, const std::string& name);
/// The demo model plus two right-leg muscles (own numbers): a vastus (vas_r) and a biarticular
/// hamstring-like unit (ham_r), plain path points.
model::ModelSpec two_muscle_demo_model();

}  // namespace sprintsim::test
