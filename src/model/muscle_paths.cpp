#include "sprintsim/model/muscle_paths.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "rnea.hpp"
#include "sprintsim/core/error.hpp"

namespace sprintsim::model {

namespace {

using detail::Dual;
using detail::Vec3;
constexpr int kLanes = 8;

template <class T>
T eval_value(const Function& f, const T& x) {
  T f0, f1, f2;
  detail::eval_function(f, x, f0, f1, f2);
  return f0;
}

/// L for every muscle from one kinematic pass (eq. 50).
template <class T>
std::vector<T> lengths(const ModelSpec& spec, const detail::Pass<T>& pass, const std::vector<T>& q) {
  std::vector<T> out;
  out.reserve(spec.muscles.size());
  for (const auto& m : spec.muscles) {
    T L(0.0);
    bool have_prev = false;
    Vec3<T> prev;
    for (const auto& p : m.path) {
      if (p.type == PathPoint::Type::Conditional) {
        const double qc = detail::value_of(q[p.coordinate]);
        if (qc < p.range_min || qc > p.range_max) continue;  // inactive (eq. 51)
      }
      Vec3<T> loc;
      if (p.type == PathPoint::Type::Moving) {
        for (int k = 0; k < 3; ++k)
          loc[k] = p.coordinates[k] >= 0 ? eval_value(p.functions[k], q[p.coordinates[k]]) : T(p.functions[k].value(0.0));
      } else {
        loc = detail::to_vec<T>(p.location);
      }
      Vec3<T> x = loc;
      if (p.body != kGround) {
        const auto& b = pass.bodies[p.body];
        x = b.o + b.R * loc;
      }
      if (have_prev) {
        const Vec3<T> d = x - prev;
        using std::sqrt;
        L += sqrt(dot(d, d));
      }
      prev = x;
      have_prev = true;
    }
    out.push_back(L);
  }
  return out;
}

}  // namespace

PathGeometry calc_muscle_paths(const Multibody& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                               bool with_moment_arms) {
  const ModelSpec& spec = model.spec();
  const int n = model.nq();
  const auto nm = static_cast<Eigen::Index>(spec.muscles.size());
  if (q.size() != n) throw InputError("q has " + std::to_string(q.size()) + " entries, expected " + std::to_string(n));
  PathGeometry g;
  g.length.resize(nm);
  const std::vector<double> qs(q.data(), q.data() + n), z(n, 0.0);
  {
    const auto pass = detail::forward_pass<double>(spec, qs, z, z, false);
    const auto L = lengths<double>(spec, pass, qs);
    for (Eigen::Index i = 0; i < nm; ++i) g.length[i] = L[i];
  }
  if (!with_moment_arms) return g;
  g.moment_arms.resize(nm, n);
  using D = Dual<kLanes>;
  const std::vector<D> zd(n, D(0.0));
  for (int start = 0; start < n; start += kLanes) {
    const int count = std::min(kLanes, n - start);
    std::vector<D> qd(n);
    for (int i = 0; i < n; ++i) qd[i] = D(q[i]);
    for (int l = 0; l < count; ++l) qd[start + l].d[l] = 1.0;
    const auto pass = detail::forward_pass<D>(spec, qd, zd, zd, false);
    const auto L = lengths<D>(spec, pass, qd);
    for (Eigen::Index i = 0; i < nm; ++i)
      for (int l = 0; l < count; ++l) g.moment_arms(i, start + l) = -L[i].d[l];  // r = −∂L/∂q (eq. 52)
  }
  if (v.size() == n) g.speed = -(g.moment_arms * v);
  else g.speed = Eigen::VectorXd::Zero(nm);
  return g;
}

std::vector<int> find_spanned_coordinates(const ModelSpec& spec, int muscle) {
  const Muscle& m = spec.muscles.at(static_cast<size_t>(muscle));
  std::set<int> coords;
  auto chain = [&](int body) {
    std::vector<int> joints;
    while (body != kGround) {
      const int j = spec.bodies[body].joint;
      joints.push_back(j);
      body = spec.joints[j].parent;
    }
    return joints;
  };
  std::set<int> bodies;
  for (const auto& p : m.path) {
    bodies.insert(p.body);
    if (p.type == PathPoint::Type::Conditional) coords.insert(p.coordinate);
    if (p.type == PathPoint::Type::Moving)
      for (int c : p.coordinates)
        if (c >= 0) coords.insert(c);
  }
  // Joints between any two path bodies: those on one body's chain but not all.
  std::vector<std::vector<int>> chains;
  for (int b : bodies) chains.push_back(chain(b));
  std::set<int> all, common;
  for (size_t i = 0; i < chains.size(); ++i) {
    std::set<int> s(chains[i].begin(), chains[i].end());
    all.insert(s.begin(), s.end());
    if (i == 0) common = s;
    else {
      std::set<int> c;
      std::set_intersection(common.begin(), common.end(), s.begin(), s.end(), std::inserter(c, c.begin()));
      common = c;
    }
  }
  for (int j : all)
    if (!common.count(j))
      for (int c : spec.joints[j].coordinates) coords.insert(c);
  return {coords.begin(), coords.end()};
}

void check_muscle_parameters(const ModelSpec& spec) {
  for (const auto& m : spec.muscles) {
    auto need_positive = [&](const char* field, double v) {
      if (!(v > 0)) {
        std::ostringstream s;
        s << spec.file << ": muscle '" << m.name << "': " << field << " = " << v << ", expected a positive value";
        throw InputError(s.str());
      }
    };
    need_positive("max_isometric_force", m.max_isometric_force);
    need_positive("optimal_fiber_length", m.optimal_fiber_length);
    need_positive("tendon_slack_length", m.tendon_slack_length);
    if (!(m.pennation_angle >= 0 && m.pennation_angle < M_PI / 2)) {
      std::ostringstream s;
      s << spec.file << ": muscle '" << m.name << "': pennation_angle_at_optimal = " << m.pennation_angle
        << ", expected 0 <= angle < pi/2";
      throw InputError(s.str());
    }
  }
}

}  // namespace sprintsim::model
