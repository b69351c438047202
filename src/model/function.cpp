#include "sprintsim/model/function.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sprintsim/core/error.hpp"

namespace sprintsim::model {

Function::Function(const Function& other) = default;
Function& Function::operator=(const Function& other) = default;

Function Function::constant(double value) {
  Function f;
  f.kind_ = Kind::Constant;
  f.a0_ = value;
  return f;
}

Function Function::linear(double slope, double intercept) {
  Function f;
  f.kind_ = Kind::Linear;
  f.a0_ = slope;
  f.a1_ = intercept;
  return f;
}

Function Function::polynomial(std::vector<double> coefficients) {
  if (coefficients.empty()) throw InputError("PolynomialFunction: no coefficients, expected at least one");
  Function f;
  f.kind_ = Kind::Polynomial;
  f.y_ = std::move(coefficients);
  return f;
}

Function Function::multiplier(double scale, Function inner) {
  Function f;
  f.kind_ = Kind::Multiplier;
  f.scale_ = scale;
  f.inner_ = std::make_shared<const Function>(std::move(inner));
  return f;
}

// Cubic spline through (x_i, y_i) after Forsythe, Malcolm & Moler (1977), as
// OpenSim's SimmSpline computes it: a tridiagonal system for the second
// derivatives whose two end rows match the third derivative of the cubic
// through the first (last) four knots (docs/theory.md eq. 2). On segment k,
// f(x) = y_k + h (b_k + h (c_k + h d_k)), h = x − x_k.
Function Function::simm_spline(std::vector<double> x, std::vector<double> y) {
  const size_t n = x.size();
  if (n != y.size()) {
    throw InputError("SimmSpline: " + std::to_string(x.size()) + " x values but " +
                     std::to_string(y.size()) + " y values, expected equal counts");
  }
  if (n < 2) throw InputError("SimmSpline: found " + std::to_string(n) + " knots, expected at least 2");
  for (size_t i = 1; i < n; ++i) {
    if (!(x[i] > x[i - 1])) {
      std::ostringstream m;
      m << "SimmSpline: x values must increase strictly; x[" << i << "] = " << x[i]
        << " follows " << x[i - 1];
      throw InputError(m.str());
    }
  }
  Function f;
  f.kind_ = Kind::SimmSpline;
  std::vector<double> b(n, 0.0), c(n, 0.0), d(n, 0.0);
  if (n == 2) {
    b[0] = b[1] = (y[1] - y[0]) / (x[1] - x[0]);
  } else {
    const size_t m = n - 1;
    // d holds the interval widths, b the diagonal, c the right-hand side.
    d[0] = x[1] - x[0];
    c[1] = (y[1] - y[0]) / d[0];
    for (size_t i = 1; i < m; ++i) {
      d[i] = x[i + 1] - x[i];
      b[i] = 2.0 * (d[i - 1] + d[i]);
      c[i + 1] = (y[i + 1] - y[i]) / d[i];
      c[i] = c[i + 1] - c[i];
    }
    b[0] = -d[0];
    b[m] = -d[m - 1];
    c[0] = 0.0;
    c[m] = 0.0;
    if (n > 3) {
      const double d31 = x[3] - x[1], d20 = x[2] - x[0], d30 = x[3] - x[0];
      const double e1 = x[m] - x[n - 3], e2 = x[m - 1] - x[n - 4], e3 = x[m] - x[n - 4];
      c[0] = (c[2] / d31 - c[1] / d20) * d[0] * d[0] / d30;
      c[m] = -(c[m - 1] / e1 - c[n - 3] / e2) * d[m - 1] * d[m - 1] / e3;
    }
    for (size_t i = 1; i < n; ++i) {  // forward elimination
      const double t = d[i - 1] / b[i - 1];
      b[i] -= t * d[i - 1];
      c[i] -= t * c[i - 1];
    }
    c[m] /= b[m];  // back substitution
    for (size_t j = 0; j < m; ++j) {
      const size_t i = m - 1 - j;
      c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
    }
    b[m] = (y[m] - y[m - 1]) / d[m - 1] + d[m - 1] * (c[m - 1] + 2.0 * c[m]);
    for (size_t i = 0; i < m; ++i) {
      b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
      d[i] = (c[i + 1] - c[i]) / d[i];
      c[i] *= 3.0;
    }
    c[m] *= 3.0;
    d[m] = d[m - 1];
  }
  f.x_ = std::move(x);
  f.y_ = std::move(y);
  f.b_ = std::move(b);
  f.c_ = std::move(c);
  f.d_ = std::move(d);
  return f;
}

bool Function::is_constant() const {
  switch (kind_) {
    case Kind::Constant: return true;
    case Kind::Linear: return a0_ == 0.0;
    case Kind::Polynomial: return y_.size() <= 1;
    case Kind::Multiplier: return scale_ == 0.0 || inner_->is_constant();
    case Kind::SimmSpline:
      return std::all_of(y_.begin(), y_.end(), [&](double v) { return v == y_[0]; });
  }
  return false;
}

FunctionValue Function::calc(double x) const {
  FunctionValue v;
  switch (kind_) {
    case Kind::Constant: v.f = a0_; break;
    case Kind::Linear:
      v.f = a0_ * x + a1_;
      v.df = a0_;
      break;
    case Kind::Polynomial: {
      // Horner on the Taylor coefficients t_j = p^(j)/j! (theory.md eq. 3).
      double t0 = 0, t1 = 0, t2 = 0, t3 = 0, t4 = 0;
      for (double a : y_) {
        t4 = t4 * x + t3;
        t3 = t3 * x + t2;
        t2 = t2 * x + t1;
        t1 = t1 * x + t0;
        t0 = t0 * x + a;
      }
      v.f = t0;
      v.df = t1;
      v.d2f = 2.0 * t2;
      v.d3f = 6.0 * t3;
      v.d4f = 24.0 * t4;
      break;
    }
    case Kind::Multiplier: {
      v = inner_->calc(x);
      v.f *= scale_;
      v.df *= scale_;
      v.d2f *= scale_;
      v.d3f *= scale_;
      v.d4f *= scale_;
      break;
    }
    case Kind::SimmSpline: {
      const size_t n = x_.size();
      if (x < x_[0]) {  // linear extrapolation with the end slope
        v.f = y_[0] + (x - x_[0]) * b_[0];
        v.df = b_[0];
        break;
      }
      if (x > x_[n - 1]) {
        v.f = y_[n - 1] + (x - x_[n - 1]) * b_[n - 1];
        v.df = b_[n - 1];
        break;
      }
      size_t k = static_cast<size_t>(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin());
      k = (k == 0) ? 0 : k - 1;
      if (k >= n - 1) k = n - 2;
      const double h = x - x_[k];
      v.f = y_[k] + h * (b_[k] + h * (c_[k] + h * d_[k]));
      v.df = b_[k] + h * (2.0 * c_[k] + 3.0 * h * d_[k]);
      v.d2f = 2.0 * c_[k] + 6.0 * h * d_[k];
      v.d3f = 6.0 * d_[k];
      break;
    }
  }
  return v;
}

std::string Function::describe() const {
  std::ostringstream s;
  switch (kind_) {
    case Kind::Constant: s << "Constant(" << a0_ << ")"; break;
    case Kind::Linear: s << "Linear(" << a0_ << "·x + " << a1_ << ")"; break;
    case Kind::Polynomial: s << "Polynomial(order " << (y_.size() - 1) << ")"; break;
    case Kind::Multiplier: s << scale_ << "·" << inner_->describe(); break;
    case Kind::SimmSpline: s << "SimmSpline(" << x_.size() << " knots)"; break;
  }
  return s.str();
}

}  // namespace sprintsim::model
