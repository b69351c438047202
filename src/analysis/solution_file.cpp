#include "sprintsim/analysis/solution_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/interpolate.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::analysis {

namespace {
/// "q[knee_angle_r]@trial.node12" → "q[knee_angle_r]@trial" (the series a variable belongs to).
std::string series_of(const std::string& name) {
  const auto dot = name.rfind(".node");
  return dot == std::string::npos ? name : name.substr(0, dot);
}
}  // namespace

void write_solution(const std::string& path, const problem::TrackingProblem& P, const Eigen::VectorXd& x) {
  const Eigen::VectorXd t = P.variable_times();
  std::ostringstream o;
  o << "variable,time,value\n" << std::setprecision(17);
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    o << P.layout().variable_name(static_cast<int>(k)) << ",";
    if (std::isfinite(t[k])) o << t[k];
    o << "," << x[k] << "\n";
  }
  text::write_file_atomic(path, o.str());
}

SolutionSeries read_solution_csv(const std::string& file) {
  std::istringstream in(text::read_file(file, "warm-start solution (expected a run folder's solution.csv)"));
  std::string line;
  std::getline(in, line);
  if (text::trim(line) != "variable,time,value")
    throw InputError(file + ":1: expected the header 'variable,time,value', found " + text::quote_token(line));
  std::map<std::string, std::vector<std::pair<double, double>>> samples;  // series → (time, value)
  std::map<std::string, double> fixed;  // untimed (parameters)
  for (int ln = 2; std::getline(in, line); ++ln) {
    if (text::trim(line).empty()) continue;
    const auto c1 = line.find(','), c2 = line.find(',', c1 == std::string::npos ? 0 : c1 + 1);
    if (c1 == std::string::npos || c2 == std::string::npos)
      throw InputError(file + ":" + std::to_string(ln) + ": expected 'variable,time,value', found '" + line + "'");
    const std::string name = line.substr(0, c1), ts = line.substr(c1 + 1, c2 - c1 - 1), vs = line.substr(c2 + 1);
    char* end = nullptr;
    const double v = std::strtod(vs.c_str(), &end);
    if (vs.empty() || end == vs.c_str() || !std::isfinite(v))
      throw InputError(file + ":" + std::to_string(ln) + ": column 'value': expected a number, found '" + vs + "'");
    if (ts.empty()) {
      fixed[name] = v;
      continue;
    }
    const double tt = std::strtod(ts.c_str(), &end);
    if (end == ts.c_str() || !std::isfinite(tt))
      throw InputError(file + ":" + std::to_string(ln) + ": column 'time': expected a number, found '" + ts + "'");
    samples[series_of(name)].emplace_back(tt, v);
  }
  SolutionSeries out;
  auto& series = out.series;
  for (auto& [k, s] : samples) {
    std::sort(s.begin(), s.end());
    auto& [ts, vs] = series[k];
    ts.resize(static_cast<Eigen::Index>(s.size()));
    vs.resize(ts.size());
    for (size_t j = 0; j < s.size(); ++j) ts[static_cast<Eigen::Index>(j)] = s[j].first, vs[static_cast<Eigen::Index>(j)] = s[j].second;
  }
  out.fixed = std::move(fixed);
  return out;
}

Eigen::VectorXd warm_start_guess(const problem::TrackingProblem& P, const std::string& file, int* matched) {
  return warm_start_guess(P, std::vector<std::string>{file}, matched);
}

Eigen::VectorXd warm_start_guess(const problem::TrackingProblem& P, const std::vector<std::string>& files, int* matched) {
  if (files.empty()) throw std::invalid_argument("warm_start_guess: no solution file");
  SolutionSeries sol;
  for (const auto& f : files) {  // the first file that has a series or parameter gives it
    SolutionSeries one = read_solution_csv(f);
    sol.series.insert(one.series.begin(), one.series.end());
    sol.fixed.insert(one.fixed.begin(), one.fixed.end());
  }
  const std::string file = files.size() == 1 ? files.front() : files.front() + " (and " + std::to_string(files.size() - 1) + " more)";
  const auto& series = sol.series;
  const auto& fixed = sol.fixed;
  Eigen::VectorXd x = P.initial_guess();
  const Eigen::VectorXd t = P.variable_times();
  int n = 0;
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    const std::string name = P.layout().variable_name(static_cast<int>(k));
    if (!std::isfinite(t[k])) {
      if (auto it = fixed.find(name); it != fixed.end()) x[k] = it->second, ++n;
      continue;
    }
    const auto it = series.find(series_of(name));
    if (it == series.end()) continue;
    x[k] = interpolate_linear(it->second.first, it->second.second, t[k]);
    ++n;
  }
  if (n == 0) throw InputError(file + ": no variable of this problem is in the warm-start solution (other trial names?)");
  if (matched) *matched = n;
  return x;
}

}  // namespace sprintsim::analysis
