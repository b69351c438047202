#include "sprintsim/muscle/muscle_set.hpp"

#include <cmath>

#include "sprintsim/core/error.hpp"

namespace sprintsim::muscle {

namespace {
Eigen::VectorXd local_q(const MtuPolynomial& p, const Eigen::VectorXd& q) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(p.coordinate_index.size()));
  for (size_t j = 0; j < p.coordinate_index.size(); ++j) x[static_cast<Eigen::Index>(j)] = q[p.coordinate_index[j]];
  return x;
}
void check_set(const MuscleSet& s) {
  if (s.names.size() != s.parameters.size() || s.names.size() != s.paths.size())
    throw std::logic_error("MuscleSet: names, parameters and paths must have one entry per MTU");
  for (const auto& p : s.paths)
    if (p.coordinate_index.size() != p.coordinates.size())
      throw InputError("polynomial of " + p.muscle + " is not bound to the model's coordinates");
}
}  // namespace

MuscleSetEvaluation evaluate_muscles(const MuscleSet& s, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                     const Eigen::VectorXd& a, const Eigen::VectorXd& F, const Eigen::VectorXd& dF) {
  check_set(s);
  const auto nm = static_cast<Eigen::Index>(s.names.size());
  const Eigen::Index nq = s.nq;
  MuscleSetEvaluation e;
  e.length.resize(nm);
  e.speed.resize(nm);
  e.moment_arms = Eigen::MatrixXd::Zero(nm, nq);
  e.residual.resize(nm);
  e.dres_da.resize(nm);
  e.dres_dF.resize(nm);
  e.dres_ddF.resize(nm);
  e.dres_dq = Eigen::MatrixXd::Zero(nm, nq);
  e.dres_dv = Eigen::MatrixXd::Zero(nm, nq);
  e.tau = Eigen::VectorXd::Zero(nq);
  e.dtau_dq = Eigen::MatrixXd::Zero(nq, nq);
  e.dtau_dF = Eigen::MatrixXd::Zero(nq, nm);
  for (Eigen::Index i = 0; i < nm; ++i) {
    const auto& P = s.paths[static_cast<size_t>(i)];
    const auto& idx = P.coordinate_index;
    const auto pv = calc_polynomial(P, local_q(P, q), true);
    double speed = 0;  // vᴹᵀ = Σ ∂L/∂q_j v_j (eq. 79)
    for (size_t j = 0; j < idx.size(); ++j) speed += pv.dlength[static_cast<Eigen::Index>(j)] * v[idx[j]];
    e.length[i] = pv.length;
    e.speed[i] = speed;
    const auto& mp = s.parameters[static_cast<size_t>(i)];
    const auto eq = calc_equilibrium(mp, a[i], F[i], dF[i], pv.length, speed);
    e.residual[i] = eq.residual;
    e.dres_da[i] = eq.jacobian(0, 0);
    e.dres_dF[i] = eq.jacobian(0, 1);
    e.dres_ddF[i] = eq.jacobian(0, 2);
    const double dh_dl = eq.jacobian(0, 3), dh_dv = eq.jacobian(0, 4);
    const double FT = mp.max_isometric_force * F[i];
    for (size_t j = 0; j < idx.size(); ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const double r = -pv.dlength[jj];
      e.moment_arms(i, idx[j]) = r;
      e.tau[idx[j]] += r * FT;  // (80)
      e.dtau_dF(idx[j], i) = r * mp.max_isometric_force;
      // ∂vᴹᵀ/∂q_k = Σ_j ∂²L/∂q_j∂q_k v_j
      double dspeed_dqj = 0;
      for (size_t k = 0; k < idx.size(); ++k)
        dspeed_dqj += pv.d2length(static_cast<Eigen::Index>(k), jj) * v[idx[k]];
      e.dres_dq(i, idx[j]) = dh_dl * pv.dlength[jj] + dh_dv * dspeed_dqj;  // (81)
      e.dres_dv(i, idx[j]) = dh_dv * pv.dlength[jj];
      for (size_t k = 0; k < idx.size(); ++k)
        e.dtau_dq(idx[j], idx[k]) -= pv.d2length(jj, static_cast<Eigen::Index>(k)) * FT;
    }
  }
  return e;
}

Eigen::VectorXd calc_isometric_tendon_force(const MuscleSet& s, const Eigen::VectorXd& q, double a) {
  check_set(s);
  const auto nm = static_cast<Eigen::Index>(s.names.size());
  Eigen::VectorXd F(nm);
  for (Eigen::Index i = 0; i < nm; ++i) {
    const auto& P = s.paths[static_cast<size_t>(i)];
    const double L = calc_polynomial(P, local_q(P, q)).length;
    double f = 0.5;
    for (int it = 0; it < 100; ++it) {
      const auto eq = calc_equilibrium(s.parameters[static_cast<size_t>(i)], a, f, 0.0, L, 0.0);
      const double step = eq.residual / eq.jacobian(0, 1);
      f = std::max(-0.2, f - step);
      if (std::abs(step) < 1e-12) break;
    }
    F[i] = f;
  }
  return F;
}

Eigen::MatrixXd calc_moment_capacity(const MuscleSet& s, const Eigen::VectorXd& q) {
  const Eigen::VectorXd F = calc_isometric_tendon_force(s, q, 1.0);
  Eigen::MatrixXd cap = Eigen::MatrixXd::Zero(s.nq, 2);
  for (size_t i = 0; i < s.names.size(); ++i) {
    const auto& P = s.paths[i];
    const auto pv = calc_polynomial(P, local_q(P, q));
    const double FT = s.parameters[i].max_isometric_force * F[static_cast<Eigen::Index>(i)];
    for (size_t j = 0; j < P.coordinate_index.size(); ++j) {
      const double r = -pv.dlength[static_cast<Eigen::Index>(j)];
      cap(P.coordinate_index[j], r > 0 ? 0 : 1) += r * FT;
    }
  }
  return cap;
}

}  // namespace sprintsim::muscle
