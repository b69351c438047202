#pragma once
/// The imported model as a Simbody system, built the way OpenSim builds it
/// (MobilizedBody::FunctionBased for every jointed body, Weld for welds). It is
/// the reference our own recursive multibody code is checked against, and the
/// way to run Simbody's own inverse dynamics. No Simbody type leaks out.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "sprintsim/model/model.hpp"
#include "sprintsim/model/multibody.hpp"

namespace sprintsim::model {

class SimbodySystem {
public:
  explicit SimbodySystem(const ModelSpec& spec);
  ~SimbodySystem();
  SimbodySystem(const SimbodySystem&) = delete;
  SimbodySystem& operator=(const SimbodySystem&) = delete;

  int nq() const;
  /// X_GB of every body (ModelSpec body order).
  std::vector<Transform> calc_body_poses(const Eigen::VectorXd& q);
  /// Simbody's inverse dynamics (calcResidualForceIgnoringConstraints) with
  /// gravity and the external loads applied as body forces.
  Eigen::VectorXd calc_inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                        const Eigen::VectorXd& a,
                                        const std::vector<ExternalLoad>& loads = {});
  Eigen::MatrixXd calc_mass_matrix(const Eigen::VectorXd& q);
  Eigen::Vector3d calc_station_velocity(const Eigen::VectorXd& q, const Eigen::VectorXd& v, int body,
                                        const Eigen::Vector3d& p_B);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sprintsim::model
