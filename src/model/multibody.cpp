#include "sprintsim/model/multibody.hpp"

#include <string>

#include "rnea.hpp"
#include "sprintsim/core/error.hpp"

namespace sprintsim::model {

using detail::BodyState;
using detail::Vec3;

namespace {
std::vector<double> to_std(const Eigen::VectorXd& x) { return std::vector<double>(x.data(), x.data() + x.size()); }
Eigen::Vector3d to_eigen(const Vec3<double>& v) { return {v.x, v.y, v.z}; }
Eigen::Matrix3d to_eigen(const detail::Mat3<double>& R) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = R.m[i][j];
  return r;
}
}  // namespace

Multibody::Multibody(ModelSpec spec) : spec_(std::move(spec)) {
  if (spec_.bodies.empty()) throw InputError(spec_.file + ": the model has no bodies");
  hessian_plan_ = make_hessian_plan(spec_);
}

void Multibody::check_sizes(const Eigen::VectorXd& q, const char* what) const {
  if (q.size() != nq())
    throw InputError(std::string(what) + " has " + std::to_string(q.size()) + " entries, expected " +
                     std::to_string(nq()) + " (one per coordinate)");
}

Eigen::VectorXd Multibody::default_q() const {
  Eigen::VectorXd q(nq());
  for (int i = 0; i < nq(); ++i) q[i] = spec_.coordinates[i].default_value;
  return q;
}

std::vector<Transform> Multibody::calc_body_poses(const Eigen::VectorXd& q) const {
  check_sizes(q, "q");
  const auto z = std::vector<double>(nq(), 0.0);
  const auto pass = detail::forward_pass<double>(spec_, to_std(q), z, z, false);
  std::vector<Transform> out;
  for (const auto& b : pass.bodies) out.push_back({to_eigen(b.R), to_eigen(b.o)});
  return out;
}

Eigen::Vector3d Multibody::calc_station_position(const Eigen::VectorXd& q, int body,
                                                 const Eigen::Vector3d& p_B) const {
  if (body == kGround) return p_B;
  return calc_body_poses(q)[body] * p_B;
}

Eigen::Vector3d Multibody::calc_station_velocity(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                 int body, const Eigen::Vector3d& p_B) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  if (body == kGround) return Eigen::Vector3d::Zero();
  const auto z = std::vector<double>(nq(), 0.0);
  const auto pass = detail::forward_pass<double>(spec_, to_std(q), to_std(v), z, true);
  const auto& s = pass.bodies[body];
  const Vec3<double> r = s.R * detail::to_vec<double>(p_B);
  return to_eigen(s.vo + detail::cross(s.w, r));
}

Eigen::Vector3d Multibody::calc_station_acceleration(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                                     const Eigen::VectorXd& a, int body,
                                                     const Eigen::Vector3d& p_B) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  check_sizes(a, "a");
  if (body == kGround) return Eigen::Vector3d::Zero();
  const auto pass = detail::forward_pass<double>(spec_, to_std(q), to_std(v), to_std(a), true);
  const auto& s = pass.bodies[body];
  const Vec3<double> r = s.R * detail::to_vec<double>(p_B);
  return to_eigen(s.ao + detail::cross(s.alpha, r) + detail::cross(s.w, detail::cross(s.w, r)));
}

namespace {
// Joints on the path from `body` to ground.
std::vector<int> path_joints(const ModelSpec& spec, int body) {
  std::vector<int> out;
  while (body != kGround) {
    const int j = spec.bodies[body].joint;
    out.push_back(j);
    body = spec.joints[j].parent;
  }
  return out;
}
}  // namespace

Eigen::MatrixXd Multibody::calc_station_jacobian(const Eigen::VectorXd& q, int body,
                                                 const Eigen::Vector3d& p_B) const {
  check_sizes(q, "q");
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, nq());
  if (body == kGround) return J;
  const auto z = std::vector<double>(nq(), 0.0);
  const auto pass = detail::forward_pass<double>(spec_, to_std(q), z, z, false);
  const auto& s = pass.bodies[body];
  const Vec3<double> x = s.o + s.R * detail::to_vec<double>(p_B);
  for (int j : path_joints(spec_, body))
    for (const auto& c : pass.columns[j]) J.col(c.coordinate) += to_eigen(c.vO + detail::cross(c.w, x));
  return J;
}

