#include "sprintsim/problem/torque_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "sprintsim/core/error.hpp"
#include "hessian_slots.hpp"

namespace sprintsim::problem {

TorqueTrackingProblem::TorqueTrackingProblem(const model::Multibody& model, TrackingData data, TorqueTrackingWeights weights)
    : model_(model), data_(std::move(data)), w_(weights), rc_(transcription::make_flipped_radau(3)) {
  const auto& spec = model.spec();
  n_ = model.nq();
  N_ = static_cast<int>(data_.time.size()) - 1;
  if (N_ < 1) throw InputError("tracking data: at least two mesh points needed");
  if (data_.q.rows() != N_ + 1 || data_.q.cols() != n_ || static_cast<int>(data_.loads.size()) != N_ + 1)
    throw InputError("tracking data: q must be (mesh points × coordinates) and loads one entry per mesh point");
  h_ = (data_.time[N_] - data_.time[0]) / N_;
  weight_ = spec.total_mass() * spec.gravity.norm();
  if (!(weight_ > 0)) throw InputError("tracking: the model has no weight (mass or gravity zero)");
  for (int i = 1; i <= N_; ++i)
    if (std::abs(data_.time[i] - data_.time[i - 1] - h_) > 1e-6 * h_)
      throw InputError("tracking data: mesh points must be uniform in time");
  for (int c : spec.joints.front().coordinates) root_.push_back(c);
  for (int c = 0; c < n_; ++c)
    if (std::find(root_.begin(), root_.end(), c) == root_.end()) actuated_.push_back(c);
  na_ = static_cast<int>(actuated_.size());
  // Tracking scales: 10 % of each coordinate's experimental range; pelvis_tx 0.01 m (the paper's choice).
  scale_.resize(n_);
  for (int c = 0; c < n_; ++c) {
    const double range = data_.q.col(c).maxCoeff() - data_.q.col(c).minCoeff();
    scale_[c] = std::max(0.1 * range, spec.coordinates[c].motion == model::MotionType::Translational ? 1e-3 : 1e-2);
    if (spec.coordinates[c].name == "pelvis_tx") scale_[c] = 0.01;
  }
  // Layout (docs/nlp_layout.md).
  const auto names = spec.coordinate_names();
  std::vector<std::string> act_names;
  for (int c : actuated_) act_names.push_back(names[c]);
  const int points = 3 * N_ + 1;
  q0_ = layout_.variable_offset(layout_.add_variables("q", names, "trial0", points));
  v0_ = layout_.variable_offset(layout_.add_variables("v", names, "trial0", points));
  a0_ = layout_.variable_offset(layout_.add_variables("a", names, "trial0", N_));
  t0_ = layout_.variable_offset(layout_.add_variables("tau", act_names, "trial0", N_));
  layout_.add_constraints("defect_q", names, "trial0", 3 * N_);
  layout_.add_constraints("defect_v", names, "trial0", 3 * N_);
  layout_.add_constraints("dynamics", names, "trial0", N_);
  // Jacobian structure, declared once.
  auto add = [&](int r, int c, double v) {
    jac_.rows.push_back(r);
    jac_.cols.push_back(c);
    jac_constant_.push_back(v);
  };
  int row = 0;
  for (int block = 0; block < 2; ++block)
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < 3; ++j)
        for (int c = 0; c < n_; ++c, ++row) {
          for (int k = 0; k < 4; ++k) add(row, block == 0 ? qi(3 * i + k, c) : vi(3 * i + k, c), rc_.D(j, k));
          add(row, block == 0 ? vi(3 * i + j + 1, c) : ai(i, c), -h_);  // (93)
        }
  dyn_row0_ = row;
  for (int i = 0; i < N_; ++i) {
    dyn_entry_.push_back(static_cast<int>(jac_.size()));
    for (int r = 0; r < n_; ++r, ++row) {
      for (int c = 0; c < n_; ++c) add(row, qi(3 * i, c), 0.0);
      for (int c = 0; c < n_; ++c) add(row, vi(3 * i, c), 0.0);
      for (int c = 0; c < n_; ++c) add(row, ai(i, c), 0.0);
      const auto it = std::find(actuated_.begin(), actuated_.end(), r);
      if (it != actuated_.end()) add(row, ti(i, static_cast<int>(it - actuated_.begin())), -1.0);
    }
  }
  build_hessian_pattern();
}


