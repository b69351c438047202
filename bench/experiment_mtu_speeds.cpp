// Experiment: how fast would each MTU's fibres have to shorten to follow a study's measured
// kinematics with a rigid tendon? Prints, per trial, the MTUs whose MTU shortening speed
// exceeds their maximal contraction speed v_max·lᴹ₀ (the De Groote force–velocity curve gives
// no active force beyond it), the time of the peak, and the normalised tendon-force rate the
// tendon would need to take up the excess at F̃ᵀ = 1 (dlᵀ/dF̃ᵀ ≈ lᵀₛ/(k_T·F̃ᵀ) from the
// exponential tendon curve) — to compare with bounds.tendon_force_rate.
// Then the hard limits of the implicit formulation on a slack MTU (F̃ᵀ at its bound 0, so the
// tendon at its slack length and the fibre following the MTU): its length may not fall below
// lᵀₛ (the fibre's cos α would turn negative), and it may shorten only as fast as the fibre's
// force at full activation, f_a f_v(ṽ) + f_p + β ṽ, stays >= 0 (eq. 69; the speed ṽ* where it
// is 0; at lower activation the limit is slower). With β > 0 and a short fibre (f_a small) ṽ*
// is small. Faster than ṽ* the MTU must be loaded beforehand so the tendon can recoil.
//
//   build/bench/experiment_mtu_speeds examples/dorn_sprint_track.toml [--set KEY=VALUE]...
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "sprintsim/muscle/degroote2016.hpp"
#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/study/study.hpp"

