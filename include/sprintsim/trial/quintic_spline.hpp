#pragma once
/// Interpolating quintic spline (degree 5 B-splines with a knot at every
/// sample, natural end conditions f''' = f'''' = 0), used to differentiate
/// filtered kinematics twice as OpenSim's ID tool does with its quintic
/// GCV spline at zero error variance (docs/theory.md eq. 23).
#include <Eigen/Core>

namespace sprintsim::trial {

class QuinticSpline {
public:
  QuinticSpline(const Eigen::VectorXd& t, const Eigen::VectorXd& y);
  /// Value and derivatives of order 0..2 at t.
  double eval(double t, int derivative = 0) const;

private:
  Eigen::VectorXd knots_, coef_;
  int find_span(double t) const;
};

}  // namespace sprintsim::trial
