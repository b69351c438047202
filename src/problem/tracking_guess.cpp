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

namespace {
/// min ‖a‖² + ρ ‖A a − b‖² over lo ≤ a ≤ hi (eq. 115b): the primal active-set method for a
/// bound-constrained convex quadratic (Nocedal & Wright, Numerical Optimization, 2nd ed., alg.
/// 16.3): H = I + ρ AᵀA is positive definite; each pass minimises over the free variables, steps
/// as far towards that minimiser as the bounds allow (fixing the one that blocks), or, at the
/// minimiser, releases the bound whose multiplier has the wrong sign.
VectorXd bounded_least_squares(const MatrixXd& A, const VectorXd& b, double lo, double hi, double rho) {
  const Eigen::Index n = A.cols();
  const MatrixXd H = MatrixXd::Identity(n, n) + rho * A.transpose() * A;
  const VectorXd g = -rho * A.transpose() * b;
  VectorXd a = VectorXd::Constant(n, std::clamp(0.1, lo, hi));
  if (!(lo < hi)) return a;  // a box of one point
  std::vector<int> state(static_cast<size_t>(n), 0);  // −1 held at lo, +1 at hi, 0 free
  for (int pass = 0; pass < 10 * static_cast<int>(n) + 20; ++pass) {
    std::vector<Eigen::Index> free;
    for (Eigen::Index i = 0; i < n; ++i)
      if (state[static_cast<size_t>(i)] == 0) free.push_back(i);
    // The minimiser x over the free variables, the others where they are held.
    VectorXd x = a;
    if (!free.empty()) {
      const auto k = static_cast<Eigen::Index>(free.size());
      MatrixXd Hf(k, k);
      VectorXd rf(k);
      VectorXd held = a;
      for (Eigen::Index f : free) held[f] = 0;
      const VectorXd Hheld = H * held;
      for (Eigen::Index r = 0; r < k; ++r) {
        rf[r] = -g[free[static_cast<size_t>(r)]] - Hheld[free[static_cast<size_t>(r)]];
        for (Eigen::Index c = 0; c < k; ++c) Hf(r, c) = H(free[static_cast<size_t>(r)], free[static_cast<size_t>(c)]);
      }
      const VectorXd xf = Hf.llt().solve(rf);
      for (Eigen::Index r = 0; r < k; ++r) x[free[static_cast<size_t>(r)]] = xf[r];
    }
    // Step towards x as far as the bounds allow.
    double alpha = 1.0;
    Eigen::Index blocking = -1;
    for (Eigen::Index f : free) {
      const double d = x[f] - a[f];
      if (d < 0 && a[f] + d < lo && (lo - a[f]) / d < alpha) alpha = (lo - a[f]) / d, blocking = f;
      if (d > 0 && a[f] + d > hi && (hi - a[f]) / d < alpha) alpha = (hi - a[f]) / d, blocking = f;
    }
    a += std::max(0.0, alpha) * (x - a);
    if (blocking >= 0) {
      a[blocking] = x[blocking] < a[blocking] ? lo : hi;
      a[blocking] = std::clamp(a[blocking], lo, hi);
      state[static_cast<size_t>(blocking)] = a[blocking] == lo ? -1 : 1;
      continue;
    }
    // At the free minimiser: release the held bound with the most wrong-signed multiplier.
    const VectorXd grad = H * a + g;
    Eigen::Index release = -1;
    double worst = 1e-12 * std::max(1.0, grad.cwiseAbs().maxCoeff());  // rounding is no reason to release
    for (Eigen::Index i = 0; i < n; ++i) {
      const int st = state[static_cast<size_t>(i)];
      const double wrong = st < 0 ? -grad[i] : st > 0 ? grad[i] : 0.0;  // > 0: moving inwards lowers the objective
      if (wrong > worst) worst = wrong, release = i;
    }
    if (release < 0) break;
    state[static_cast<size_t>(release)] = 0;
  }
  return a;
}
}  // namespace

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
  if (o_.initial_guess == "consistent" || o_.initial_guess == "static-optimization") {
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
    if (o_.initial_guess == "static-optimization" && nm_ > 0) static_optimization_guess(x);
  } else if (o_.initial_guess != "paper") {
    throw InputError("tracking: initial_guess '" + o_.initial_guess +
                     "': expected \"paper\", \"consistent\" or \"static-optimization\"");
  }
  return x;
}



