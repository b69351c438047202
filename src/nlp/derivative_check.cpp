#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "sprintsim/nlp/sparse_nlp.hpp"

namespace sprintsim::nlp {

namespace {
Eigen::MatrixXd dense(const SparsityPattern& p, const Eigen::VectorXd& v, int rows, int cols, bool symmetric) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
  for (size_t k = 0; k < p.size(); ++k) {
    M(p.rows[k], p.cols[k]) += v[static_cast<Eigen::Index>(k)];
    if (symmetric && p.rows[k] != p.cols[k]) M(p.cols[k], p.rows[k]) += v[static_cast<Eigen::Index>(k)];
  }
  return M;
}
Eigen::MatrixXd mask(const SparsityPattern& p, int rows, int cols, bool symmetric) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows, cols);
  for (size_t k = 0; k < p.size(); ++k) {
    M(p.rows[k], p.cols[k]) = 1;
    if (symmetric) M(p.cols[k], p.rows[k]) = 1;
  }
  return M;
}
}  // namespace

namespace {
Eigen::VectorXd multiply(const SparsityPattern& p, const Eigen::VectorXd& v, const Eigen::VectorXd& d, int rows,
                         bool symmetric, bool transpose = false) {
  Eigen::VectorXd y = Eigen::VectorXd::Zero(rows);
  for (size_t k = 0; k < p.size(); ++k) {
    const int r = transpose ? p.cols[k] : p.rows[k], c = transpose ? p.rows[k] : p.cols[k];
    y[r] += v[static_cast<Eigen::Index>(k)] * d[c];
    if (symmetric && r != c) y[c] += v[static_cast<Eigen::Index>(k)] * d[r];
  }
  return y;
}
double rel(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int* where) {
  Eigen::Index i = 0;
  const double e = (a - b).cwiseAbs().maxCoeff(&i);
  if (where) *where = static_cast<int>(i);
  return e / std::max(1.0, a.cwiseAbs().maxCoeff());
}
}  // namespace

DerivativeCheckResult check_derivatives(const SparseNlp& nlp, const Eigen::VectorXd& x, double sigma,
                                        const Eigen::VectorXd& lambda) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  const double c = std::cbrt(std::numeric_limits<double>::epsilon());
  DerivativeCheckResult r;
  std::ostringstream worst;
  double worst_val = -1;
  auto note = [&](double e, const std::string& what) {
    if (e > worst_val) {
      worst_val = e;
      worst.str("");
      worst << what;
    }
  };
  // Analytic first derivatives.
  Eigen::VectorXd g(n);
  nlp.gradient(x, g);
  const auto jp = nlp.jacobian_pattern();
  Eigen::VectorXd jv(static_cast<Eigen::Index>(jp.size()));
  nlp.jacobian_values(x, jv);
  const Eigen::MatrixXd J = dense(jp, jv, m, n, false), Jmask = mask(jp, m, n, false);
  auto lagrangian_gradient = [&](const Eigen::VectorXd& xx) {
    Eigen::VectorXd gg(n), vv(static_cast<Eigen::Index>(jp.size()));
    nlp.gradient(xx, gg);
    nlp.jacobian_values(xx, vv);
    return Eigen::VectorXd(sigma * gg + multiply(jp, vv, lambda, n, false, true));
  };
  Eigen::MatrixXd Hfd(n, n);
  for (int i = 0; i < n; ++i) {
    const double h = c * std::max(1.0, std::abs(x[i]));
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    const double dg = (nlp.objective(xp) - nlp.objective(xm)) / (2 * h);
    const double eg = std::abs(dg - g[i]) / std::max(1.0, std::abs(g[i]));
    r.gradient_error = std::max(r.gradient_error, eg);
    note(eg, "gradient[" + std::to_string(i) + "]");
    Eigen::VectorXd cp(m), cm(m);
    nlp.constraints(xp, cp);
    nlp.constraints(xm, cm);
    const Eigen::VectorXd dc = (cp - cm) / (2 * h);
    const double dc_floor = 1e-6 * std::max(1.0, m > 0 ? std::abs(dc.maxCoeff()) : 0.0);
    for (int k = 0; k < m; ++k) {
      const double e = std::abs(dc[k] - J(k, i)) / std::max(1.0, std::abs(J(k, i)));
      r.jacobian_error = std::max(r.jacobian_error, e);
      note(e, "jacobian(" + std::to_string(k) + "," + std::to_string(i) + ")");
      if (Jmask(k, i) == 0 && std::abs(dc[k]) > dc_floor) ++r.structure_violations;
    }
    Hfd.col(i) = (lagrangian_gradient(xp) - lagrangian_gradient(xm)) / (2 * h);
  }
  if (nlp.has_hessian()) {
    const auto hp = nlp.hessian_pattern();
    Eigen::VectorXd hv(static_cast<Eigen::Index>(hp.size()));
    nlp.hessian_values(x, sigma, lambda, hv);
    const Eigen::MatrixXd H = dense(hp, hv, n, n, true), Hmask = mask(hp, n, n, true);
    const double h_floor = 1e-6 * std::max(1.0, Hfd.cwiseAbs().maxCoeff());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        const double e = std::abs(Hfd(i, j) - H(i, j)) / std::max(1.0, std::abs(H(i, j)));
        r.hessian_error = std::max(r.hessian_error, e);
        note(e, "hessian(" + std::to_string(i) + "," + std::to_string(j) + ")");
        if (Hmask(i, j) == 0 && std::abs(Hfd(i, j)) > h_floor) ++r.structure_violations;
      }
  }
  r.worst = worst.str();
  return r;
}


