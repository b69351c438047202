#pragma once
/// An NLP seen through an affine variable scaling x = c + s ∘ y and a
/// constraint scaling g̃ = r ∘ g (docs/nlp_layout.md, "Scaling"): the solver
/// works on y, whose bounds lie in [−1, 1] where x's bounds are finite, and on
/// rows of comparable size. Derivatives are transformed exactly:
/// ∇_y f = s ∘ ∇_x f, ∂g̃/∂y = diag(r) ∂g/∂x diag(s), ∇²_y L = diag(s) ∇²_x L̃ diag(s)
/// with L̃'s multipliers λ ∘ r.
#include <Eigen/Core>

#include "sprintsim/nlp/sparse_nlp.hpp"

namespace sprintsim::nlp {

class ScaledNlp : public SparseNlp {
public:
  /// `inner` must outlive this object. s > 0 and r > 0 elementwise.
  ScaledNlp(const SparseNlp& inner, Eigen::VectorXd center, Eigen::VectorXd scale, Eigen::VectorXd row_scale);
  /// c and s from the inner bounds (midpoint and half-width where both are
  /// finite and distinct, else c = 0 and s = max(1, |x₀|)).
  static ScaledNlp from_bounds(const SparseNlp& inner, Eigen::VectorXd row_scale);

  int num_variables() const override { return inner_.num_variables(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  void bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl, Eigen::VectorXd& gu) const override;
  Eigen::VectorXd initial_guess() const override;
  double objective(const Eigen::VectorXd& y) const override;
  void gradient(const Eigen::VectorXd& y, Eigen::VectorXd& grad) const override;
  void constraints(const Eigen::VectorXd& y, Eigen::VectorXd& g) const override;
  SparsityPattern jacobian_pattern() const override { return jac_; }
  void jacobian_values(const Eigen::VectorXd& y, Eigen::VectorXd& values) const override;
  bool has_hessian() const override { return inner_.has_hessian(); }
  SparsityPattern hessian_pattern() const override { return hes_; }
  void hessian_values(const Eigen::VectorXd& y, double sigma, const Eigen::VectorXd& lambda,
                      Eigen::VectorXd& values) const override;

  Eigen::VectorXd to_inner(const Eigen::VectorXd& y) const { return center_ + scale_.cwiseProduct(y); }
  Eigen::VectorXd to_outer(const Eigen::VectorXd& x) const { return (x - center_).cwiseQuotient(scale_); }
  /// Multipliers of the inner constraints from those of the scaled ones.
  Eigen::VectorXd inner_multipliers(const Eigen::VectorXd& lambda) const { return lambda.cwiseProduct(row_scale_); }

private:
  const SparseNlp& inner_;
  Eigen::VectorXd center_, scale_, row_scale_;
  SparsityPattern jac_, hes_;
};

}  // namespace sprintsim::nlp
