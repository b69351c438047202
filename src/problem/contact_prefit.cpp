// The contact pre-fit (docs/theory.md "The contact pre-fit", eqs. 114a–c).
#include "sprintsim/problem/contact_prefit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace sprintsim::problem {

namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

Eigen::Matrix3d skew(const Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

struct Sample {
  VectorXd q, v;
  Vector3d force, moment, point;
};

/// The stacked scaled residuals (eq. 114a) and, when J is given, their Jacobian over `free`.
struct Fit {
  const model::Multibody& model;
  effects::FootContact& contact;
  const std::vector<Sample>& samples;
  const std::vector<int>& free;
  double force_scale, moment_scale, plane_scale, horizontal_weight;
  /// Per force component, its residual weight (x, z horizontal).
  Vector3d force_weights() const { return Vector3d(horizontal_weight, 1.0, horizontal_weight) / force_scale; }

  int rows() const {
    return 6 * static_cast<int>(samples.size()) + std::max(0, static_cast<int>(contact.layout().spheres.size()) - 1);
  }
  void set(const VectorXd& p) const {
    for (size_t j = 0; j < free.size(); ++j) contact.assign(free[j], p[static_cast<Eigen::Index>(j)]);
  }
  /// Residuals r (rows()) and Jacobian ∂r/∂p over the free parameters (when J is not null).
  void eval(VectorXd& r, MatrixXd* J) const {
    const int np = static_cast<int>(contact.parameters().size()), nf = static_cast<int>(free.size());
    r.setZero(rows());
    if (J) J->setZero(rows(), nf);
    for (size_t k = 0; k < samples.size(); ++k) {
      const Sample& s = samples[k];
      const auto out = contact.calc(model, s.q, s.v);
      Vector3d F = Vector3d::Zero(), M = Vector3d::Zero();
      MatrixXd dF = MatrixXd::Zero(3, np), dM = MatrixXd::Zero(3, np);
      for (const auto& L : out.loads) {
        F += L.force;
        M += (L.point - s.point).cross(L.force);
        if (J) {
          dF += L.dforce_dp;
          dM += skew(L.point - s.point) * L.dforce_dp - skew(L.force) * L.dpoint_dp;
        }
      }
      const int row = 6 * static_cast<int>(k);
      const Vector3d wf = force_weights();
      r.segment<3>(row) = (F - s.force).cwiseProduct(wf);
      r.segment<3>(row + 3) = (M - s.moment) / moment_scale;
      if (J)
        for (int j = 0; j < nf; ++j) {
          J->block<3, 1>(row, j) = dF.col(free[static_cast<size_t>(j)]).cwiseProduct(wf);
          J->block<3, 1>(row + 3, j) = dM.col(free[static_cast<size_t>(j)]) / moment_scale;
        }
    }
    VectorXd plane;
    MatrixXd dplane;
    contact.calc_plane_constraint(model, plane, dplane);
    const int row = 6 * static_cast<int>(samples.size());
    r.segment(row, plane.size()) = plane / plane_scale;
    if (J)
      for (int j = 0; j < nf; ++j)
        J->block(row, j, plane.size(), 1) = dplane.col(free[static_cast<size_t>(j)]) / plane_scale;
  }
};

std::vector<Sample> stance_samples(const std::vector<TrackedTrial>& trials, double margin) {
  std::vector<Sample> out;
  for (const auto& tr : trials) {
    if (!(tr.takeoff > tr.touchdown)) continue;
    for (Eigen::Index k = 0; k < tr.time.size(); ++k) {
      const double t = tr.time[k];
      if (t < tr.touchdown - margin || t > tr.takeoff + margin) continue;
      out.push_back({tr.q.row(k).transpose(), tr.v.row(k).transpose(), tr.grf_force.row(k).transpose(),
                     tr.grf_moment.row(k).transpose(), tr.moment_point});
    }
  }
  return out;
}

void force_rmsd(const Fit& fit, const std::vector<Sample>& samples, Vector3d& rmsd) {
  VectorXd r;
  fit.eval(r, nullptr);
  rmsd.setZero();
  for (size_t k = 0; k < samples.size(); ++k)
    rmsd += r.segment<3>(6 * static_cast<Eigen::Index>(k)).cwiseQuotient(fit.force_weights()).cwiseAbs2();
  rmsd = (rmsd / std::max<double>(1.0, static_cast<double>(samples.size()))).cwiseSqrt();
}

}  // namespace

