#include "sprintsim/model/inverse_kinematics.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "sprintsim/core/error.hpp"

namespace sprintsim::model {

InverseKinematicsSolver::InverseKinematicsSolver(const Multibody& model, std::vector<int> markers,
                                                 std::vector<double> weights, std::vector<bool> locked)
    : model_(model), markers_(std::move(markers)), weights_(std::move(weights)) {
  SPRINTSIM_ASSERT(markers_.size() == weights_.size(), "IK: one weight per marker");
  SPRINTSIM_ASSERT(static_cast<int>(locked.size()) == model.nq(), "IK: one lock flag per coordinate");
  for (int i = 0; i < model.nq(); ++i)
    if (!locked[i]) free_.push_back(i);
  for (int m : markers_) {
    bodies_.push_back(model.spec().markers[m].body);
    points_.push_back(model.spec().markers[m].location);
  }
}

IkFrameResult InverseKinematicsSolver::solve(const Eigen::Matrix3Xd& targets, const Eigen::VectorXd& q_init) const {
  const auto& coords = model_.spec().coordinates;
  const Eigen::Index k = static_cast<Eigen::Index>(markers_.size());
  const Eigen::Index nf = static_cast<Eigen::Index>(free_.size());
  Eigen::VectorXd w(3 * k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const bool present = targets.col(i).allFinite();
    w.segment<3>(3 * i).setConstant(present ? std::sqrt(weights_[i]) : 0.0);
  }
  auto clamp = [&](Eigen::VectorXd& q) {
    for (int c : free_)
      if (coords[c].clamped) q[c] = std::min(std::max(q[c], coords[c].range_min), coords[c].range_max);
  };
  auto residual = [&](const Eigen::VectorXd& q, Eigen::MatrixXd* J) {
    Eigen::Matrix3Xd x;
    model_.calc_stations(q, bodies_, points_, x, J);
    Eigen::VectorXd r(3 * k);
    for (Eigen::Index i = 0; i < k; ++i) {
      const Eigen::Vector3d e = targets.col(i).allFinite() ? Eigen::Vector3d(x.col(i) - targets.col(i))
                                                           : Eigen::Vector3d::Zero();
      r.segment<3>(3 * i) = e;
    }
    return Eigen::VectorXd(w.cwiseProduct(r));
  };
  IkFrameResult out;
  Eigen::VectorXd q = q_init;
  clamp(q);
  Eigen::MatrixXd Jfull;
  Eigen::VectorXd r = residual(q, &Jfull);
  double cost = r.squaredNorm();
  double lambda = 1e-3;
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    Eigen::MatrixXd J(3 * k, nf);
    for (Eigen::Index c = 0; c < nf; ++c) J.col(c) = w.cwiseProduct(Jfull.col(free_[c]));
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool accepted = false;
    double step = 0;
    for (int tries = 0; tries < 30 && !accepted; ++tries) {
      Eigen::MatrixXd A = H;
      A.diagonal() += lambda * (H.diagonal().array() + 1e-9).matrix();
      const Eigen::VectorXd dq = -A.ldlt().solve(g);
      Eigen::VectorXd q_new = q;
      for (Eigen::Index c = 0; c < nf; ++c) q_new[free_[c]] += dq[c];
      clamp(q_new);
      Eigen::MatrixXd J_new;
      const Eigen::VectorXd r_new = residual(q_new, &J_new);
      const double cost_new = r_new.squaredNorm();
      if (cost_new <= cost) {
        step = (q_new - q).norm();
        q = q_new;
        r = r_new;
        Jfull = J_new;
        const double decrease = cost - cost_new;
        cost = cost_new;
        lambda = std::max(lambda / 3.0, 1e-12);
        accepted = true;
        if (decrease <= 1e-16 * std::max(cost, 1e-12)) step = 0;
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted || step < step_tolerance) {
      out.converged = accepted || lambda > 1e6;
      break;
    }
  }
  out.q = q;
  out.total_squared_error = cost;
  Eigen::Matrix3Xd x;
  model_.calc_stations(q, bodies_, points_, x, nullptr);
  double sum = 0;
  int present = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    if (!targets.col(i).allFinite()) continue;
    const double e = (x.col(i) - targets.col(i)).norm();
    sum += e * e;
    out.max_error = std::max(out.max_error, e);
    ++present;
  }
  out.rms_error = present ? std::sqrt(sum / present) : 0.0;
  return out;
}

}  // namespace sprintsim::model
