// The tracking problem's bounds and row scales (DESIGN.md "Bounds", docs/theory.md eqs. 108–109).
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

void TrackingProblem::bounds(VectorXd& xl, VectorXd& xu, VectorXd& gl, VectorXd& gu) const {
  xl = VectorXd::Constant(num_variables(), -kInf);
  xu = VectorXd::Constant(num_variables(), kInf);
  const int nr = static_cast<int>(reserve_.size()), nt = static_cast<int>(torque_.size());
  for (const auto& b : blocks_) {
    const int P = 3 * b.N + 1;
    for (int p = 0; p < P; ++p) {
      xl.segment(b.q0 + p * n_, n_) = b.q_lo;
      xu.segment(b.q0 + p * n_, n_) = b.q_hi;
      xl.segment(b.v0 + p * n_, n_) = b.v_lo;
      xu.segment(b.v0 + p * n_, n_) = b.v_hi;
      xl.segment(b.F0 + p * nm_, nm_).setZero();
      xu.segment(b.F0 + p * nm_, nm_).setConstant(o_.tendon_force_upper);
      xl.segment(b.act0 + p * nm_, nm_).setConstant(o_.activation_lower);
      xu.segment(b.act0 + p * nm_, nm_).setConstant(o_.activation_upper);
    }
    for (int i = 0; i < b.N; ++i) {
      xl.segment(b.vd0 + i * n_, n_) = b.a_lo;
      xu.segment(b.vd0 + i * n_, n_) = b.a_hi;
      xl.segment(b.dF0 + i * nm_, nm_).setConstant(-o_.tendon_force_rate_bound);
      xu.segment(b.dF0 + i * nm_, nm_).setConstant(o_.tendon_force_rate_bound);
      xl.segment(b.da0 + i * nm_, nm_).setConstant(-1.0 / o_.tau_deact);
      xu.segment(b.da0 + i * nm_, nm_).setConstant(1.0 / o_.tau_act);
      for (int k = 0; k < nr; ++k) {
        xl[b.res0 + i * nr + k] = -reserve_scale_[static_cast<size_t>(k)];
        xu[b.res0 + i * nr + k] = reserve_scale_[static_cast<size_t>(k)];
      }
      for (int k = 0; k < nt; ++k) {
        xl[b.tq0 + i * nt + k] = -b.torque_bound[k];
        xu[b.tq0 + i * nt + k] = b.torque_bound[k];
      }
      for (int s = 0; s < ns_; ++s)
        for (int k = 0; k < 3; ++k) {
          const int j = b.u0 + i * 3 * ns_ + 3 * s + k;
          xl[j] = k == 1 ? -0.05 * weight_ : -o_.grf_bound_bw * weight_;
          xu[j] = o_.grf_bound_bw * weight_;
        }
    }
  }
  for (int k = 0; k < np_; ++k) {
    const auto [e, j] = param_[static_cast<size_t>(k)];
    const auto& par = (e < 0 ? contact_.parameters() : effects_[static_cast<size_t>(e)]->parameters())[static_cast<size_t>(j)];
    xl[p0_ + k] = par.lower;
    xu[p0_ + k] = par.upper;
  }
  gl = VectorXd::Zero(num_constraints());
  gu = VectorXd::Zero(num_constraints());
  for (const auto& b : blocks_)
    for (int i = 0; i < b.N; ++i)
      for (int k = 0; k < nm_; ++k) {
        gu[b.racts0 + i * 2 * nm_ + 2 * k] = kInf;       // ȧ + a/τ_deact ≥ 0
        gl[b.racts0 + i * 2 * nm_ + 2 * k + 1] = -kInf;  // ȧ − (1 − a)/τ_act ≤ 0 (its constant moves to the bound)
        gu[b.racts0 + i * 2 * nm_ + 2 * k + 1] = 1.0 / o_.tau_act;
      }
}