ContactPrefitResult prefit_contact(const model::Multibody& model, effects::FootContact& contact,
                                   const std::vector<TrackedTrial>& trials, const ContactPrefitOptions& o) {
  ContactPrefitResult res;
  std::vector<int> free;
  for (size_t j = 0; j < contact.parameters().size(); ++j)
    if (contact.parameters()[j].calibrate) {
      free.push_back(static_cast<int>(j));
      res.names.push_back(contact.parameters()[j].name);
    }
  const auto samples = stance_samples(trials, o.margin);
  res.samples = static_cast<int>(samples.size());
  const int nf = static_cast<int>(free.size());
  res.before.resize(nf);
  for (int j = 0; j < nf; ++j) res.before[j] = contact.parameters()[static_cast<size_t>(free[static_cast<size_t>(j)])].value;
  res.after = res.before;
  if (nf == 0 || samples.empty()) return res;
  const double weight = model.spec().total_mass() * model.spec().gravity.norm();
  const Fit fit{model, contact, samples, free, weight, weight * o.moment_length, o.plane_tolerance, o.horizontal_weight};
  VectorXd lo(nf), hi(nf), scale(nf);
  for (int j = 0; j < nf; ++j) {
    const auto& P = contact.parameters()[static_cast<size_t>(free[static_cast<size_t>(j)])];
    lo[j] = P.lower;
    hi[j] = P.upper;
    scale[j] = std::max(P.upper - P.lower, 1e-12);
  }
  // Projected Levenberg–Marquardt in the variables p / (upper − lower) (eq. 114b).
  VectorXd p = res.before.cwiseMax(lo).cwiseMin(hi), r, r_try;
  MatrixXd J;
  fit.set(p);
  fit.eval(r, &J);
  force_rmsd(fit, samples, res.force_rmsd_before);
  double cost = 0.5 * r.squaredNorm();
  res.cost_before = cost;
  // Where the sphere heights are free, first the best common shift of them (eq. 114b): the
  // force of a sphere above the ground has almost no gradient, and one deep in it saturates.
  std::vector<int> heights;
  for (int j = 0; j < nf; ++j) {
    const auto& name = res.names[static_cast<size_t>(j)];
    if (name.size() > 2 && name.compare(name.size() - 2, 2, "_y") == 0) heights.push_back(j);
  }
  if (!heights.empty()) {
    auto shifted = [&](double d) {
      VectorXd ps = p;
      for (int j : heights) ps[j] = std::clamp(p[j] + d, lo[j], hi[j]);
      return ps;
    };
    auto cost_at = [&](const VectorXd& ps) {
      fit.set(ps);
      fit.eval(r_try, nullptr);
      const double c = 0.5 * r_try.squaredNorm();
      return std::isfinite(c) ? c : std::numeric_limits<double>::infinity();
    };
    double best = 0, best_cost = cost;
    for (double step : {0.002, 0.00025}) {
      const double centre = best;
      for (int k = -15; k <= 15; ++k) {
        const double d = centre + k * step;
        if (step < 0.002 && std::abs(k) > 8) continue;
        const double c = cost_at(shifted(d));
        if (c < best_cost) best_cost = c, best = d;
      }
    }
    p = shifted(best);
    fit.set(p);
    fit.eval(r, &J);
    cost = 0.5 * r.squaredNorm();
  }
  // The prior on the sphere coordinates (eq. 114b): ½ Σ ((p_j − p̄_j) / s)², p̄ the start
  // after the common height shift; stiffness and dissipation are free within their bounds.
  const VectorXd p_ref = p;
  VectorXd prior_w = VectorXd::Zero(nf);
  for (int j = 0; j < nf; ++j) {
    const auto& name = res.names[static_cast<size_t>(j)];
    if (name != "stiffness" && name != "dissipation" && o.position_prior > 0) prior_w[j] = 1.0 / o.position_prior;
  }
  auto prior_cost = [&](const VectorXd& pp) { return 0.5 * (pp - p_ref).cwiseProduct(prior_w).squaredNorm(); };
  double mu = 1e-3;
  for (int it = 0; it < o.max_iterations; ++it) {
    const MatrixXd Js = J * scale.asDiagonal();
    MatrixXd A = Js.transpose() * Js;
    VectorXd g = Js.transpose() * r;
    const VectorXd ws = prior_w.cwiseProduct(scale);  // the prior's Jacobian in the scaled variables
    A.diagonal() += ws.cwiseAbs2();
    g += ws.cwiseProduct((p - p_ref).cwiseProduct(prior_w));
    bool accepted = false;
    // Rejected steps raise μ until the step is a short gradient step (μ up to 1e12: diag(A) scaling).
    while (!accepted && mu < 1e12) {
      MatrixXd Ad = A;
      Ad.diagonal() += mu * (A.diagonal().array() + 1e-12).matrix();
      const VectorXd step = -Ad.ldlt().solve(g);
      const VectorXd p_try = (p + scale.cwiseProduct(step)).cwiseMax(lo).cwiseMin(hi);
      fit.set(p_try);
      fit.eval(r_try, nullptr);
      const double c_try = 0.5 * r_try.squaredNorm() + prior_cost(p_try);
      if (std::isfinite(c_try) && c_try < cost) {
        const double gain = cost - c_try;
        p = p_try;
        cost = c_try;
        mu = std::max(1e-9, mu / 3);
        accepted = true;
        res.iterations = it + 1;
        if (gain < 1e-8 * std::max(cost, 1e-12)) it = o.max_iterations;  // converged
      } else {
        mu *= 4;
      }
    }
    fit.set(p);
    if (!accepted) break;
    fit.eval(r, &J);
  }
  fit.set(p);
  res.after = p;
  res.cost_after = cost;
  force_rmsd(fit, samples, res.force_rmsd_after);
  // The vertical force relative to the measured range (the verdict's measure).
  double fmin = 1e300, fmax = -1e300;
  for (const auto& s : samples) fmin = std::min(fmin, s.force.y()), fmax = std::max(fmax, s.force.y());
  const double range = std::max(fmax - fmin, 1e-9);
  res.vertical_percent_before = 100 * res.force_rmsd_before.y() / range;
  res.vertical_percent_after = 100 * res.force_rmsd_after.y() / range;
  // Kept only where it explains the plate clearly better (eq. 114c): a fit at fixed kinematics
  // that cannot (a foot whose IK rolls through the floor) pushes the parameters to their bounds
  // and gives the solve a worse start than the layout's.
  res.kept = res.force_rmsd_after.y() <= o.keep_ratio * res.force_rmsd_before.y();
  if (!res.kept) fit.set(res.before.cwiseMax(lo).cwiseMin(hi));
  return res;
}

