#include "sprintsim/analysis/solver_diagnostics.hpp"

#include <algorithm>
#include <map>
#include <utility>

namespace sprintsim::analysis {

std::vector<GroupViolation> constraint_violations(const problem::TrackingProblem& P, const nlp::SparseNlp& nlp,
                                                  const Eigen::VectorXd& y) {
  Eigen::VectorXd xl, xu, gl, gu, g;
  nlp.bounds(xl, xu, gl, gu);
  nlp.constraints(y, g);
  std::map<std::string, std::pair<double, int>> worst;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    const double v = std::max({0.0, gl[i] - g[i], g[i] - gu[i]});
    const std::string name = P.layout().constraint_name(static_cast<int>(i));
    auto& w = worst[name.substr(0, name.find('['))];
    if (v >= w.first) w = {v, static_cast<int>(i)};
  }
  std::vector<GroupViolation> out;
  for (const auto& [grp, w] : worst) out.push_back({grp, w.first, P.layout().constraint_name(w.second)});
  return out;
}

std::vector<ActiveBound> active_bounds(const problem::TrackingProblem& P, const nlp::SparseNlp& nlp,
                                       const Eigen::VectorXd& y, double tolerance) {
  Eigen::VectorXd xl, xu, gl, gu;
  nlp.bounds(xl, xu, gl, gu);
  std::vector<ActiveBound> out;
  std::map<std::pair<std::string, bool>, size_t> index;
  for (Eigen::Index k = 0; k < y.size(); ++k) {
    if (!(xu[k] > xl[k])) continue;
    const bool lo = y[k] <= xl[k] + tolerance * 0.5 * (xu[k] - xl[k]), hi = y[k] >= xu[k] - tolerance * 0.5 * (xu[k] - xl[k]);
    if (!lo && !hi) continue;
    const std::string name = P.layout().variable_name(static_cast<int>(k));
    const auto dot = name.rfind(".node");
    const std::string series = name.substr(0, dot);
    const auto [it, fresh] = index.try_emplace({series, hi}, out.size());
    if (fresh) out.push_back({series, hi, {}});
    if (dot != std::string::npos) out[it->second].nodes.push_back(std::stoi(name.substr(dot + 5)));
  }
  return out;
}

}  // namespace sprintsim::analysis