void Multibody::calc_stations(const Eigen::VectorXd& q, const std::vector<int>& bodies,
                              const std::vector<Eigen::Vector3d>& points, Eigen::Matrix3Xd& positions,
                              Eigen::MatrixXd* jacobian) const {
  check_sizes(q, "q");
  const auto z = std::vector<double>(nq(), 0.0);
  const auto pass = detail::forward_pass<double>(spec_, to_std(q), z, z, false);
  const Eigen::Index k = static_cast<Eigen::Index>(bodies.size());
  positions.resize(3, k);
  if (jacobian) jacobian->setZero(3 * k, nq());
  for (Eigen::Index i = 0; i < k; ++i) {
    const int b = bodies[i];
    if (b == kGround) {
      positions.col(i) = points[i];
      continue;
    }
    const auto& s = pass.bodies[b];
    const Vec3<double> x = s.o + s.R * detail::to_vec<double>(points[i]);
    positions.col(i) = to_eigen(x);
    if (!jacobian) continue;
    for (int j : path_joints(spec_, b))
      for (const auto& c : pass.columns[j])
        jacobian->block<3, 1>(3 * i, c.coordinate) += to_eigen(c.vO + detail::cross(c.w, x));
  }
}

Eigen::MatrixXd Multibody::calc_angular_jacobian(const Eigen::VectorXd& q, int body) const {
  check_sizes(q, "q");
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, nq());
  if (body == kGround) return J;
  const auto z = std::vector<double>(nq(), 0.0);
  const auto pass = detail::forward_pass<double>(spec_, to_std(q), z, z, false);
  for (int j : path_joints(spec_, body))
    for (const auto& c : pass.columns[j]) J.col(c.coordinate) += to_eigen(c.w);
  return J;
}

Eigen::Matrix3Xd Multibody::calc_marker_positions(const Eigen::VectorXd& q) const {
  const auto poses = calc_body_poses(q);
  Eigen::Matrix3Xd out(3, spec_.markers.size());
  for (size_t i = 0; i < spec_.markers.size(); ++i) {
    const auto& m = spec_.markers[i];
    out.col(i) = m.body == kGround ? m.location : poses[m.body] * m.location;
  }
  return out;
}

Eigen::Vector3d Multibody::calc_com(const Eigen::VectorXd& q) const {
  const auto poses = calc_body_poses(q);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0;
  for (size_t b = 0; b < spec_.bodies.size(); ++b) {
    c += spec_.bodies[b].mass * (poses[b] * spec_.bodies[b].com);
    m += spec_.bodies[b].mass;
  }
  return m > 0 ? Eigen::Vector3d(c / m) : c;
}

Eigen::Vector3d Multibody::calc_com(const Eigen::VectorXd& q, Eigen::MatrixXd& jacobian) const {
  std::vector<int> bodies;
  std::vector<Eigen::Vector3d> points;
  std::vector<double> mass;
  double m = 0;
  for (size_t b = 0; b < spec_.bodies.size(); ++b) {
    if (!(spec_.bodies[b].mass > 0)) continue;
    bodies.push_back(static_cast<int>(b));
    points.push_back(spec_.bodies[b].com);
    mass.push_back(spec_.bodies[b].mass);
    m += spec_.bodies[b].mass;
  }
  Eigen::Matrix3Xd p;
  Eigen::MatrixXd J;
  calc_stations(q, bodies, points, p, &J);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  jacobian.setZero(3, nq());
  for (size_t i = 0; i < bodies.size(); ++i) {
    const double f = m > 0 ? mass[i] / m : 0.0;
    c += f * p.col(static_cast<Eigen::Index>(i));
    jacobian += f * J.middleRows(3 * static_cast<Eigen::Index>(i), 3);
  }
  return c;
}

Eigen::Vector3d Multibody::calc_com_velocity(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
  check_sizes(q, "q");
  check_sizes(v, "v");
  const auto z = std::vector<double>(nq(), 0.0);
  const auto pass = detail::forward_pass<double>(spec_, to_std(q), to_std(v), z, true);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double m = 0;
  for (size_t b = 0; b < spec_.bodies.size(); ++b) {
    const auto& s = pass.bodies[b];
    const Vec3<double> r = s.R * detail::to_vec<double>(spec_.bodies[b].com);
    c += spec_.bodies[b].mass * to_eigen(s.vo + detail::cross(s.w, r));
    m += spec_.bodies[b].mass;
  }
  return m > 0 ? Eigen::Vector3d(c / m) : c;
}

}  // namespace sprintsim::model