void contact_prefit_residuals(const model::Multibody& model, effects::FootContact& contact,
                              const std::vector<TrackedTrial>& trials, const ContactPrefitOptions& o,
                              VectorXd& residuals, MatrixXd* jacobian) {
  std::vector<int> free;
  for (size_t j = 0; j < contact.parameters().size(); ++j)
    if (contact.parameters()[j].calibrate) free.push_back(static_cast<int>(j));
  const auto samples = stance_samples(trials, o.margin);
  const double weight = model.spec().total_mass() * model.spec().gravity.norm();
  const Fit fit{model, contact, samples, free, weight, weight * o.moment_length, o.plane_tolerance, o.horizontal_weight};
  fit.eval(residuals, jacobian);
}

std::string describe(const ContactPrefitResult& r) {
  std::ostringstream out;
  char line[512];
  if (r.fitted() && !r.kept) {
    std::snprintf(line, sizeof line,
                  "contact pre-fit: not kept (%d samples, %d iterations: the vertical force's RMS difference from the "
                  "plate %.0f N -> %.0f N, %.1f %% -> %.1f %% of its range, falls by less than the ratio kept); the solve "
                  "starts from the layout's values\n",
                  r.samples, r.iterations, r.force_rmsd_before.y(), r.force_rmsd_after.y(), r.vertical_percent_before,
                  r.vertical_percent_after);
    out << line;
    return out.str();
  }
  if (!r.fitted()) {
    out << "contact pre-fit: skipped (" << (r.names.empty() ? "no contact parameter is calibrated" : "no stance sample in the data")
        << ")\n";
    return out.str();
  }
  std::snprintf(line, sizeof line,
                "contact pre-fit: %d samples of the stance, %d iterations: the contact model's force at the data's "
                "kinematics, RMS difference from the plate x/y/z %.0f/%.0f/%.0f N -> %.0f/%.0f/%.0f N (vertical %.1f %% -> %.1f %% of its range)\n",
                r.samples, r.iterations, r.force_rmsd_before.x(), r.force_rmsd_before.y(), r.force_rmsd_before.z(),
                r.force_rmsd_after.x(), r.force_rmsd_after.y(), r.force_rmsd_after.z(), r.vertical_percent_before,
                r.vertical_percent_after);
  out << line;
  out << "contact pre-fit: parameters";
  for (size_t j = 0; j < r.names.size(); ++j) {
    const auto n = static_cast<Eigen::Index>(j);
    if (r.names[j] != "stiffness" && r.names[j] != "dissipation") continue;
    std::snprintf(line, sizeof line, " %s %.4g -> %.4g;", r.names[j].c_str(), r.before[n], r.after[n]);
    out << line;
  }
  double moved = 0;
  for (size_t j = 0; j < r.names.size(); ++j)
    if (r.names[j] != "stiffness" && r.names[j] != "dissipation")
      moved = std::max(moved, std::abs(r.after[static_cast<Eigen::Index>(j)] - r.before[static_cast<Eigen::Index>(j)]));
  std::snprintf(line, sizeof line, " sphere coordinates moved by up to %.1f mm\n", 1000 * moved);
  out << line;
  return out.str();
}

}  // namespace sprintsim::problem
