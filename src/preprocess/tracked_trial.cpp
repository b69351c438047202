#include "sprintsim/preprocess/tracked_trial.hpp"

#include "sprintsim/core/error.hpp"

namespace sprintsim::preprocess {

problem::TrackedTrial make_tracked_trial(const Trial& T, int intervals, const std::string& name) {
  problem::TrackedTrial t;
  t.name = name.empty() ? (T.name.empty() ? "trial0" : T.name) : name;
  t.t0 = T.window.start;
  t.tf = T.window.end;
  t.intervals = intervals;
  t.time = T.time;
  t.q = T.q;
  t.v = T.v;
  t.a = T.a;
  t.touchdown = T.stance.touchdown;
  t.takeoff = T.stance.takeoff;
  const GrfSeries* g = nullptr;
  for (const auto& s : T.grf)
    if (s.foot == T.stance.foot) g = &s;
  if (!g) throw InputError("trial '" + t.name + "': no GRF for the stance foot '" + T.stance.foot + "'");
  // Force-weighted mean centre of pressure over the loaded samples.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double wsum = 0;
  for (Eigen::Index k = 0; k < g->force.rows(); ++k) {
    const double fy = g->force(k, 1);
    if (fy > 20) {
      c += fy * g->cop.row(k).transpose();
      wsum += fy;
    }
  }
  if (wsum > 0) c /= wsum;
  c.y() = 0;
  t.moment_point = c;
  t.grf_force = g->force;
  t.grf_moment.resize(g->force.rows(), 3);
  for (Eigen::Index k = 0; k < g->force.rows(); ++k) {
    const Eigen::Vector3d F = g->force.row(k).transpose(), p = g->cop.row(k).transpose(), M = g->moment.row(k).transpose();
    t.grf_moment.row(k) = ((p - c).cross(F) + M).transpose();
  }
  t.joint_moments = T.joint_moments.data;
  return t;
}

}  // namespace sprintsim::preprocess
