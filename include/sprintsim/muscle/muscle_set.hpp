#pragma once
/// All MTUs of a model together: polynomial path geometry bound to the
/// model's q, De Groote parameters, and the quantities the tracking problem
/// needs at one node — Hill-equilibrium residuals and the joint moments
/// τ_m(q, F̃ᵀ) = Σᵢ rᵢ(q) Fᴹ₀ᵢ F̃ᵀᵢ — with their derivatives (docs/theory.md
/// eqs. 79–81).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sprintsim/muscle/degroote2016.hpp"
#include "sprintsim/muscle/polynomial.hpp"

namespace sprintsim::muscle {

struct MuscleSet {
  std::vector<std::string> names;
  std::vector<MuscleParameters> parameters;
  std::vector<MtuPolynomial> paths;  ///< coordinate_index bound to the model's q
  int nq = 0;
  /// The paths prepared for evaluation (make_path_kernel), one per MTU; filled by
  /// prepare_muscle_set (make_muscle_set calls it). Evaluation refuses a set
  /// whose kernels are missing.
  std::vector<PathKernel> kernels;
  /// One monomial basis per distinct set of spanned coordinates (of the largest
  /// degree its MTUs need), shared by those MTUs; basis_of[i] is MTU i's.
  std::vector<MonomialBasis> bases;
  std::vector<std::vector<int>> basis_coordinates;  ///< the coordinates (model q indices) of each basis
  std::vector<int> basis_of;
  std::vector<size_t> monomial_at;               ///< where each basis's monomials start in PathGeometry::monomials
  std::vector<size_t> gradient_at, hessian_at;   ///< where each MTU's derivatives start in PathGeometry
  EquilibriumSet equilibria;                     ///< the parameters packed for calc_equilibria
};

/// Every MTU's length with its first and second derivatives at one pose.
struct PathGeometry {
  static constexpr int kMaxSpan = 8;  ///< coordinates one MTU may span
  std::vector<double> length;         ///< nm
  /// MTU i's ∂L/∂q_j (n_i values, j over its coordinates) and ∂²L/∂q_j∂q_k
  /// (n_i × n_i, row-major), one MTU after the other.
  const double* dlength(size_t i) const { return gradient.data() + gradient_at[i]; }
  const double* d2length(size_t i) const { return hessian.data() + hessian_at[i]; }
  std::vector<double> gradient, hessian;
  std::vector<size_t> gradient_at, hessian_at;
  std::vector<double> monomials;      ///< the bases' monomials, one after the other (scratch)
};

/// Path geometry of all MTUs at q: each basis's monomials once, then each MTU's
/// kernel (docs/theory.md eq. 77a). Second derivatives only when asked.
void calc_path_geometry(const MuscleSet& set, const Eigen::VectorXd& q, PathGeometry& g, bool with_hessian = true);

/// Checks the set (one name, parameter set and bound path per MTU) and builds
/// its kernels; call again after changing `paths`.
void prepare_muscle_set(MuscleSet& set);

struct MuscleSetEvaluation {
  Eigen::VectorXd length, speed;      ///< lᴹᵀ, vᴹᵀ (nm)
  Eigen::MatrixXd moment_arms;        ///< nm × nq
  Eigen::VectorXd residual;           ///< Hill equilibrium per MTU (nm)
  // ∂residual_i/∂(a_i, F̃ᵀ_i, dF̃ᵀ_i/dt) (diagonal blocks) and ∂/∂q, ∂/∂v:
  Eigen::VectorXd dres_da, dres_dF, dres_ddF;
  Eigen::MatrixXd dres_dq, dres_dv;   ///< nm × nq
  Eigen::VectorXd tau;                ///< Σ rᵢ Fᵀᵢ (nq) [N m]
  Eigen::MatrixXd dtau_dq, dtau_dF;   ///< nq × nq, nq × nm
};

/// Evaluate at one node: q, v (nq), a, F̃ᵀ, dF̃ᵀ/dt (nm).
MuscleSetEvaluation evaluate_muscles(const MuscleSet& set, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                     const Eigen::VectorXd& a, const Eigen::VectorXd& F, const Eigen::VectorXd& dF);

/// Isometric (vᴹᵀ = 0, dF̃ᵀ/dt = 0) tendon force of every MTU at full
/// activation, from the equilibrium solved by Newton on F̃ᵀ.
Eigen::VectorXd calc_isometric_tendon_force(const MuscleSet& set, const Eigen::VectorXd& q, double activation = 1.0);

/// Maximal isometric moment capacity of each coordinate at pose q: the sum of
/// rᵢⱼ Fᵀᵢ over MTUs with positive (first) and negative (second) moment arms.
Eigen::MatrixXd calc_moment_capacity(const MuscleSet& set, const Eigen::VectorXd& q);

}  // namespace sprintsim::muscle