Eigen::VectorXd TrackingProblem::row_scale() const {
  VectorXd r = VectorXd::Ones(num_constraints());
  const double bwh = weight_ * o_.height;
  const auto& coords = model_.spec().coordinates;
  for (const auto& b : blocks_) {
    for (int p = 0; p < 3 * b.N; ++p)
      for (int c = 0; c < n_; ++c) {
        r[b.rq0 + p * n_ + c] = 2.0 / (b.v_hi[c] - b.v_lo[c]);
        r[b.rv0 + p * n_ + c] = 2.0 / (b.a_hi[c] - b.a_lo[c]);
      }
    for (int p = 0; p < 3 * b.N * nm_; ++p) {
      r[b.rF0 + p] = 1.0 / o_.tendon_force_rate_bound;
      r[b.ra0 + p] = o_.tau_act;
    }
    for (int i = 0; i < b.N; ++i) {
      for (int c = 0; c < n_; ++c)
        r[b.rdyn0 + i * n_ + c] =
            coords[static_cast<size_t>(c)].motion == model::MotionType::Translational ? 1.0 / weight_ : 1.0 / bwh;
      for (int k = 0; k < 2 * nm_; ++k) r[b.racts0 + i * 2 * nm_ + k] = o_.tau_act;
      for (int k = 0; k < 3 * ns_; ++k) r[b.rcon0 + i * 3 * ns_ + k] = 1.0 / weight_;
    }
  }
  if (rplane0_ >= 0)
    for (int k = 0; k < ns_ - 1; ++k) r[rplane0_ + k] = 100.0;  // per cm
  return r;
}

