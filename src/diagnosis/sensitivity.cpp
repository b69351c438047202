// The optimal objective's sensitivity to a parameter from one KKT point (docs/theory.md
// section 16, eqs. 160–163): the envelope theorem for the slope and one back-solve with the
// barrier KKT matrix for the curvature, as parametric sensitivity of interior-point solutions
// (Fiacco 1983; Pirnay, López-Negrete & Biegler 2012, sIPOPT).
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "sprintsim/core/error.hpp"
#include "sprintsim/diagnosis/diagnosis.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"

namespace sprintsim::diagnosis {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

LagrangianAt lagrangian_at(const nlp::SparseNlp& P, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda) {
  if (x.size() != P.num_variables() || lambda.size() != P.num_constraints())
    throw std::logic_error("lagrangian_at: the point does not fit the problem's layout");
  LagrangianAt L;
  Eigen::VectorXd grad, jac;
  P.gradient(x, grad);
  P.constraints(x, L.g);
  P.jacobian_values(x, jac);
  const auto pat = P.jacobian_pattern();
  L.grad_x = grad;
  for (size_t k = 0; k < pat.size(); ++k) L.grad_x[pat.cols[k]] += jac[static_cast<Eigen::Index>(k)] * lambda[pat.rows[k]];
  L.value = P.objective(x) + lambda.dot(L.g);
  return L;
}

struct KktSystem::Factor {
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
};

// K = [[W + Σ, Jᵀ], [J, −D]] in the inner variables (eq. 162): W the Lagrangian's Hessian at
// (x, λ), Σ = z_L/(x − x_L) + z_U/(x_U − x) the bounds' barrier curvature, D the slack over the
// multiplier of an inequality row (0 for equalities); a row whose multiplier vanishes is
// inactive and dropped (its multiplier held at 0).
KktSystem::KktSystem(const nlp::SparseNlp& P, const Eigen::VectorXd& row_scale, const nlp::SolveResult& r) {
  const auto scaled = nlp::ScaledNlp::from_bounds(P, row_scale);
  n_ = P.num_variables();
  m_ = P.num_constraints();
  if (r.x.size() != n_ || r.lambda.size() != m_ || r.z_lower.size() != n_ || r.z_upper.size() != n_)
    throw std::logic_error("KktSystem: the solve does not fit the problem");
  x_ = scaled.to_inner(r.x);
  lambda_ = scaled.inner_multipliers(r.lambda);
  const Eigen::VectorXd s = scaled.to_inner(Eigen::VectorXd::Ones(n_)) - scaled.to_inner(Eigen::VectorXd::Zero(n_));
  Eigen::VectorXd yl, yu, gl, gu, xl, xu;
  scaled.bounds(yl, yu, gl, gu);
  P.bounds(xl, xu, gl, gu);
  // Σ in scaled variables, then Σ_x = Σ_y / s², and the bounds' multipliers z_x = z_y / s.
  Eigen::VectorXd sigma = Eigen::VectorXd::Zero(n_), zx = Eigen::VectorXd::Zero(n_);
  for (int i = 0; i < n_; ++i) {
    double sy = 0;
    if (std::isfinite(yl[i]) && yl[i] > -1e19) sy += r.z_lower[i] / std::max(r.x[i] - yl[i], 1e-14);
    if (std::isfinite(yu[i]) && yu[i] < 1e19) sy += r.z_upper[i] / std::max(yu[i] - r.x[i], 1e-14);
    sigma[i] = sy / (s[i] * s[i]);
    zx[i] = (r.z_lower[i] - r.z_upper[i]) / s[i];
  }
  const LagrangianAt L = lagrangian_at(P, x_, lambda_);
  stationarity_ = (L.grad_x - zx).lpNorm<Eigen::Infinity>();

  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd hv;
  const auto hp = P.hessian_pattern();
  P.hessian_values(x_, 1.0, lambda_, hv);
  t.reserve(2 * hp.size() + 2 * P.jacobian_pattern().size() + static_cast<size_t>(n_ + m_));
  for (size_t k = 0; k < hp.size(); ++k) {
    const double v = hv[static_cast<Eigen::Index>(k)];
    t.emplace_back(hp.rows[k], hp.cols[k], v);
    if (hp.rows[k] != hp.cols[k]) t.emplace_back(hp.cols[k], hp.rows[k], v);
  }
  for (int i = 0; i < n_; ++i) t.emplace_back(i, i, sigma[i] + 1e-10);  // and a δ_w against a singular W
  dropped_ = Eigen::VectorXd::Zero(m_);
  for (int j = 0; j < m_; ++j) {
    double d = 0;
    if (gu[j] - gl[j] > 1e-12 * std::max(1.0, std::abs(gl[j]))) {  // an inequality row
      // The side the multiplier says is active: λ > 0 at the upper bound, λ < 0 at the lower (L = f + λᵀg).
      const double slack = lambda_[j] > 0 ? gu[j] - L.g[j] : L.g[j] - gl[j];
      const double mult = std::abs(lambda_[j]);
      if (mult <= 1e-14 || slack / mult > 1e12) dropped_[j] = 1;
      else d = std::max(slack, 0.0) / mult;
    }
    t.emplace_back(n_ + j, n_ + j, dropped_[j] ? -1.0 : -d - 1e-12);
  }
  Eigen::VectorXd jv;
  P.jacobian_values(x_, jv);
  const auto jp = P.jacobian_pattern();
  for (size_t k = 0; k < jp.size(); ++k) {
    if (dropped_[jp.rows[k]]) continue;
    const double v = jv[static_cast<Eigen::Index>(k)];
    t.emplace_back(n_ + jp.rows[k], jp.cols[k], v);
    t.emplace_back(jp.cols[k], n_ + jp.rows[k], v);
  }
  Eigen::SparseMatrix<double> K(n_ + m_, n_ + m_);
  K.setFromTriplets(t.begin(), t.end());
  K.makeCompressed();
  factor_ = new Factor;
  factor_->lu.compute(K);
  ok_ = factor_->lu.info() == Eigen::Success;
}

KktSystem::~KktSystem() { delete factor_; }

double KktSystem::quadratic_form(const Eigen::VectorXd& w, const Eigen::VectorXd& c) const {
  if (!ok_) return kNaN;
  Eigen::VectorXd r(n_ + m_);
  r.head(n_) = w;
  r.tail(m_) = c.cwiseProduct((Eigen::VectorXd::Ones(m_) - dropped_));
  const Eigen::VectorXd sol = factor_->lu.solve(r);
  return r.dot(sol);
}

namespace {

/// Three points around `value` inside [lower, upper]: central where they fit, one-sided at a bound.
std::array<double, 3> stencil(double value, double lower, double upper, double h) {
  if (value - h < lower) return {value, value + h, value + 2 * h};
  if (value + h > upper) return {value - 2 * h, value - h, value};
  return {value - h, value, value + h};
}

LagrangianAt lagrangian_of(const study::Study& pinned, const Candidate& c, double value, const Eigen::VectorXd& x,
                           const Eigen::VectorXd& lambda, const std::string& scratch) {
  study::Study s = pinned;
  c.apply(s, value);
  study::RunOptions ro;
  const auto ps = study::prepare_study(s, study::StudyMode::Track, ro, scratch);
  if (ps.problem->num_variables() != x.size() || ps.problem->num_constraints() != lambda.size())
    throw std::logic_error("diagnosis: candidate '" + c.name + "' changed the problem's layout");
  return lagrangian_at(*ps.problem, x, lambda);
}

}  // namespace

double slope_at(const study::Study& pinned, const Candidate& c, double value, const Eigen::VectorXd& x,
                const Eigen::VectorXd& lambda, const std::string& scratch) {
  const auto p = stencil(value, c.lower, c.upper, c.step);
  double L[3];
  for (int k = 0; k < 3; ++k) L[k] = lagrangian_of(pinned, c, p[static_cast<size_t>(k)], x, lambda, scratch).value;
  const double h = c.step;
  // The derivative of the parabola through the three points, at `value`.
  const double a = (L[2] - 2 * L[1] + L[0]) / (h * h), b = (L[2] - L[0]) / (2 * h);
  return b + a * (value - p[1]);
}

Prediction predict_from(const std::function<LagrangianAt(double)>& at, double null_value, double lower, double upper,
                        double h, const KktSystem& kkt) {
  const auto p = stencil(null_value, lower, upper, h);
  LagrangianAt L[3];
  for (int k = 0; k < 3; ++k) L[k] = at(p[static_cast<size_t>(k)]);
  const double off = null_value - p[1];
  Prediction pr;
  const double Lpp = (L[2].value - 2 * L[1].value + L[0].value) / (h * h);
  pr.slope = (L[2].value - L[0].value) / (2 * h) + Lpp * off;
  // r = ∂(∇ₓL, g)/∂p at the null value, from the same parabolas.
  const Eigen::VectorXd w = (L[2].grad_x - L[0].grad_x) / (2 * h) + (L[2].grad_x - 2 * L[1].grad_x + L[0].grad_x) * (off / (h * h));
  const Eigen::VectorXd cg = (L[2].g - L[0].g) / (2 * h) + (L[2].g - 2 * L[1].g + L[0].g) * (off / (h * h));
  pr.curvature = Lpp - kkt.quadratic_form(w, cg);
  // The quadratic model's minimiser within the range. Where V'' ≤ 0 the model has no minimum:
  // a downhill step of a tenth of the range, its decrease from the slope alone (eq. 163a).
  const bool convex = std::isfinite(pr.curvature) && pr.curvature > 0;
  double step = convex ? -pr.slope / pr.curvature : (pr.slope > 0 ? -0.1 : 0.1) * (upper - lower);
  if (pr.slope == 0) step = 0;
  step = std::clamp(step, lower - null_value, upper - null_value);
  pr.step = step;
  pr.decrease = std::max(0.0, -(pr.slope * step + (convex ? 0.5 * pr.curvature * step * step : 0.0)));
  return pr;
}

Prediction predict(const study::Study& pinned, const Candidate& c, const KktSystem& kkt, const std::string& scratch) {
  return predict_from([&](double v) { return lagrangian_of(pinned, c, v, kkt.x(), kkt.lambda(), scratch); }, c.null_value,
                      c.lower, c.upper, c.step, kkt);
}

}  // namespace sprintsim::diagnosis