void TorqueTrackingProblem::build_hessian_pattern() {
  detail::HessianSlots pattern(hes_);
  auto at = [&](int r, int c) { return pattern.at(r, c); };
  const double T = h_ * N_;
  for (int i = 0; i < N_; ++i) {
    std::vector<int> vars;
    for (int c = 0; c < n_; ++c) vars.push_back(qi(3 * i, c));
    for (int c = 0; c < n_; ++c) vars.push_back(vi(3 * i, c));
    for (int c = 0; c < n_; ++c) vars.push_back(ai(i, c));
    std::vector<int> slots;
    for (size_t a = 0; a < vars.size(); ++a)
      for (size_t b = 0; b <= a; ++b) slots.push_back(at(vars[a], vars[b]));
    node_vars_.push_back(vars);
    node_slot_.push_back(slots);
    for (int j = 1; j <= 3; ++j)
      for (int c = 0; c < n_; ++c) {
        const int k = qi(3 * i + j, c);
        objective_diag_.emplace_back(at(k, k), 2 * w_.tracking * h_ * rc_.weights[j - 1] / (scale_[c] * scale_[c]) / T);
      }
    for (int k = 0; k < na_; ++k) objective_diag_.emplace_back(at(ti(i, k), ti(i, k)), 2 * w_.torque / 1e4 * h_ / T);
    for (int c = 0; c < n_; ++c) objective_diag_.emplace_back(at(ai(i, c), ai(i, c)), 2 * w_.acceleration / 1e4 * h_ / T);
  }
}

void TorqueTrackingProblem::hessian_values(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda,
                                           Eigen::VectorXd& values) const {
  values = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(hes_.size()));
  for (const auto& [k, v] : objective_diag_) values[k] += sigma * v;
  for (int i = 0; i < N_; ++i) {
    Eigen::VectorXd q(n_), v(n_), a(n_);
    for (int c = 0; c < n_; ++c) {
      q[c] = x[qi(3 * i, c)];
      v[c] = x[vi(3 * i, c)];
      a[c] = x[ai(i, c)];
    }
    const Eigen::VectorXd w = lambda.segment(dyn_row0_ + i * n_, n_) / weight_;
    const Eigen::MatrixXd H = model_.calc_inverse_dynamics_hessian(q, v, a, w, data_.loads[i]);
    size_t s = 0;
    for (int aa = 0; aa < 3 * n_; ++aa)
      for (int bb = 0; bb <= aa; ++bb) values[node_slot_[i][s++]] += H(aa, bb);
  }
}

Eigen::VectorXd TorqueTrackingProblem::experimental_q(int point) const {
  const int i = std::min(point / 3, N_ - 1), j = point - 3 * i;
  const double tau = rc_.tau[j];
  return (1 - tau) * data_.q.row(i).transpose() + tau * data_.q.row(i + 1).transpose();
}

void TorqueTrackingProblem::bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl,
                                   Eigen::VectorXd& gu) const {
  xl = Eigen::VectorXd::Constant(num_variables(), -1e4);
  xu = Eigen::VectorXd::Constant(num_variables(), 1e4);
  for (int p = 0; p <= 3 * N_; ++p)
    for (int c = 0; c < n_; ++c) {
      const double lo = data_.q.col(c).minCoeff(), hi = data_.q.col(c).maxCoeff(), pad = 0.5 * (hi - lo) + 0.2;
      xl[qi(p, c)] = lo - pad;
      xu[qi(p, c)] = hi + pad;
    }
  gl = Eigen::VectorXd::Zero(num_constraints());
  gu = Eigen::VectorXd::Zero(num_constraints());
}

Eigen::VectorXd TorqueTrackingProblem::initial_guess() const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(num_variables());
  for (int p = 0; p <= 3 * N_; ++p) {
    const int i = std::min(p / 3, N_ - 1), j = p - 3 * i;
    const double tau = rc_.tau[j];
    const Eigen::VectorXd q = experimental_q(p);
    const Eigen::VectorXd v = (1 - tau) * data_.v.row(i).transpose() + tau * data_.v.row(i + 1).transpose();
    for (int c = 0; c < n_; ++c) {
      x[qi(p, c)] = q[c];
      x[vi(p, c)] = v[c];
    }
  }
  for (int i = 0; i < N_; ++i) {
    for (int c = 0; c < n_; ++c) x[ai(i, c)] = data_.a(i, c);
    const Eigen::VectorXd tau = model_.calc_inverse_dynamics(data_.q.row(i).transpose(), data_.v.row(i).transpose(),
                                                             data_.a.row(i).transpose(), data_.loads[i]);
    for (int k = 0; k < na_; ++k) x[ti(i, k)] = tau[actuated_[k]];
  }
  return x;
}

double TorqueTrackingProblem::objective(const Eigen::VectorXd& x) const {
  const double T = h_ * N_;
  double J = 0;
  for (int i = 0; i < N_; ++i) {
    for (int j = 1; j <= 3; ++j) {  // (94) Radau quadrature of the tracking term
      const int p = 3 * i + j;
      const Eigen::VectorXd qe = experimental_q(p);
      double s = 0;
      for (int c = 0; c < n_; ++c) {
        const double e = (x[qi(p, c)] - qe[c]) / scale_[c];
        s += e * e;
      }
      J += w_.tracking * h_ * rc_.weights[j - 1] * s / T;
    }
    double effort = 0, acc = 0;
    for (int k = 0; k < na_; ++k) effort += std::pow(x[ti(i, k)] / 100.0, 2);
    for (int c = 0; c < n_; ++c) acc += std::pow(x[ai(i, c)] / 100.0, 2);
    J += (w_.torque * effort + w_.acceleration * acc) * h_ / T;
  }
  return J;
}

