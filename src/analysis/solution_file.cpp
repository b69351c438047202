#include "sprintsim/analysis/solution_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <tuple>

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
  // series → (time, value, line); untimed (parameters) → (value, line)
  std::map<std::string, std::vector<std::tuple<double, double, int>>> samples;
  std::map<std::string, std::pair<double, int>> fixed;
  std::map<std::string, int> seen;  // variable name → its line
  for (int ln = 2; std::getline(in, line); ++ln) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (text::trim(line).empty()) continue;
    const std::string at = file + ":" + std::to_string(ln);
    const auto f = text::split(line, ',');
    if (f.size() != 3)
      throw InputError(at + ": a row of " + std::to_string(f.size()) + " comma-separated fields, expected 3 (variable,time,value)");
    const std::string& name = f[0];
    if (text::trim(name).empty()) throw InputError(at + ": column 'variable' is empty, expected a variable name");
    if (const auto it = seen.find(name); it != seen.end())
      throw InputError(at + ": variable " + text::quote_token(name) + " appears again (first on line " +
                       std::to_string(it->second) + "), expected each variable once");
    seen[name] = ln;
    const double v = text::parse_finite(f[2], at + ":3", "column 'value'");
    if (text::trim(f[1]).empty()) {
      fixed[name] = {v, ln};
      continue;
    }
    const double t = text::parse_finite(f[1], at + ":2", "column 'time'");
    samples[series_of(name)].emplace_back(t, v, ln);
  }
  if (seen.empty()) throw InputError(file + ": no rows after the header, expected a run folder's solution.csv");
  SolutionSeries out;
  auto& series = out.series;
  for (auto& [k, s] : samples) {
    std::sort(s.begin(), s.end());
    for (size_t j = 1; j < s.size(); ++j)
      if (std::get<0>(s[j]) == std::get<0>(s[j - 1]))
        throw InputError(file + ":" + std::to_string(std::max(std::get<2>(s[j]), std::get<2>(s[j - 1]))) + ": series " +
                         text::quote_token(k) + " has two values at time " + text::format_number(std::get<0>(s[j])) +
                         " (also line " + std::to_string(std::min(std::get<2>(s[j]), std::get<2>(s[j - 1]))) +
                         "), expected one per time");
    auto& [ts, vs] = series[k];
    ts.resize(static_cast<Eigen::Index>(s.size()));
    vs.resize(ts.size());
    for (size_t j = 0; j < s.size(); ++j)
      ts[static_cast<Eigen::Index>(j)] = std::get<0>(s[j]), vs[static_cast<Eigen::Index>(j)] = std::get<1>(s[j]);
  }
  for (const auto& [k, v] : fixed) out.fixed[k] = v.first;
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
  int n = 0, inside = 0, timed = 0;
  double lo = INFINITY, hi = -INFINITY;    // the matched series' time span
  double tlo = INFINITY, thi = -INFINITY;  // the problem's
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    if (std::isfinite(t[k])) tlo = std::min(tlo, t[k]), thi = std::max(thi, t[k]);
    const std::string name = P.layout().variable_name(static_cast<int>(k));
    if (!std::isfinite(t[k])) {
      if (auto it = fixed.find(name); it != fixed.end()) x[k] = it->second, ++n;
      continue;
    }
    const auto it = series.find(series_of(name));
    if (it == series.end()) continue;
    const Eigen::VectorXd& ts = it->second.first;
    x[k] = interpolate_linear(ts, it->second.second, t[k]);
    ++n, ++timed;
    lo = std::min(lo, ts[0]), hi = std::max(hi, ts[ts.size() - 1]);
    if (t[k] >= ts[0] - 1e-6 && t[k] <= ts[ts.size() - 1] + 1e-6) ++inside;
  }
  if (n == 0) throw InputError(file + ": no variable of this problem is in the warm-start solution (other trial names?)");
  if (timed > 0 && inside == 0)
    throw InputError(file + ": its times (" + text::format_number(lo) + " to " + text::format_number(hi) +
                     " s) lie outside the problem's window (" + text::format_number(tlo) + " to " +
                     text::format_number(thi) + " s), expected a solution of the same trial");
  if (matched) *matched = n;
  return x;
}

}  // namespace sprintsim::analysis
