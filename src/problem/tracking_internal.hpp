#pragma once
// Private to the tracking problem's parts (tracking_problem.cpp: the node and the objective;
// tracking_structure.cpp: coupling and patterns; tracking_bounds.cpp; tracking_guess.cpp;
// tracking_hessian.cpp): the node evaluation, the cache and small helpers.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "sprintsim/core/interpolate.hpp"
#include "sprintsim/problem/tracking_problem.hpp"

namespace sprintsim::problem {

namespace detail_tracking {
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
inline constexpr double kInf = 2e19;

inline Eigen::Matrix3d skew(const Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// Linear interpolation of the rows of M (sampled at t) at time s (clamped).
inline VectorXd interpolate(const VectorXd& t, const MatrixXd& M, double s) {
  VectorXd out(M.cols());
  for (Eigen::Index c = 0; c < M.cols(); ++c) out[c] = interpolate_linear(t, M.col(c), s);
  return out;
}

inline double range_of(const MatrixXd& M, Eigen::Index c) { return M.col(c).maxCoeff() - M.col(c).minCoeff(); }
}  // namespace detail_tracking

/// Everything one path-constraint node computes: residuals, the dense local
/// Jacobian over the node's columns (TrackingProblem::node_columns), and the
/// simulated GRF and joint moments the objective tracks, with their partials.
struct TrackingProblem::NodeEval {
  Eigen::VectorXd dyn, eq, con;  ///< n, nm, 3 ns
  Eigen::MatrixXd J;             ///< (n + nm + 3 ns) × columns
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero();
  Eigen::MatrixXd dgrf;          ///< 6 × columns (force rows, then moment rows)
  Eigen::VectorXd tau_sim;       ///< n (rows of the root: 0)
  Eigen::MatrixXd dtau_sim;      ///< n × columns
  Eigen::Vector3d com = Eigen::Vector3d::Zero();  ///< whole-body COM (only where TrackingOptions::com_weight > 0)
  Eigen::MatrixXd dcom;          ///< 3 × columns (q columns only)
  Eigen::Matrix<double, 3, Eigen::Dynamic> force_model;  ///< contact model force per sphere
  /// A projected node (TrackingProblem::node with λ_dyn): 1 × columns, λ_dynᵀ of the inverse
  /// dynamics' part of the dynamics rows, which J's dynamics rows then leave out. Empty otherwise.
  Eigen::MatrixXd g_id;
};

struct TrackingProblem::Cache {
  Eigen::VectorXd x;
  bool derivatives = false;
  std::vector<std::vector<NodeEval>> nodes;  ///< per trial, per interval
};

struct TrackingProblem::HessianTask {
  int t = 0, i = 0;
  Eigen::VectorXd lam, mu_tau, mu_grf, g0;
  Eigen::Vector3d mu_com = Eigen::Vector3d::Zero();
  Eigen::MatrixXd H;        ///< columns of the difference directions (eq. 110b), rows the node's columns
  std::vector<double> gn;   ///< Gauss–Newton value per local pair
};

}  // namespace sprintsim::problem
