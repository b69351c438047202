#include "sprintsim/trial/quintic_spline.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <string>

#include "sprintsim/core/error.hpp"

namespace sprintsim::trial {

namespace {
constexpr int kDeg = 5;

// Non-zero B-spline basis functions of degree p and their derivatives up to
// order nd at t in knot span `span` (Piegl & Tiller, The NURBS Book, A2.3).
void basis_derivatives(const Eigen::VectorXd& U, int span, double t, int nd, double out[kDeg][kDeg + 1]) {
  const int p = kDeg;
  double ndu[kDeg + 1][kDeg + 1], left[kDeg + 1], right[kDeg + 1], a[2][kDeg + 1];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - U[span + 1 - j];
    right[j] = U[span + j] - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) out[0][j] = ndu[j][p];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= nd; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      out[k][r] = d;
      std::swap(s1, s2);
    }
  }
  double f = p;
  for (int k = 1; k <= nd; ++k) {
    for (int j = 0; j <= p; ++j) out[k][j] *= f;
    f *= (p - k);
  }
}
}  // namespace

QuinticSpline::QuinticSpline(const Eigen::VectorXd& t, const Eigen::VectorXd& y) {
  const Eigen::Index n = t.size();
  if (n < 6 || y.size() != n)
    throw InputError("quintic spline needs at least 6 samples, found " + std::to_string(n));
  // Knots: 6-fold at the ends, one at each interior sample.
  knots_.resize(n + 2 * kDeg);
  for (int i = 0; i <= kDeg; ++i) {
    knots_[i] = t[0];
    knots_[n + 2 * kDeg - 1 - i] = t[n - 1];
  }
  for (Eigen::Index i = 1; i < n - 1; ++i) knots_[kDeg + i] = t[i];
  const Eigen::Index nb = n + kDeg - 1;  // number of basis functions = n + 4
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nb, nb);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nb);
  double B[kDeg][kDeg + 1];
  for (Eigen::Index i = 0; i < n; ++i) {
    const int span = find_span(t[i]);
    basis_derivatives(knots_, span, t[i], 0, B);
    for (int j = 0; j <= kDeg; ++j) A(i, span - kDeg + j) = B[0][j];
    rhs[i] = y[i];
  }
  // Natural end conditions: third and fourth derivatives vanish at both ends.
  Eigen::Index row = n;
  for (double te : {t[0], t[n - 1]}) {
    const int span = find_span(te);
    basis_derivatives(knots_, span, te, 4, B);
    for (int order : {3, 4}) {
      for (int j = 0; j <= kDeg; ++j) A(row, span - kDeg + j) = B[order][j];
      ++row;
    }
  }
  coef_ = A.partialPivLu().solve(rhs);
}

int QuinticSpline::find_span(double t) const {
  const Eigen::Index m = knots_.size();
  const Eigen::Index n = m - kDeg - 1;  // number of basis functions
  if (t >= knots_[n]) return static_cast<int>(n - 1);
  if (t <= knots_[kDeg]) return kDeg;
  const double* b = knots_.data();
  const Eigen::Index idx = std::upper_bound(b + kDeg, b + n + 1, t) - b - 1;
  return static_cast<int>(idx);
}

double QuinticSpline::eval(double t, int derivative) const {
  const int span = find_span(t);
  if (derivative < 0 || derivative > 4) throw std::logic_error("QuinticSpline::eval: derivative order 0..4");
  double B[kDeg][kDeg + 1];
  basis_derivatives(knots_, span, t, derivative, B);
  double v = 0;
  for (int j = 0; j <= kDeg; ++j) v += coef_[span - kDeg + j] * B[derivative][j];
  return v;
}

}  // namespace sprintsim::trial
