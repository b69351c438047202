#include "sprintsim/nlp/scaled_nlp.hpp"

#include <cmath>
#include <stdexcept>

namespace sprintsim::nlp {

ScaledNlp::ScaledNlp(const SparseNlp& inner, Eigen::VectorXd center, Eigen::VectorXd scale, Eigen::VectorXd row_scale)
    : inner_(inner), center_(std::move(center)), scale_(std::move(scale)), row_scale_(std::move(row_scale)) {
  if (center_.size() != inner.num_variables() || scale_.size() != inner.num_variables() ||
      row_scale_.size() != inner.num_constraints())
    throw std::logic_error("ScaledNlp: scaling vectors of the wrong size");
  if (!(scale_.array() > 0).all() || !(row_scale_.array() > 0).all())
    throw std::logic_error("ScaledNlp: scales must be positive");
  jac_ = inner.jacobian_pattern();
  if (inner.has_hessian()) hes_ = inner.hessian_pattern();
}

ScaledNlp ScaledNlp::from_bounds(const SparseNlp& inner, Eigen::VectorXd row_scale) {
  Eigen::VectorXd xl, xu, gl, gu;
  inner.bounds(xl, xu, gl, gu);
  const Eigen::VectorXd x0 = inner.initial_guess();
  Eigen::VectorXd c(xl.size()), s(xl.size());
  for (Eigen::Index i = 0; i < xl.size(); ++i) {
    if (std::isfinite(xl[i]) && std::isfinite(xu[i]) && xu[i] > xl[i] && xl[i] > -1e19 && xu[i] < 1e19) {
      c[i] = 0.5 * (xl[i] + xu[i]);
      s[i] = 0.5 * (xu[i] - xl[i]);
    } else {
      c[i] = 0;
      s[i] = std::max(1.0, std::abs(x0[i]));
    }
  }
  return ScaledNlp(inner, c, s, std::move(row_scale));
}

void ScaledNlp::bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl, Eigen::VectorXd& gu) const {
  inner_.bounds(xl, xu, gl, gu);
  for (Eigen::Index i = 0; i < xl.size(); ++i) {
    if (xl[i] > -1e19) xl[i] = (xl[i] - center_[i]) / scale_[i];
    if (xu[i] < 1e19) xu[i] = (xu[i] - center_[i]) / scale_[i];
  }
  for (Eigen::Index i = 0; i < gl.size(); ++i) {
    if (gl[i] > -1e19) gl[i] *= row_scale_[i];
    if (gu[i] < 1e19) gu[i] *= row_scale_[i];
  }
}

Eigen::VectorXd ScaledNlp::initial_guess() const { return to_outer(inner_.initial_guess()); }

double ScaledNlp::objective(const Eigen::VectorXd& y) const { return inner_.objective(to_inner(y)); }

void ScaledNlp::gradient(const Eigen::VectorXd& y, Eigen::VectorXd& grad) const {
  inner_.gradient(to_inner(y), grad);
  grad = grad.cwiseProduct(scale_);
}

void ScaledNlp::constraints(const Eigen::VectorXd& y, Eigen::VectorXd& g) const {
  inner_.constraints(to_inner(y), g);
  g = g.cwiseProduct(row_scale_);
}

void ScaledNlp::jacobian_values(const Eigen::VectorXd& y, Eigen::VectorXd& values) const {
  inner_.jacobian_values(to_inner(y), values);
  for (size_t k = 0; k < jac_.size(); ++k)
    values[static_cast<Eigen::Index>(k)] *= row_scale_[jac_.rows[k]] * scale_[jac_.cols[k]];
}

void ScaledNlp::hessian_values(const Eigen::VectorXd& y, double sigma, const Eigen::VectorXd& lambda,
                               Eigen::VectorXd& values) const {
  inner_.hessian_values(to_inner(y), sigma, inner_multipliers(lambda), values);
  for (size_t k = 0; k < hes_.size(); ++k)
    values[static_cast<Eigen::Index>(k)] *= scale_[hes_.rows[k]] * scale_[hes_.cols[k]];
}

}  // namespace sprintsim::nlp
