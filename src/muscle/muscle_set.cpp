#include "sprintsim/muscle/muscle_set.hpp"

#include <algorithm>
#include <cmath>

#include "sprintsim/core/error.hpp"

namespace sprintsim::muscle {

namespace {
void check_set(const MuscleSet& s) {
  if (s.names.size() != s.parameters.size() || s.names.size() != s.paths.size())
    throw std::logic_error("MuscleSet: names, parameters and paths must have one entry per MTU");
  for (const auto& p : s.paths)
    if (p.coordinate_index.size() != p.coordinates.size())
      throw InputError("polynomial of " + p.muscle + " is not bound to the model's coordinates");
  if (s.kernels.size() != s.paths.size() || s.basis_of.size() != s.paths.size() ||
      s.gradient_at.size() != s.paths.size() + 1 || s.monomial_at.size() != s.bases.size() + 1 ||
      s.equilibria.parameters.size() != s.paths.size())
    throw std::logic_error("MuscleSet: kernels missing (call prepare_muscle_set after filling the paths)");
}
// The spanned coordinates' values in the polynomial's order (at most 8).
void local_q(const MtuPolynomial& p, const Eigen::VectorXd& q, double* x) {
  for (size_t j = 0; j < p.coordinate_index.size(); ++j) x[j] = q[p.coordinate_index[j]];
}
}  // namespace

void prepare_muscle_set(MuscleSet& s) {
  s.kernels.clear();
  s.bases.clear();
  s.basis_coordinates.clear();
  s.basis_of.clear();
  std::vector<int> degree;
  for (const auto& p : s.paths) {
    if (p.coordinates.size() > PathGeometry::kMaxSpan)
      throw InputError("polynomial of " + p.muscle + " spans " + std::to_string(p.coordinates.size()) +
                       " coordinates, expected at most " + std::to_string(PathGeometry::kMaxSpan));
    s.kernels.push_back(make_path_kernel(p));
    const auto it = std::find(s.basis_coordinates.begin(), s.basis_coordinates.end(), p.coordinate_index);
    if (it == s.basis_coordinates.end()) {
      s.basis_of.push_back(static_cast<int>(s.basis_coordinates.size()));
      s.basis_coordinates.push_back(p.coordinate_index);
      degree.push_back(s.kernels.back().degree);
    } else {
      s.basis_of.push_back(static_cast<int>(it - s.basis_coordinates.begin()));
      auto& d = degree[static_cast<size_t>(s.basis_of.back())];
      d = std::max(d, s.kernels.back().degree);
    }
  }
  s.monomial_at.assign(1, 0);
  for (size_t b = 0; b < s.basis_coordinates.size(); ++b) {
    s.bases.push_back(make_monomial_basis(static_cast<int>(s.basis_coordinates[b].size()), degree[b]));
    s.monomial_at.push_back(s.monomial_at.back() + static_cast<size_t>(s.bases.back().size()));
  }
  s.equilibria = make_equilibrium_set(s.parameters);
  s.gradient_at.assign(1, 0);
  s.hessian_at.assign(1, 0);
  for (const auto& p : s.paths) {
    const size_t n = p.coordinate_index.size();
    s.gradient_at.push_back(s.gradient_at.back() + n);
    s.hessian_at.push_back(s.hessian_at.back() + n * n);
  }
  check_set(s);
}

void calc_path_geometry(const MuscleSet& s, const Eigen::VectorXd& q, PathGeometry& g, bool with_hessian) {
  check_set(s);
  constexpr int S = PathGeometry::kMaxSpan;
  const size_t nm = s.paths.size();
  g.length.resize(nm);
  g.gradient_at = s.gradient_at;
  g.hessian_at = s.hessian_at;
  g.gradient.resize(s.gradient_at.back());
  if (with_hessian) g.hessian.resize(s.hessian_at.back());
  const auto& offset = s.monomial_at;
  g.monomials.resize(offset.back());
  double x[S];
  for (size_t b = 0; b < s.bases.size(); ++b) {
    const auto& idx = s.basis_coordinates[b];
    for (size_t j = 0; j < idx.size(); ++j) x[j] = q[idx[j]];
    calc_monomials(s.bases[b], x, g.monomials.data() + offset[b]);
  }
  for (size_t i = 0; i < nm; ++i) {
    const auto b = static_cast<size_t>(s.basis_of[i]);
    const auto& idx = s.basis_coordinates[b];
    for (size_t j = 0; j < idx.size(); ++j) x[j] = q[idx[j]];
    calc_path_kernel(s.kernels[i], x, g.monomials.data() + offset[b], g.length[i], g.gradient.data() + g.gradient_at[i],
                     with_hessian ? g.hessian.data() + g.hessian_at[i] : nullptr);
  }
}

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
  PathGeometry g;
  calc_path_geometry(s, q, g, true);
  constexpr int S = PathGeometry::kMaxSpan;
  double vl[S];
  for (Eigen::Index i = 0; i < nm; ++i) {
    const auto& P = s.paths[static_cast<size_t>(i)];
    const double* dL = g.dlength(static_cast<size_t>(i));
    double speed = 0;  // vᴹᵀ = Σ ∂L/∂q_j v_j (eq. 79)
    for (size_t j = 0; j < P.coordinate_index.size(); ++j) speed += dL[j] * v[P.coordinate_index[j]];
    e.length[i] = g.length[static_cast<size_t>(i)];
    e.speed[i] = speed;
  }
  std::vector<double> eqs(static_cast<size_t>(nm) * kEquilibriumValues);
  calc_equilibria(s.equilibria, a.data(), F.data(), dF.data(), e.length.data(), e.speed.data(), false, eqs.data());
  for (Eigen::Index i = 0; i < nm; ++i) {
    const auto& P = s.paths[static_cast<size_t>(i)];
    const auto& idx = P.coordinate_index;
    const int n = static_cast<int>(idx.size());
    local_q(P, v, vl);
    const double* dL = g.dlength(static_cast<size_t>(i));
    const double* d2L = g.d2length(static_cast<size_t>(i));
    const auto& mp = s.parameters[static_cast<size_t>(i)];
    const double* eq = eqs.data() + static_cast<size_t>(i) * kEquilibriumValues;
    e.residual[i] = eq[kResidual];
    e.dres_da[i] = eq[kGradient + 0];
    e.dres_dF[i] = eq[kGradient + 1];
    e.dres_ddF[i] = eq[kGradient + 2];
    const double dh_dl = eq[kGradient + 3], dh_dv = eq[kGradient + 4];
    const double FT = mp.max_isometric_force * F[i];
    for (int j = 0; j < n; ++j) {
      const double r = -dL[j];
      e.moment_arms(i, idx[j]) = r;
      e.tau[idx[j]] += r * FT;  // (80)
      e.dtau_dF(idx[j], i) = r * mp.max_isometric_force;
      // ∂vᴹᵀ/∂q_j = Σ_k ∂²L/∂q_j∂q_k v_k
      double dspeed_dqj = 0;
      for (int k = 0; k < n; ++k) dspeed_dqj += d2L[j * n + k] * vl[k];
      e.dres_dq(i, idx[j]) = dh_dl * dL[j] + dh_dv * dspeed_dqj;  // (81)
      e.dres_dv(i, idx[j]) = dh_dv * dL[j];
      for (int k = 0; k < n; ++k) e.dtau_dq(idx[j], idx[k]) -= d2L[j * n + k] * FT;
    }
  }
  return e;
}

Eigen::VectorXd calc_isometric_tendon_force(const MuscleSet& s, const Eigen::VectorXd& q, double a) {
  check_set(s);
  const auto nm = static_cast<Eigen::Index>(s.names.size());
  Eigen::VectorXd F(nm);
  PathGeometry g;
  calc_path_geometry(s, q, g, false);
  for (Eigen::Index i = 0; i < nm; ++i) {
    const double L = g.length[static_cast<size_t>(i)];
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
  PathGeometry g;
  calc_path_geometry(s, q, g, false);
  for (size_t i = 0; i < s.names.size(); ++i) {
    const auto& P = s.paths[i];
    const double* dL = g.dlength(i);
    const double FT = s.parameters[i].max_isometric_force * F[static_cast<Eigen::Index>(i)];
    for (size_t j = 0; j < P.coordinate_index.size(); ++j) {
      const double r = -dL[j];
      cap(P.coordinate_index[j], r > 0 ? 0 : 1) += r * FT;
    }
  }
  return cap;
}

}  // namespace sprintsim::muscle
