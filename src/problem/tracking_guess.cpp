// The tracking problem's start point and the times of its variables (docs/nlp_layout.md).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

#include "hessian_slots.hpp"
#include "sprintsim/core/error.hpp"
#include "tracking_internal.hpp"

namespace sprintsim::problem {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using namespace detail_tracking;

void TrackingProblem::set_initial_guess(VectorXd x) {
  if (x.size() != 0 && x.size() != num_variables())
    throw std::invalid_argument("TrackingProblem::set_initial_guess: " + std::to_string(x.size()) + " values for " +
                                std::to_string(num_variables()) + " variables");
  warm_start_ = std::move(x);
}

Eigen::VectorXd TrackingProblem::variable_times() const {
  VectorXd t = VectorXd::Constant(num_variables(), std::numeric_limits<double>::quiet_NaN());
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const auto& b = blocks_[k];
    const double t0 = trials_[k].t0;
    for (int p = 0; p <= 3 * b.N; ++p) {
      const int i = std::min(p / 3, b.N - 1), j = p - 3 * i;
      const double tp = t0 + (i + rc_.tau[j]) * b.h;
      t.segment(b.q0 + p * n_, n_).setConstant(tp);
      t.segment(b.v0 + p * n_, n_).setConstant(tp);
      t.segment(b.F0 + p * nm_, nm_).setConstant(tp);
      t.segment(b.act0 + p * nm_, nm_).setConstant(tp);
    }
    for (int i = 0; i < b.N; ++i) {
      const double ti = t0 + i * b.h;
      t.segment(b.vd0 + i * n_, n_).setConstant(ti);
      t.segment(b.dF0 + i * nm_, nm_).setConstant(ti);
      t.segment(b.da0 + i * nm_, nm_).setConstant(ti);
      t.segment(b.res0 + i * nr, nr).setConstant(ti);
      t.segment(b.tq0 + i * nt, nt).setConstant(ti);
      t.segment(b.u0 + i * 3 * ns_, 3 * ns_).setConstant(ti);
    }
  }
  return t;
}

Eigen::VectorXd TrackingProblem::initial_guess() const { return warm_start_.size() ? warm_start_ : default_guess(); }

Eigen::VectorXd TrackingProblem::default_guess() const {
  VectorXd x = VectorXd::Zero(num_variables());
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  (void)nr;
  for (size_t t = 0; t < blocks_.size(); ++t) {
    const auto& b = blocks_[t];
    const auto& tr = trials_[t];
    for (int p = 0; p <= 3 * b.N; ++p) {
      const int i = std::min(p / 3, b.N - 1), j = p - 3 * i;
      const double time = tr.t0 + (i + rc_.tau[j]) * b.h;
      x.segment(b.q0 + p * n_, n_) = b.q_pts.row(p).transpose();
      x.segment(b.v0 + p * n_, n_) = interpolate(tr.time, tr.v, time);
      x.segment(b.F0 + p * nm_, nm_).setConstant(0.1);  // Falisse et al. 2019a
      x.segment(b.act0 + p * nm_, nm_).setConstant(0.1);
    }
    for (int i = 0; i < b.N; ++i) {
      x.segment(b.vd0 + i * n_, n_) = b.a_mesh.row(i).transpose();
      x.segment(b.dF0 + i * nm_, nm_).setConstant(0.01);
      x.segment(b.da0 + i * nm_, nm_).setConstant(0.01);
      for (int k = 0; k < nt; ++k) x[b.tq0 + i * nt + k] = b.tau_mesh(i, torque_[static_cast<size_t>(k)]);
    }
  }
  for (int k = 0; k < np_; ++k) {
    const auto [e, j] = param_[static_cast<size_t>(k)];
    x[p0_ + k] = (e < 0 ? contact_.parameters() : effects_[static_cast<size_t>(e)]->parameters())[static_cast<size_t>(j)].value;
  }
  if (o_.initial_guess == "consistent") {
    apply_parameters(x);
    VectorXd xl, xu, gl, gu;
    bounds(xl, xu, gl, gu);
    for (const auto& b : blocks_) {
      for (int p = 0; p <= 3 * b.N; ++p)
        if (nm_ > 0) {
          const VectorXd F = muscle::calc_isometric_tendon_force(*muscles_, x.segment(b.q0 + p * n_, n_), 0.1);
          x.segment(b.F0 + p * nm_, nm_) = F.cwiseMax(0.0).cwiseMin(o_.tendon_force_upper);
        }
      for (int i = 0; i < b.N; ++i) {
        const auto C = contact_.calc(model_, x.segment(b.q0 + 3 * i * n_, n_), x.segment(b.v0 + 3 * i * n_, n_));
        for (int s = 0; s < ns_; ++s)
          for (int k = 0; k < 3; ++k) {
            const int j = b.u0 + i * 3 * ns_ + 3 * s + k;
            x[j] = std::min(xu[j], std::max(xl[j], C.loads[static_cast<size_t>(s)].force[k]));
          }
      }
    }
  } else if (o_.initial_guess != "paper") {
    throw InputError("tracking: initial_guess '" + o_.initial_guess + "': expected \"paper\" or \"consistent\"");
  }
  return x;
}

}  // namespace sprintsim::problem