/// Static optimisation of the data's joint moments (eq. 115): at each collocation point, the
/// activations of least squared sum whose tendon forces, isometric at the data's pose and linear
/// in a (F̃(a) = F̃(0) + a (F̃(1) − F̃(0))), make the tracked moments τ_mesh of the muscle-spanned
/// coordinates; F̃ from the same line; their time derivatives by differences over the interval.
void TrackingProblem::static_optimization_guess(VectorXd& x) const {
  constexpr double kRho = 10.0;  // [1/(N m)²]: 1 N m of missing moment costs as much as ten MTUs at full activation
  std::vector<int> rows;  // coordinates some MTU spans, outside the pelvis
  for (int c = 0; c < n_; ++c) {
    if (std::find(root_.begin(), root_.end(), c) != root_.end()) continue;
    for (const auto& sp : spanned_)
      if (std::find(sp.begin(), sp.end(), c) != sp.end()) {
        rows.push_back(c);
        break;
      }
  }
  for (const auto& b : blocks_) {
    std::vector<VectorXd> act(static_cast<size_t>(3 * b.N + 1)), force(act.size());
    for (int p = 0; p <= 3 * b.N; ++p) {
      const VectorXd q = x.segment(b.q0 + p * n_, n_), v = VectorXd::Zero(n_);
      const VectorXd F0 = muscle::calc_isometric_tendon_force(*muscles_, q, 0.0);
      const VectorXd F1 = muscle::calc_isometric_tendon_force(*muscles_, q, 1.0);
      const auto m = muscle::evaluate_muscles(*muscles_, q, v, VectorXd::Constant(nm_, 0.1), F0, VectorXd::Zero(nm_));
      // The data's moments at the point's time: between its interval's mesh points.
      const int i = std::min(p / 3, b.N - 1);
      const double frac = p == 3 * b.N ? 1.0 : rc_.tau[p - 3 * i];
      MatrixXd A(static_cast<Eigen::Index>(rows.size()), nm_);
      VectorXd rhs(static_cast<Eigen::Index>(rows.size()));
      for (size_t r = 0; r < rows.size(); ++r) {
        const int c = rows[r];
        A.row(static_cast<Eigen::Index>(r)) = m.dtau_dF.row(c).cwiseProduct((F1 - F0).transpose());
        const double tau = (1 - frac) * b.tau_mesh(i, c) + frac * b.tau_mesh(i + 1, c);
        rhs[static_cast<Eigen::Index>(r)] = tau - m.dtau_dF.row(c).dot(F0);
      }
      const VectorXd a = bounded_least_squares(A, rhs, o_.activation_lower, o_.activation_upper, kRho);
      act[static_cast<size_t>(p)] = a;
      force[static_cast<size_t>(p)] = (F0 + a.cwiseProduct(F1 - F0)).cwiseMax(0.0).cwiseMin(o_.tendon_force_upper);
      x.segment(b.act0 + p * nm_, nm_) = a;
      x.segment(b.F0 + p * nm_, nm_) = force[static_cast<size_t>(p)];
    }
    for (int i = 0; i < b.N; ++i) {
      const auto k0 = static_cast<size_t>(3 * i), k1 = static_cast<size_t>(3 * i + 3);
      x.segment(b.da0 + i * nm_, nm_) =
          ((act[k1] - act[k0]) / b.h).cwiseMax(-1.0 / o_.tau_deact).cwiseMin(1.0 / o_.tau_act);
      x.segment(b.dF0 + i * nm_, nm_) = ((force[k1] - force[k0]) / b.h)
                                            .cwiseMax(-o_.tendon_force_rate_bound)
                                            .cwiseMin(o_.tendon_force_rate_bound);
    }
  }
}

}  // namespace sprintsim::problem
