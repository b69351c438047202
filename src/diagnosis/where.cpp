// Where a run misses its data: each tracked channel's RMSD in each phase window of the trial
// (docs/diagnosis.md, "Where"), at the mesh points.
#include <cmath>
#include <limits>

#include "sprintsim/diagnosis/diagnosis.hpp"

namespace sprintsim::diagnosis {
namespace {
constexpr double kDeg = 180.0 / 3.14159265358979323846;
constexpr double kImpact = 0.030;  // [s] the first 30 ms of stance (issue 33: impact)

const char* phase_of(double t, double td, double to) {
  if (t < td) return "flight_before";
  if (t >= to) return "flight_after";
  if (t < td + kImpact) return "impact";
  return t < 0.5 * (td + kImpact + to) ? "mid_stance" : "push_off";
}
}  // namespace

std::vector<WhereCell> where_table(const problem::TrialSolution& s, double td, double to,
                                   const std::vector<std::string>& names, const std::vector<bool>& translation,
                                   const std::vector<bool>& moment_tracked) {
  const std::vector<std::string> phases = {"flight_before", "impact", "mid_stance", "push_off", "flight_after"};
  std::vector<WhereCell> out;
  const Eigen::Index rows = s.time.size();
  auto add = [&](const std::string& channel, const std::string& unit, const Eigen::VectorXd& sim,
                 const Eigen::VectorXd& data, double factor) {
    const double range = (data.maxCoeff() - data.minCoeff()) * factor;
    for (const auto& ph : phases) {
      WhereCell c{channel, unit, ph, 0, 0, 0};
      double ss = 0;
      for (Eigen::Index i = 0; i < rows; ++i)
        if (ph == phase_of(s.time[i], td, to)) {
          const double e = (sim[i] - data[i]) * factor;
          ss += e * e;
          ++c.samples;
        }
      if (c.samples == 0) continue;
      c.rmsd = std::sqrt(ss / c.samples);
      c.relative = range > 0 ? c.rmsd / range : std::numeric_limits<double>::quiet_NaN();  // no range: not comparable
      out.push_back(c);
    }
  };
  for (size_t k = 0; k < names.size(); ++k) {
    const auto ci = static_cast<Eigen::Index>(k);
    if (std::find(s.untracked.begin(), s.untracked.end(), static_cast<int>(k)) != s.untracked.end()) continue;
    add("q." + names[k], translation[k] ? "cm" : "deg", s.q.col(ci), s.q_exp.col(ci), translation[k] ? 100.0 : kDeg);
  }
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) add(std::string("grf.f") + axes[a], "N", s.grf_force.col(a), s.grf_force_exp.col(a), 1.0);
  for (int a = 0; a < 3; ++a) add(std::string("grf.m") + axes[a], "N m", s.grf_moment.col(a), s.grf_moment_exp.col(a), 1.0);
  for (size_t k = 0; k < names.size(); ++k) {
    const auto ci = static_cast<Eigen::Index>(k);
    if (!moment_tracked[k] || s.joint_moments_exp.col(ci).cwiseAbs().maxCoeff() <= 0) continue;
    add("moment." + names[k], translation[k] ? "N" : "N m", s.joint_moments.col(ci), s.joint_moments_exp.col(ci), 1.0);
  }
  return out;
}

WrenchSummary wrench_summary(const problem::TrialSolution& s, double td, double to,
                             const std::vector<std::string>& root_names, const std::vector<bool>& translation) {
  const std::vector<std::string> phases = {"flight_before", "impact", "mid_stance", "push_off", "flight_after"};
  WrenchSummary w;
  const Eigen::Index rows = s.time.size();
  for (size_t k = 0; k < root_names.size(); ++k) {
    const auto col = s.pelvis_residuals.col(static_cast<Eigen::Index>(k));
    for (const auto& ph : phases) {
      WrenchCell c{root_names[k], translation[k] ? "N" : "N m", ph, 0, 0, 0};
      for (Eigen::Index i = 0; i < rows; ++i)
        if (ph == phase_of(s.time[i], td, to)) {
          c.mean += col[i];
          c.rms += col[i] * col[i];
          ++c.samples;
        }
      if (c.samples == 0) continue;
      c.mean /= c.samples;
      c.rms = std::sqrt(c.rms / c.samples);
      w.cells.push_back(c);
    }
  }
  // Signatures over the translations: flight against stance, and the least-squares fit of the
  // residual force to the simulated GRF through the origin, r ≈ k G (a mass error, eq. 165b).
  double ff = 0, fs = 0, rg = 0, gg = 0, rr = 0;
  int nf = 0, ns = 0;
  for (Eigen::Index i = 0; i < rows; ++i) {
    double r2 = 0;
    for (size_t k = 0, a = 0; k < root_names.size(); ++k) {
      if (!translation[k]) continue;
      const double r = s.pelvis_residuals(i, static_cast<Eigen::Index>(k)), g = s.grf_force(i, static_cast<Eigen::Index>(a++));
      r2 += r * r;
      rg += r * g;
      gg += g * g;
      rr += r * r;
    }
    const bool flight = s.time[i] < td || s.time[i] >= to;
    (flight ? ff : fs) += r2;
    ++(flight ? nf : ns);
  }
  w.flight_force_rms = nf ? std::sqrt(ff / nf) : std::numeric_limits<double>::quiet_NaN();
  w.stance_force_rms = ns ? std::sqrt(fs / ns) : std::numeric_limits<double>::quiet_NaN();
  w.grf_fraction = gg > 0 ? rg / gg : std::numeric_limits<double>::quiet_NaN();
  w.grf_fraction_r2 = gg > 0 && rr > 0 ? rg * rg / (gg * rr) : std::numeric_limits<double>::quiet_NaN();
  return w;
}

}  // namespace sprintsim::diagnosis
