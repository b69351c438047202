#include "sprintsim/model/station_kinematics.hpp"

#include <algorithm>
#include <string>

#include "rnea.hpp"
#include "sprintsim/core/error.hpp"

namespace sprintsim::model {

using detail::Dual;
using detail::Vec3;

std::vector<int> path_coordinates(const ModelSpec& spec, int body) {
  std::vector<int> out;
  for (int b = body; b != kGround;) {
    const Joint& j = spec.joints[static_cast<size_t>(spec.bodies[static_cast<size_t>(b)].joint)];
    for (const auto& ax : j.axes)
      if (ax.coordinate >= 0) out.push_back(ax.coordinate);
    b = j.parent;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<StationKinematics> calc_stations_kinematics(const Multibody& model, const Eigen::VectorXd& q,
                                                        const Eigen::VectorXd& v, const std::vector<int>& bodies,
                                                        const std::vector<Eigen::Vector3d>& points) {
  const auto& spec = model.spec();
  const int n = model.nq();
  if (q.size() != n || v.size() != n)
    throw InputError("station kinematics: q and v need " + std::to_string(n) + " entries, found " +
                     std::to_string(q.size()) + " and " + std::to_string(v.size()));
  if (bodies.size() != points.size()) throw std::logic_error("calc_stations_kinematics: one point per body");
  std::vector<int> seeds;  // every coordinate on some station's path
  for (int b : bodies) {
    if (b < 0 || b >= model.num_bodies())
      throw InputError("station on body index " + std::to_string(b) + ", expected 0.." + std::to_string(model.num_bodies() - 1));
    const auto c = path_coordinates(spec, b);
    seeds.insert(seeds.end(), c.begin(), c.end());
  }
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  // Only the joints on the stations' paths to ground are visited (the foot's chain, not the
  // whole tree).
  std::vector<char> on_path(spec.joints.size(), 0);
  for (int b : bodies)
    for (int body = b; body != kGround;) {
      const int j = spec.bodies[static_cast<size_t>(body)].joint;
      on_path[static_cast<size_t>(j)] = 1;
      body = spec.joints[static_cast<size_t>(j)].parent;
    }

  constexpr int L = 8;
  using D = Dual<L>;
  std::vector<StationKinematics> out(bodies.size());
  for (auto& k : out)
    for (auto* m : {&k.dp_dq, &k.dv_dq, &k.dw_dq, &k.dv_dv, &k.dw_dv}) m->setZero(3, n);
  auto plain = [&](const Eigen::VectorXd& x) {
    std::vector<D> d(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) d[static_cast<size_t>(i)] = D(x[i]);
    return d;
  };
  const std::vector<D> qp = plain(q), vp = plain(v), ap(static_cast<size_t>(n), D(0.0));
  const int count = static_cast<int>(seeds.size());
  bool values = false;
  // Block 0 seeds q, block 1 seeds v; at least one pass (the values) even without seeds.
  for (int block = 0; block < 2; ++block)
    for (int start = 0; start < std::max(count, block == 0 ? 1 : 0); start += L) {
      std::vector<D> qs = qp, vs = vp;
      const int lanes = std::min(L, count - start);
      for (int l = 0; l < lanes; ++l) (block == 0 ? qs : vs)[static_cast<size_t>(seeds[static_cast<size_t>(start + l)])].d[l] = 1.0;
      const auto pass = detail::forward_pass<D>(spec, qs, vs, ap, true, &on_path);
      for (size_t i = 0; i < bodies.size(); ++i) {
        const auto& s = pass.bodies[static_cast<size_t>(bodies[i])];
        const Vec3<D> r = s.R * detail::to_vec<D>(points[i]);
        const Vec3<D> p = s.o + r, vel = s.vo + detail::cross(s.w, r);
        StationKinematics& k = out[i];
        if (!values)
          for (int a = 0; a < 3; ++a) {
            k.p[a] = p[a].v;
            k.v[a] = vel[a].v;
            k.w[a] = s.w[a].v;
            for (int b = 0; b < 3; ++b) k.R_GB(a, b) = s.R.m[a][b].v;
          }
        for (int l = 0; l < lanes; ++l) {
          const int c = seeds[static_cast<size_t>(start + l)];
          for (int a = 0; a < 3; ++a) {
            if (block == 0) {
              k.dp_dq(a, c) = p[a].d[l];
              k.dv_dq(a, c) = vel[a].d[l];
              k.dw_dq(a, c) = s.w[a].d[l];
            } else {
              k.dv_dv(a, c) = vel[a].d[l];
              k.dw_dv(a, c) = s.w[a].d[l];
            }
          }
        }
      }
      values = true;
    }
  return out;
}

}  // namespace sprintsim::model