/// The trial's data on the collocation grid and at the mesh points, their scales, the bounds
/// (DESIGN.md "Bounds", docs/theory.md eq. 108) and the untracked coordinates.
void TrackingProblem::fill_trial_data(const TrackedTrial& tr, TrialBlock& b) const {
  const auto& spec = model_.spec();
  const auto names = spec.coordinate_names();
  const int P = 3 * b.N + 1;
  // Experimental data on the grid, scales and bounds (DESIGN.md "Bounds").
  b.q_pts.resize(P, n_);
  for (int p = 0; p < P; ++p) {
    const int i = std::min(p / 3, b.N - 1), j = p - 3 * i;
    b.q_pts.row(p) = interpolate(tr.time, tr.q, tr.t0 + (i + rc_.tau[j]) * b.h).transpose();
  }
  b.q_mesh.resize(b.N + 1, n_);
  b.v_mesh.resize(b.N + 1, n_);
  b.a_mesh.resize(b.N + 1, n_);
  b.f_mesh.resize(b.N + 1, 3);
  b.m_mesh.resize(b.N + 1, 3);
  b.tau_mesh.resize(b.N + 1, n_);
  for (int i = 0; i <= b.N; ++i) {
    const double t = tr.t0 + i * b.h;
    b.q_mesh.row(i) = interpolate(tr.time, tr.q, t).transpose();
    b.v_mesh.row(i) = interpolate(tr.time, tr.v, t).transpose();
    b.a_mesh.row(i) = interpolate(tr.time, tr.a, t).transpose();
    b.f_mesh.row(i) = interpolate(tr.time, tr.grf_force, t).transpose();
    b.m_mesh.row(i) = interpolate(tr.time, tr.grf_moment, t).transpose();
    b.tau_mesh.row(i) = interpolate(tr.time, tr.joint_moments, t).transpose();
  }
  b.q_scale.resize(n_);
  b.q_weight = VectorXd::Ones(n_);
  for (const auto& [name, f] : o_.coordinate_weights) b.q_weight[spec.find_coordinate(name)] = f;
  b.a_scale.resize(n_);
  b.tau_scale.resize(n_);
  b.q_lo.resize(n_), b.q_hi.resize(n_), b.v_lo.resize(n_), b.v_hi.resize(n_), b.a_lo.resize(n_), b.a_hi.resize(n_);
  for (int c = 0; c < n_; ++c) {
    const bool tr_c = spec.coordinates[static_cast<size_t>(c)].motion == model::MotionType::Translational;
    b.q_scale[c] = std::max(0.1 * range_of(b.q_pts, c), tr_c ? 1e-3 : 1.745e-2);
    if (names[static_cast<size_t>(c)] == "pelvis_tx") b.q_scale[c] = 0.01;  // the paper's 0.01 m
    b.a_scale[c] = std::max(0.1 * range_of(b.a_mesh, c), 1.0);
    b.tau_scale[c] = std::max(0.1 * range_of(b.tau_mesh, c), 1.0);
    auto box = [&](const MatrixXd& M, double floor, double& lo, double& hi) {
      const double mn = M.col(c).minCoeff(), mx = M.col(c).maxCoeff(), pad = std::max(o_.bound_margin * (mx - mn), floor);
      lo = mn - pad;
      hi = mx + pad;
    };
    box(b.q_pts, tr_c ? 0.02 : 0.05, b.q_lo[c], b.q_hi[c]);
    {  // Never beyond the model's range, nor the limits given (the polynomials' box), yet always
       // containing the data themselves.
      const auto& cs = spec.coordinates[static_cast<size_t>(c)];
      double lo = cs.range_min, hi = cs.range_max;
      if (auto it = o_.coordinate_limits.find(cs.name); it != o_.coordinate_limits.end())
        lo = std::max(lo, it->second.first), hi = std::min(hi, it->second.second);
      if (hi > lo) {
        const double mn = b.q_pts.col(c).minCoeff(), mx = b.q_pts.col(c).maxCoeff();
        b.q_lo[c] = std::min(std::max(b.q_lo[c], lo), mn);
        b.q_hi[c] = std::max(std::min(b.q_hi[c], hi), mx);
      }
    }
    box(tr.v, tr_c ? 0.2 : 0.5, b.v_lo[c], b.v_hi[c]);
    box(tr.a, 5.0, b.a_lo[c], b.a_hi[c]);
    // A coordinate the data hold constant (locked in IK: MTPs, wrists in the Dorn data) was not
    // measured: it is free within the model's range and not tracked (its weight is zero) —
    // unless the trial's track_constant names it (the data really hold it there).
    const auto& cs = spec.coordinates[static_cast<size_t>(c)];
    const bool keep = std::find(tr.track_constant.begin(), tr.track_constant.end(), cs.name) != tr.track_constant.end();
    if (!keep && range_of(b.q_pts, c) < 1e-9 && range_of(tr.q, c) < 1e-9) {
      b.q_lo[c] = std::max(cs.range_min, b.q_pts(0, c) - (tr_c ? 0.1 : 1.0));
      b.q_hi[c] = std::min(cs.range_max, b.q_pts(0, c) + (tr_c ? 0.1 : 1.0));
      if (!(b.q_hi[c] > b.q_lo[c])) b.q_lo[c] = b.q_pts(0, c) - 0.05, b.q_hi[c] = b.q_pts(0, c) + 0.05;
      b.v_lo[c] = -20, b.v_hi[c] = 20;
      b.a_lo[c] = -2000, b.a_hi[c] = 2000;
      b.a_scale[c] = 200;
      b.untracked.push_back(c);
    }
  }
  // The COM of the data's q (eq. 107b); scaled as the pelvis translations are: 0.01 m fore-aft
  // (the paper's pelvis_tx scale), a tenth of the range (at least 1 mm) vertically and sideways.
  b.com_mesh.resize(b.N + 1, 3);
  for (int i = 0; i <= b.N; ++i) b.com_mesh.row(i) = model_.calc_com(VectorXd(b.q_mesh.row(i).transpose())).transpose();
  b.com_scale = Vector3d(0.01, std::max(0.1 * range_of(b.com_mesh, 1), 1e-3), std::max(0.1 * range_of(b.com_mesh, 2), 1e-3));
  b.f_scale.resize(3);
  b.m_scale.resize(3);
  for (int k = 0; k < 3; ++k) {
    b.f_scale[k] = std::max(0.1 * range_of(b.f_mesh, k), 10.0);
    b.m_scale[k] = std::max(0.1 * range_of(b.m_mesh, k), 1.0);
  }
  // The reserves' cost w₄/bound²; the probe's pelvis residuals cost as much as a GRF error of the
  // same size (eq. 108a): w₁ ω_G/s_a² for the force along axis a, and for a moment that of a
  // fore-aft GRF error acting at the pelvis's height above the ground (half the body height).
  b.res_cost.resize(static_cast<Eigen::Index>(reserve_.size()));
  int axis = 0;
  for (size_t r = 0; r < reserve_.size(); ++r) {
    const int c = reserve_[r];
    const bool root = std::find(root_.begin(), root_.end(), c) != root_.end();
    double cost = o_.weights.w[3] / (reserve_scale_[r] * reserve_scale_[r]);
    if (root) {
      const bool force = spec.coordinates[static_cast<size_t>(c)].motion == model::MotionType::Translational;
      const double s = force ? b.f_scale[std::min(axis++, 2)] : b.f_scale[0] * 0.5 * o_.height;
      cost = o_.weights.w[0] * o_.grf_weight / (s * s);
    }
    b.res_cost[static_cast<Eigen::Index>(r)] = cost;
  }
  b.torque_bound.resize(static_cast<Eigen::Index>(torque_.size()));
  for (size_t k = 0; k < torque_.size(); ++k)
    b.torque_bound[static_cast<Eigen::Index>(k)] = 1.5 * tr.joint_moments.col(torque_[k]).cwiseAbs().maxCoeff() + 10.0;
}

}  // namespace sprintsim::problem