void TorqueTrackingProblem::gradient(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  const double T = h_ * N_;
  g = Eigen::VectorXd::Zero(num_variables());
  for (int i = 0; i < N_; ++i) {
    for (int j = 1; j <= 3; ++j) {
      const int p = 3 * i + j;
      const Eigen::VectorXd qe = experimental_q(p);
      for (int c = 0; c < n_; ++c)
        g[qi(p, c)] += 2 * w_.tracking * h_ * rc_.weights[j - 1] * (x[qi(p, c)] - qe[c]) / (scale_[c] * scale_[c]) / T;
    }
    for (int k = 0; k < na_; ++k) g[ti(i, k)] += 2 * w_.torque * x[ti(i, k)] / 1e4 * h_ / T;
    for (int c = 0; c < n_; ++c) g[ai(i, c)] += 2 * w_.acceleration * x[ai(i, c)] / 1e4 * h_ / T;
  }
}

void TorqueTrackingProblem::node_dynamics(const Eigen::VectorXd& x, int i, model::InverseDynamicsDerivatives* d,
                                          Eigen::VectorXd* tau) const {
  Eigen::VectorXd q(n_), v(n_), a(n_);
  for (int c = 0; c < n_; ++c) {
    q[c] = x[qi(3 * i, c)];
    v[c] = x[vi(3 * i, c)];
    a[c] = x[ai(i, c)];
  }
  if (d) *d = model_.calc_inverse_dynamics_derivatives(q, v, a, data_.loads[i]);
  if (tau) *tau = model_.calc_inverse_dynamics(q, v, a, data_.loads[i]);
}

void TorqueTrackingProblem::constraints(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
  g = Eigen::VectorXd::Zero(num_constraints());
  int row = 0;
  for (int block = 0; block < 2; ++block)
    for (int i = 0; i < N_; ++i)
      for (int j = 0; j < 3; ++j)
        for (int c = 0; c < n_; ++c, ++row) {
          double s = 0;
          for (int k = 0; k < 4; ++k) s += rc_.D(j, k) * x[block == 0 ? qi(3 * i + k, c) : vi(3 * i + k, c)];
          g[row] = s - h_ * x[block == 0 ? vi(3 * i + j + 1, c) : ai(i, c)];
        }
  for (int i = 0; i < N_; ++i) {
    Eigen::VectorXd tau;
    node_dynamics(x, i, nullptr, &tau);
    for (int k = 0; k < na_; ++k) tau[actuated_[k]] -= x[ti(i, k)];
    for (int r = 0; r < n_; ++r) g[row + r] = tau[r] / weight_;  // rows scaled by body weight (DESIGN.md)
    row += n_;
  }
}

void TorqueTrackingProblem::jacobian_values(const Eigen::VectorXd& x, Eigen::VectorXd& values) const {
  values = Eigen::Map<const Eigen::VectorXd>(jac_constant_.data(), static_cast<Eigen::Index>(jac_constant_.size()));
  for (int i = 0; i < N_; ++i) {
    model::InverseDynamicsDerivatives d;
    node_dynamics(x, i, &d, nullptr);
    int e = dyn_entry_[i];
    for (int r = 0; r < n_; ++r) {
      for (int c = 0; c < n_; ++c) values[e++] = d.dtau_dq(r, c) / weight_;
      for (int c = 0; c < n_; ++c) values[e++] = d.dtau_dv(r, c) / weight_;
      for (int c = 0; c < n_; ++c) values[e++] = d.dtau_da(r, c) / weight_;
      if (std::find(actuated_.begin(), actuated_.end(), r) != actuated_.end()) values[e++] = -1.0 / weight_;
    }
  }
}

Eigen::MatrixXd TorqueTrackingProblem::mesh_q(const Eigen::VectorXd& x) const {
  Eigen::MatrixXd q(N_ + 1, n_);
  for (int i = 0; i <= N_; ++i)
    for (int c = 0; c < n_; ++c) q(i, c) = x[qi(3 * i, c)];
  return q;
}

double TorqueTrackingProblem::max_root_residual(const Eigen::VectorXd& x) const {
  double worst = 0;
  for (int i = 0; i < N_; ++i) {
    Eigen::VectorXd tau;
    node_dynamics(x, i, nullptr, &tau);
    for (int c : root_) worst = std::max(worst, std::abs(tau[c]));
  }
  return worst;
}

}  // namespace sprintsim::problem
