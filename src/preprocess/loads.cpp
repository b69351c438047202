#include "sprintsim/preprocess/loads.hpp"

#include <algorithm>
#include <cmath>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::preprocess {

std::vector<ResolvedForce> resolve_external_loads(const ExternalLoadsSpec& spec, const model::ModelSpec& model,
                                                  const Table& data) {
  std::vector<ResolvedForce> out;
  static const char* xyz[3] = {"x", "y", "z"};
  for (const auto& f : spec.forces) {
    ResolvedForce r;
    r.body = model.find_body(f.body);
    if (r.body < 0) {
      std::vector<std::string> names;
      for (const auto& b : model.bodies) names.push_back(b.name);
      const std::string hint = text::nearest(f.body, names);
      throw InputError(where(spec.file, f.line) + ": ExternalForce '" + f.name + "' is applied to body '" + f.body +
                       "', which model " + model.file + " does not have" +
                       (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
    }
    for (int k = 0; k < 3; ++k) {
      r.force[k] = data.require(f.force_identifier + xyz[k]);
      r.point[k] = data.require(f.point_identifier + xyz[k]);
      r.torque[k] = f.torque_identifier.empty() ? -1 : data.require(f.torque_identifier + xyz[k]);
    }
    out.push_back(r);
  }
  return out;
}

std::vector<model::ExternalLoad> loads_at(const std::vector<ResolvedForce>& forces, const Table& data, double t) {
  const Eigen::VectorXd& T = data.time;
  const Eigen::Index n = T.size();
  Eigen::Index i1 = std::upper_bound(T.data(), T.data() + n, t) - T.data();
  i1 = std::clamp<Eigen::Index>(i1, 1, n - 1);
  const Eigen::Index i0 = i1 - 1;
  double w = n > 1 ? (t - T[i0]) / (T[i1] - T[i0]) : 0.0;
  w = std::clamp(w, 0.0, 1.0);
  if (std::abs(t - T[i0]) < 1e-9) w = 0.0;
  if (std::abs(t - T[i1]) < 1e-9) w = 1.0;
  auto at = [&](int c) { return c < 0 ? 0.0 : (1 - w) * data.data(i0, c) + w * data.data(i1, c); };
  std::vector<model::ExternalLoad> out;
  for (const auto& f : forces) {
    model::ExternalLoad L;
    L.body = f.body;
    for (int k = 0; k < 3; ++k) {
      L.force_G[k] = at(f.force[k]);
      L.point_G[k] = at(f.point[k]);
      L.moment_G[k] = at(f.torque[k]);
    }
    out.push_back(L);
  }
  return out;
}

}  // namespace sprintsim::preprocess