using namespace sprintsim;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: experiment_mtu_speeds STUDY.toml [--set KEY=VALUE]...\n");
    return 2;
  }
  std::vector<std::string> overrides;
  for (int i = 2; i + 1 < argc; i += 2)
    if (std::string(argv[i]) == "--set") overrides.push_back(argv[i + 1]);
  const auto study = study::read_study(argv[1], overrides);
  study::RunOptions ro;
  const std::string out = "/tmp/sprintsim_mtu_speeds";
  mkdir(out.c_str(), 0755);
  const auto mode = study.trials.size() > 1 ? study::StudyMode::Calibrate : study::StudyMode::Track;
  const auto ps = study::prepare_study(study, mode, ro, out);
  if (!ps.muscles) {
    std::fprintf(stderr, "the study has no muscles\n");
    return 2;
  }
  const auto& ms = *ps.muscles;
  const int nm = static_cast<int>(ms.names.size());
  for (size_t t = 0; t < ps.trials.size(); ++t) {
    const auto& T = ps.trials[t];
    std::vector<double> worst(static_cast<size_t>(nm), 0), when(static_cast<size_t>(nm), 0);
    std::vector<double> stretch(static_cast<size_t>(nm), 0), when_stretch(static_cast<size_t>(nm), 0);
    std::vector<double> longest(static_cast<size_t>(nm), 0), shortest(static_cast<size_t>(nm), 1e9);
    std::vector<double> slack_ratio(static_cast<size_t>(nm), 0), when_slack(static_cast<size_t>(nm), 0), lmt_min(static_cast<size_t>(nm), 1e9),
        when_short(static_cast<size_t>(nm), 0);
    for (Eigen::Index i = 0; i < T.time.size(); ++i) {
      const Eigen::VectorXd a = Eigen::VectorXd::Constant(nm, 0.5), F = Eigen::VectorXd::Constant(nm, 1.0),
                            dF = Eigen::VectorXd::Zero(nm);
      const auto e = muscle::evaluate_muscles(ms, T.q.row(i).transpose(), T.v.row(i).transpose(), a, F, dF);
      for (int m = 0; m < nm; ++m) {
        const auto& p = ms.parameters[static_cast<size_t>(m)];
        const double vn = -e.speed[m] / (p.max_contraction_velocity * p.optimal_fiber_length);
        if (vn > worst[static_cast<size_t>(m)]) worst[static_cast<size_t>(m)] = vn, when[static_cast<size_t>(m)] = T.time[i];
        if (-vn > stretch[static_cast<size_t>(m)]) stretch[static_cast<size_t>(m)] = -vn, when_stretch[static_cast<size_t>(m)] = T.time[i];
        // Normalised fibre length with a rigid tendon (constant fibre width lᴹ₀ sin α₀).
        const double w = p.optimal_fiber_length * std::sin(p.pennation_at_optimal), d = e.length[m] - p.tendon_slack_length;
        const double lm = std::sqrt(d * d + w * w) / p.optimal_fiber_length;
        const double dn = d / p.optimal_fiber_length;
        if (dn < lmt_min[static_cast<size_t>(m)]) lmt_min[static_cast<size_t>(m)] = dn, when_short[static_cast<size_t>(m)] = T.time[i];
        if (d > 0 && e.speed[m] < 0) {  // slack: the fibre shortens with the MTU (rigid, slack tendon)
          const double cosa = d / (lm * p.optimal_fiber_length), fa = muscle::calc_active_force_length(lm).f,
                       fp = muscle::calc_passive_force_length(lm, p.passive_zero_length).f;
          auto force = [&](double vt) { return fa * muscle::calc_force_velocity(vt).f + fp + p.fiber_damping * vt; };
          double lo = -3.0, hi = 0.0;  // force(0) > 0; bisect for the zero-force speed ṽ* in [-3, 0]
          if (force(0.0) < 0) {  // pushes even at rest (f_p < 0 of eq. 61 beats f_a): no speed is feasible
            slack_ratio[static_cast<size_t>(m)] = HUGE_VAL, when_slack[static_cast<size_t>(m)] = T.time[i];
          } else if (force(lo) < 0) {
            for (int it = 0; it < 60; ++it) (force(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
            const double vdata = e.speed[m] * cosa / (p.max_contraction_velocity * p.optimal_fiber_length);
            const double ratio = vdata / hi;  // > 1: shorter faster than a slack MTU can
            if (ratio > slack_ratio[static_cast<size_t>(m)]) slack_ratio[static_cast<size_t>(m)] = ratio, when_slack[static_cast<size_t>(m)] = T.time[i];
          }
        }
        longest[static_cast<size_t>(m)] = std::max(longest[static_cast<size_t>(m)], d > 0 ? lm : 0.0);
        shortest[static_cast<size_t>(m)] = std::min(shortest[static_cast<size_t>(m)], d > 0 ? lm : 0.0);
      }
    }
    std::vector<int> idx(static_cast<size_t>(nm));
    for (int m = 0; m < nm; ++m) idx[static_cast<size_t>(m)] = m;
    std::sort(idx.begin(), idx.end(), [&](int x, int y) { return worst[static_cast<size_t>(x)] > worst[static_cast<size_t>(y)]; });
    std::printf("trial %s (%.3f-%.3f s, %d samples): MTUs shortening faster than v_max with a rigid tendon\n",
                study.trials[t].name.c_str(), T.time[0], T.time[T.time.size() - 1], static_cast<int>(T.time.size()));
    std::printf("  %-14s %9s %8s %22s\n", "MTU", "peak/vmax", "at [s]", "tendon dF/dt needed [1/s]");
    int shown = 0;
    for (int m : idx) {
      const auto& p = ms.parameters[static_cast<size_t>(m)];
      if (worst[static_cast<size_t>(m)] <= 1.0) break;
      const double excess = (worst[static_cast<size_t>(m)] - 1.0) * p.max_contraction_velocity * p.optimal_fiber_length;
      const double rate = excess * p.tendon_stiffness / p.tendon_slack_length;  // at F̃ᵀ = 1
      std::printf("  %-14s %9.2f %8.3f %22.0f\n", ms.names[static_cast<size_t>(m)].c_str(), worst[static_cast<size_t>(m)],
                  when[static_cast<size_t>(m)], rate);
      ++shown;
    }
    if (!shown) std::printf("  none\n");
    // Lengthening beyond v_max: the fibre velocity (bounded to [-1, 1] v_max) cannot follow either.
    std::sort(idx.begin(), idx.end(), [&](int x, int y) { return stretch[static_cast<size_t>(x)] > stretch[static_cast<size_t>(y)]; });
    std::printf("  MTUs lengthening faster than v_max with a rigid tendon (peak/vmax, at [s]):");
    shown = 0;
    for (int m : idx) {
      if (stretch[static_cast<size_t>(m)] <= 1.0) break;
      std::printf("%s %s %.2f %.3f", shown++ % 4 ? "," : "\n   ", ms.names[static_cast<size_t>(m)].c_str(),
                  stretch[static_cast<size_t>(m)], when_stretch[static_cast<size_t>(m)]);
    }
    std::printf("%s\n", shown ? "" : " none");
    std::printf("  slack-MTU limits (full activation, the study's fibre damping %.3g):\n", ms.parameters.empty() ? 0.0 : ms.parameters[0].fiber_damping);
    std::printf("    MTU shorter than its tendon slack length (min (lMT - lTs)/lM0, at [s]):");
    shown = 0;
    for (int m = 0; m < nm; ++m)
      if (lmt_min[static_cast<size_t>(m)] < 0)
        std::printf("%s %s %.2f %.3f", shown++ % 4 ? "," : "\n     ", ms.names[static_cast<size_t>(m)].c_str(),
                    lmt_min[static_cast<size_t>(m)], when_short[static_cast<size_t>(m)]);
    std::printf("%s\n", shown ? "" : " none");
    std::sort(idx.begin(), idx.end(), [&](int x, int y) { return slack_ratio[static_cast<size_t>(x)] > slack_ratio[static_cast<size_t>(y)]; });
    std::printf("    shortening faster than a slack MTU can (peak speed / zero-force speed, at [s]):");
    shown = 0;
    for (int m : idx) {
      if (slack_ratio[static_cast<size_t>(m)] <= 1.0) break;
      if (std::isinf(slack_ratio[static_cast<size_t>(m)]))
        std::printf("%s %s at rest %.3f", shown++ % 4 ? "," : "\n     ", ms.names[static_cast<size_t>(m)].c_str(),
                    when_slack[static_cast<size_t>(m)]);
      else
        std::printf("%s %s %.2f %.3f", shown++ % 4 ? "," : "\n     ", ms.names[static_cast<size_t>(m)].c_str(),
                    slack_ratio[static_cast<size_t>(m)], when_slack[static_cast<size_t>(m)]);
    }
    std::printf("%s\n", shown ? "" : " none");
    // Fibre lengths outside the force–length curve's useful range (rigid tendon): beyond 1.6 lᴹ₀
    // the passive force alone exceeds ~2.6 Fᴹ₀·cos α; below 0.5 there is little active force.
    std::printf("  rigid-tendon fibre lengths outside [0.5, 1.6] lM0 (MTU: min-max):");
    int out_of_range = 0;
    for (int m = 0; m < nm; ++m)
      if (longest[static_cast<size_t>(m)] > 1.6 || shortest[static_cast<size_t>(m)] < 0.5) {
        std::printf("%s %s %.2f-%.2f", out_of_range++ % 4 ? "," : "\n   ", ms.names[static_cast<size_t>(m)].c_str(),
                    shortest[static_cast<size_t>(m)], longest[static_cast<size_t>(m)]);
      }
    std::printf("%s\n", out_of_range ? "" : " none");
  }
  return 0;
}
