#include "sprintsim/core/interpolate.hpp"

#include <algorithm>

namespace sprintsim {

double interpolate_linear(const Eigen::VectorXd& t, const Eigen::VectorXd& y, double s) {
  const Eigen::Index n = t.size();
  if (n == 1 || s <= t[0]) return y[0];
  if (s >= t[n - 1]) return y[n - 1];
  const Eigen::Index k = std::max<Eigen::Index>(1, std::upper_bound(t.data(), t.data() + n, s) - t.data());
  const double w = (s - t[k - 1]) / (t[k] - t[k - 1]);
  return (1 - w) * y[k - 1] + w * y[k];
}

Eigen::VectorXd interpolate_linear(const Eigen::VectorXd& t, const Eigen::VectorXd& y, const Eigen::VectorXd& at) {
  Eigen::VectorXd out(at.size());
  for (Eigen::Index k = 0; k < at.size(); ++k) out[k] = interpolate_linear(t, y, at[k]);
  return out;
}

}  // namespace sprintsim
