#include "sprintsim/effects/effect.hpp"

#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::effects {

std::vector<model::ExternalLoad> EffectOutput::as_external_loads() const {
  std::vector<model::ExternalLoad> out;
  for (const auto& L : loads) out.push_back({L.body, L.point, L.force, Eigen::Vector3d::Zero()});
  return out;
}

int Effect::parameter_index(const std::string& n) const {
  for (size_t i = 0; i < parameters_.size(); ++i)
    if (parameters_[i].name == n) return static_cast<int>(i);
  std::vector<std::string> names;
  for (const auto& p : parameters_) names.push_back(p.name);
  const std::string hint = text::nearest(n, names);
  throw InputError("effect '" + name() + "' has no parameter '" + n + "'" +
                   (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
}

const Parameter& Effect::parameter(const std::string& n) const { return parameters_[parameter_index(n)]; }
Parameter& Effect::upd(const std::string& n) { return parameters_[parameter_index(n)]; }

void Effect::set_value(const std::string& n, double value) {
  Parameter& p = upd(n);
  if (value < p.lower || value > p.upper) {
    std::ostringstream m;
    m << "effect '" << name() << "': parameter '" << n << "' = " << value << " " << p.unit << " lies outside its bounds ["
      << p.lower << ", " << p.upper << "]";
    throw InputError(m.str());
  }
  p.value = value;
}

void Effect::set_calibrate(const std::string& n, bool calibrate) { upd(n).calibrate = calibrate; }

EffectOutput Effect::empty_output(int nq) const {
  EffectOutput o;
  const auto np = static_cast<Eigen::Index>(parameters_.size());
  o.tau = Eigen::VectorXd::Zero(nq);
  o.dtau_dq = Eigen::MatrixXd::Zero(nq, nq);
  o.dtau_dv = Eigen::MatrixXd::Zero(nq, nq);
  o.dtau_dp = Eigen::MatrixXd::Zero(nq, np);
  return o;
}

}  // namespace sprintsim::effects
