#include "sprintsim/analysis/rmsd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace sprintsim::analysis {

namespace {
constexpr double kDeg = 180.0 / M_PI;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double rms(const Eigen::VectorXd& d) { return std::sqrt(d.squaredNorm() / static_cast<double>(d.size())); }

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
}  // namespace

double TrialRmsd::category(const std::string& key) const {
  for (const auto& [k, v] : categories)
    if (k == key) return v;
  return kNaN;
}

TrialRmsd calc_trial_rmsd(const problem::TrialSolution& s, const model::ModelSpec& spec,
                          const model::CoordinateGroups& groups, double BW) {
  using model::CoordinateGroup;
  TrialRmsd R;
  R.name = s.name;
  const Eigen::Index N = s.time.size() - 1;  // interval starts 0..N−1
  std::vector<double> pel_ang, pel_tr, ll_ang, trunk_ang, ul_ang, ll_mom;
  for (size_t c = 0; c < spec.coordinates.size(); ++c) {
    const auto ci = static_cast<Eigen::Index>(c);
    const bool rot = spec.coordinates[c].motion != model::MotionType::Translational;
    const bool untracked = std::find(s.untracked.begin(), s.untracked.end(), static_cast<int>(c)) != s.untracked.end();
    // An untracked coordinate (locked in IK, so not measured) has no tracking error.
    const double e = untracked ? kNaN : rms(s.q.col(ci) - s.q_exp.col(ci)) * (rot ? kDeg : 100.0);
    R.entries.emplace_back("q." + spec.coordinates[c].name + (rot ? "_deg" : "_cm"), e);
    if (untracked) continue;
    switch (groups.group[c]) {
      case CoordinateGroup::PelvisRotation: pel_ang.push_back(e); break;
      case CoordinateGroup::PelvisTranslation: pel_tr.push_back(e); break;
      case CoordinateGroup::Trunk: trunk_ang.push_back(e); break;
      case CoordinateGroup::UpperLimb: ul_ang.push_back(e); break;
      case CoordinateGroup::LowerLimb: ll_ang.push_back(e); break;
    }
  }
  const char* ax[3] = {"x", "y", "z"};
  double grf_bw = 0, grf_pc = 0;
  int n_pc = 0;
  for (int a = 0; a < 3; ++a) {
    const Eigen::VectorXd d = (s.grf_force.col(a) - s.grf_force_exp.col(a)).head(N);
    const double peak = s.grf_force_exp.col(a).head(N).cwiseAbs().maxCoeff();
    const double pc = peak > 0.01 * BW ? 100 * rms(d) / peak : kNaN;
    R.entries.emplace_back(std::string("grf.f") + ax[a] + "_bw", rms(d) / BW);
    R.entries.emplace_back(std::string("grf.f") + ax[a] + "_percent", pc);
    if (a == 1) R.vertical_grf_percent = pc;
    grf_bw += rms(d) / BW / 3;
    if (std::isfinite(pc)) grf_pc += pc, ++n_pc;
  }
  grf_pc = n_pc ? grf_pc / n_pc : 0.0;
  for (int a = 0; a < 3; ++a)
    R.entries.emplace_back(std::string("grf.m") + ax[a] + "_nm", rms((s.grf_moment.col(a) - s.grf_moment_exp.col(a)).head(N)));
  for (size_t c = 0; c < spec.coordinates.size(); ++c) {
    const auto g = groups.group[c];
    if (g == CoordinateGroup::PelvisRotation || g == CoordinateGroup::PelvisTranslation || groups.mtp[c]) continue;
    const auto ci = static_cast<Eigen::Index>(c);
    const double e = rms((s.joint_moments.col(ci) - s.joint_moments_exp.col(ci)).head(N));
    R.entries.emplace_back("moment." + spec.coordinates[c].name + "_nm", e);
    if (g == CoordinateGroup::LowerLimb) ll_mom.push_back(e);
  }
  R.categories = {{"pelvis_angles_deg", mean(pel_ang)},    {"pelvis_translations_cm", mean(pel_tr)},
                  {"lower_limb_angles_deg", mean(ll_ang)}, {"trunk_angles_deg", mean(trunk_ang)},
                  {"upper_limb_angles_deg", mean(ul_ang)}, {"grf_bw", grf_bw},
                  {"grf_percent", grf_pc},                 {"lower_limb_moments_nm", mean(ll_mom)}};
  // Dynamic consistency: the largest pelvis residual force and moment.
  const auto& root = spec.joints.front().coordinates;
  for (Eigen::Index i = 0; i < N; ++i)
    for (Eigen::Index k = 0; k < s.pelvis_residuals.cols(); ++k) {
      const bool rot = spec.coordinates[static_cast<size_t>(root[static_cast<size_t>(k)])].motion != model::MotionType::Translational;
      double& worst = rot ? R.max_pelvis_residual_moment : R.max_pelvis_residual_force;
      worst = std::max(worst, std::abs(s.pelvis_residuals(i, k)));
    }
  return R;
}

}  // namespace sprintsim::analysis
