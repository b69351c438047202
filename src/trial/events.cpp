#include "sprintsim/trial/events.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "sprintsim/core/error.hpp"

namespace sprintsim::trial {

std::vector<Stance> find_stances(const Table& grf, const std::string& column, const std::string& foot,
                                 double threshold) {
  const Eigen::VectorXd f = grf.column(column);
  std::vector<Stance> out;
  const Eigen::Index n = f.size();
  bool crossed = false;
  for (Eigen::Index i = 1; i < n; ++i) {
    if (!std::isfinite(f[i])) {
      throw InputError(where(grf.file, grf.first_data_line + static_cast<int>(i)) + ": column '" + column +
                       "' is NaN, expected a number to find events");
    }
    if (f[i - 1] < threshold && f[i] >= threshold) {
      crossed = true;
      Eigen::Index j = i;
      while (j + 1 < n && f[j + 1] >= threshold) ++j;
      if (j + 1 >= n) break;  // still loaded at the end: incomplete stance
      out.push_back({foot, grf.time[i], grf.time[j + 1], i, j + 1});
      i = j;
    }
  }
  if (!crossed) {
    std::ostringstream m;
    m << grf.file << ": column '" << column << "' never rises through " << threshold << " N (its maximum is "
      << f.maxCoeff() << " N); expected at least one stance";
    throw InputError(m.str());
  }
  return out;
}

Window analysis_window(const Stance& s, const Table& grf, const Eigen::VectorXd& mocap, int frames,
                       const std::string& mocap_file) {
  const Eigen::Index n = grf.time.size();
  const Eigen::Index i0 = s.first - frames, i1 = s.last + frames;
  std::ostringstream m;
  m << std::setprecision(6);
  if (i0 < 0 || i1 >= n) {
    m << grf.file << ": the window of the " << s.foot << " stance " << s.touchdown << "–" << s.takeoff << " s ("
      << frames << " GRF frames before and after) runs off the GRF record (" << grf.time[0] << "–" << grf.time[n - 1]
      << " s)";
    throw InputError(m.str());
  }
  auto snap = [&](double t) {
    Eigen::Index best = 0;
    for (Eigen::Index k = 1; k < mocap.size(); ++k)
      if (std::abs(mocap[k] - t) < std::abs(mocap[best] - t)) best = k;
    return best;
  };
  const double t0 = grf.time[i0], t1 = grf.time[i1];
  const double dt = mocap.size() > 1 ? (mocap[mocap.size() - 1] - mocap[0]) / static_cast<double>(mocap.size() - 1) : 0.0;
  if (t0 < mocap[0] - 0.5 * dt || t1 > mocap[mocap.size() - 1] + 0.5 * dt) {
    m << (mocap_file.empty() ? std::string("motion capture") : mocap_file) << ": the window " << t0 << "–" << t1
      << " s of the " << s.foot << " stance at " << s.touchdown << " s runs off the kinematics ("
      << mocap[0] << "–" << mocap[mocap.size() - 1] << " s)";
    throw InputError(m.str());
  }
  Window w;
  w.search_frames = frames;
  w.start = mocap[snap(t0)];  // (47)
  w.end = mocap[snap(t1)];
  return w;
}

}  // namespace sprintsim::trial
