#pragma once
/// Flipped Legendre–Gauss–Radau (Radau IIA) collocation on a mesh interval
/// mapped to [0, 1]: d collocation points in (0, 1] with the right end
/// included, plus the interval's start τ₀ = 0 as an interpolation point; the
/// differentiation matrix and the quadrature weights (docs/theory.md eqs. 90–93).
#include <Eigen/Core>

namespace sprintsim::transcription {

struct RadauCollocation {
  int degree = 3;
  Eigen::VectorXd tau;      ///< d + 1 points: 0, then the d collocation points (last = 1)
  Eigen::MatrixXd D;        ///< d × (d+1): dx/dτ at collocation point i = Σ_j D_ij x(τ_j)
  Eigen::VectorXd weights;  ///< d quadrature weights on the collocation points, Σ = 1
};

/// degree ≥ 1; degree 3 gives τ = 0, (4 − √6)/10, (4 + √6)/10, 1.
RadauCollocation make_flipped_radau(int degree = 3);

}  // namespace sprintsim::transcription