DirectionalCheckResult check_derivatives_directional(const SparseNlp& nlp, const Eigen::VectorXd& x, double sigma,
                                                     const Eigen::VectorXd& lambda, int directions, unsigned seed) {
  const int n = nlp.num_variables(), m = nlp.num_constraints();
  const auto jp = nlp.jacobian_pattern();
  const auto hp = nlp.has_hessian() ? nlp.hessian_pattern() : SparsityPattern{};
  auto lagrangian_gradient = [&](const Eigen::VectorXd& xx) {
    Eigen::VectorXd gg(n), vv(static_cast<Eigen::Index>(jp.size()));
    nlp.gradient(xx, gg);
    nlp.jacobian_values(xx, vv);
    return Eigen::VectorXd(sigma * gg + multiply(jp, vv, lambda, n, false, true));
  };
  Eigen::VectorXd g(n), jv(static_cast<Eigen::Index>(jp.size())), hv;
  nlp.gradient(x, g);
  nlp.jacobian_values(x, jv);
  if (nlp.has_hessian()) {
    hv.resize(static_cast<Eigen::Index>(hp.size()));
    nlp.hessian_values(x, sigma, lambda, hv);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  DirectionalCheckResult r;
  const double h = 1e-6;
  for (int k = 0; k < directions; ++k) {
    Eigen::VectorXd d(n);
    for (int j = 0; j < n; ++j) d[j] = U(rng) * std::max(1.0, std::abs(x[j]));
    const Eigen::VectorXd xp = x + h * d, xm = x - h * d;
    const double df = (nlp.objective(xp) - nlp.objective(xm)) / (2 * h), ga = g.dot(d);
    r.gradient_error = std::max(r.gradient_error, std::abs(df - ga) / std::max(1.0, std::abs(ga)));
    Eigen::VectorXd cp(m), cm(m);
    nlp.constraints(xp, cp);
    nlp.constraints(xm, cm);
    int where = -1;
    const double ej = rel(multiply(jp, jv, d, m, false), (cp - cm) / (2 * h), &where);
    if (ej > r.jacobian_error) r.jacobian_error = ej, r.worst_jacobian_row = where;
    if (nlp.has_hessian()) {
      const double eh = rel(multiply(hp, hv, d, n, true), (lagrangian_gradient(xp) - lagrangian_gradient(xm)) / (2 * h), &where);
      if (eh > r.hessian_error) r.hessian_error = eh, r.worst_hessian_row = where;
    }
  }
  return r;
}

}  // namespace sprintsim::nlp
