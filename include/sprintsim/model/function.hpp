#pragma once
/// Scalar functions of one coordinate as OpenSim uses them in a CustomJoint's
/// TransformAxis and in MovingPathPoints: Constant, LinearFunction, SimmSpline
/// (the Forsythe–Malcolm–Moler cubic OpenSim evaluates, with end conditions from
/// third divided differences and linear extrapolation), PolynomialFunction and
/// MultiplierFunction. Each evaluation returns the value with its first three
/// derivatives (docs/theory.md, eqs. 1–4).
#include <memory>
#include <string>
#include <vector>

namespace sprintsim::model {

/// f(x) and its derivatives df/dx … d⁴f/dx⁴ at one x.
struct FunctionValue {
  double f = 0, df = 0, d2f = 0, d3f = 0, d4f = 0;
};

class Function {
public:
  enum class Kind { Constant, Linear, SimmSpline, Polynomial, Multiplier };

  static Function constant(double value);
  static Function linear(double slope, double intercept);
  /// Knots x must be strictly increasing; x.size() == y.size() >= 2.
  static Function simm_spline(std::vector<double> x, std::vector<double> y);
  /// Coefficients from the highest power down (OpenSim/SimTK convention).
  static Function polynomial(std::vector<double> coefficients_high_to_low);
  static Function multiplier(double scale, Function inner);

  FunctionValue calc(double x) const;
  double value(double x) const { return calc(x).f; }
  Kind kind() const { return kind_; }
  /// True when f is identically constant (so the axis carries no coordinate).
  bool is_constant() const;
  std::string describe() const;

  // Raw data, for writing back and for the Python side.
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  double scale() const { return scale_; }
  const Function* inner() const { return inner_.get(); }

  Function() = default;
  Function(const Function& other);
  Function& operator=(const Function& other);
  Function(Function&&) noexcept = default;
  Function& operator=(Function&&) noexcept = default;

private:
  Kind kind_ = Kind::Constant;
  std::vector<double> x_, y_;   // spline knots; polynomial coefficients in y_
  std::vector<double> b_, c_, d_;  // spline coefficients per knot
  double a0_ = 0, a1_ = 0;      // constant value / linear slope, intercept
  double scale_ = 1;
  std::shared_ptr<const Function> inner_;
};

}  // namespace sprintsim::model
