#include "sprintsim/transcription/radau.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "sprintsim/core/error.hpp"

namespace sprintsim::transcription {

namespace {
// Legendre P_n(x) and its derivative by the three-term recurrence.
void legendre(int n, double x, double& p, double& dp) {
  double p0 = 1.0, p1 = x;
  if (n == 0) {
    p = 1.0;
    dp = 0.0;
    return;
  }
  for (int k = 2; k <= n; ++k) {
    const double pk = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
    p0 = p1;
    p1 = pk;
  }
  p = p1;
  dp = n * (x * p1 - p0) / (x * x - 1.0);
}
}  // namespace

RadauCollocation make_flipped_radau(int d) {
  if (d < 1 || d > 20) throw InputError("Radau degree " + std::to_string(d) + ", expected 1..20");
  RadauCollocation c;
  c.degree = d;
  // Flipped LGR points on [−1, 1]: x = 1 and the d − 1 roots of (P_{d−1}(x) − P_d(x))/(1 − x) (eq. 90).
  Eigen::VectorXd x(d);
  x[d - 1] = 1.0;
  for (int i = 0; i < d - 1; ++i) {
    // Start from Chebyshev–Gauss–Radau guesses and refine by Newton on f = P_{d−1} − P_d.
    double xi = -std::cos(M_PI * (2.0 * i + 1.0) / (2.0 * d - 1.0));
    for (int it = 0; it < 100; ++it) {
      double pa, dpa, pb, dpb;
      legendre(d - 1, xi, pa, dpa);
      legendre(d, xi, pb, dpb);
      const double f = pa - pb, df = dpa - dpb;
      // Deflate the known root at x = 1: g = f/(1 − x).
      const double g = f / (1.0 - xi), dg = (df * (1.0 - xi) + f) / ((1.0 - xi) * (1.0 - xi));
      const double step = g / dg;
      xi -= step;
      if (std::abs(step) < 1e-15) break;
    }
    x[i] = xi;
  }
  std::sort(x.data(), x.data() + d);
  c.tau.resize(d + 1);
  c.tau[0] = 0.0;
  for (int i = 0; i < d; ++i) c.tau[i + 1] = 0.5 * (x[i] + 1.0);
  // Differentiation matrix of the Lagrange basis on all d + 1 points, rows at the collocation points (eq. 91).
  const int n = d + 1;
  c.D.resize(d, n);
  for (int i = 1; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double v = 0;
      if (i == j) {
        for (int k = 0; k < n; ++k)
          if (k != j) v += 1.0 / (c.tau[j] - c.tau[k]);
      } else {
        double num = 1.0, den = 1.0;
        for (int k = 0; k < n; ++k) {
          if (k == j) continue;
          den *= c.tau[j] - c.tau[k];
          if (k != i) num *= c.tau[i] - c.tau[k];
        }
        v = num / den;
      }
      c.D(i - 1, j) = v;
    }
  }
  // Quadrature weights: integrals over [0, 1] of the Lagrange basis on the d
  // collocation points, from the moment equations Σ_j w_j τ_j^k = 1/(k+1) (eq. 92).
  Eigen::MatrixXd V(d, d);
  Eigen::VectorXd rhs(d);
  for (int k = 0; k < d; ++k) {
    for (int j = 0; j < d; ++j) V(k, j) = std::pow(c.tau[j + 1], k);
    rhs[k] = 1.0 / (k + 1.0);
  }
  c.weights = V.fullPivLu().solve(rhs);
  return c;
}

}  // namespace sprintsim::transcription
