// The template's timing, GRF and centre-of-mass path (docs/synthetic.md §1; docs/theory.md
// eqs. 120, 121): a half-sine vertical force whose impulse is body weight × step time, a
// braking/propulsive swing plus the net impulse of the phase's acceleration and the drag, and
// the path of the whole body's COM they give with gravity and drag.
#include <algorithm>
#include <cmath>

#include "sprintsim/core/interpolate.hpp"
#include "synth_internal.hpp"

namespace sprintsim::synth {

double frontal_area(double mass) {
  const double height = 1.79;
  return 0.2025 * std::pow(height, 0.725) * std::pow(mass, 0.425) * 0.266;
}

StepTiming make_step_timing(const SprintPhase& ph, const SynthOptions& o, double mass) {
  StepTiming T{};
  T.tc = ph.contact_time, T.tf = ph.flight_time, T.ts = T.tc + T.tf, T.stride = 2 * T.ts, T.v0 = ph.speed;
  const double area = frontal_area(mass);
  T.drag_per_mass = o.drag ? 0.5 * 1.2 * o.drag_coefficient * area * std::pow(T.v0 - o.wind, 2) / mass : 0.0;
  T.propulsion = (ph.acceleration + T.drag_per_mass) * T.ts * kPi / (2 * T.tc);  // eq. 120
  return T;
}

Eigen::Vector3d grf_per_mass(const SprintPhase& ph, const StepTiming& T, double tau) {
  if (tau < 0 || tau > T.tc) return Eigen::Vector3d::Zero();
  const double sv = std::sin(kPi * tau / T.tc);
  const double fy = kG * (T.ts / T.tc) * (kPi / 2) * sv;
  const double fx = -ph.braking_bw * kG * std::sin(2 * kPi * tau / T.tc) + T.propulsion * sv;
  const double fz = -0.06 * kG * sv;  // medial push of the right foot
  return {fx, fy, fz};
}

ComPath integrate_com_path(const SprintPhase& ph, const StepTiming& T, double duration) {
  // Ballistic flights, the stance integrated at 2000 Hz (trapezoid on the acceleration) from
  // touchdown speed v and vertical speed −g t_f/2 (a symmetric flight), forwards and backwards.
  ComPath path;
  const int ng = static_cast<int>(std::lround(duration * kGrfRate)) + 1;
  path.time = Eigen::VectorXd::LinSpaced(ng, 0.0, (ng - 1) / kGrfRate);
  Eigen::MatrixXd& pos = path.pos;
  pos.resize(ng, 3);
  Eigen::MatrixXd vel(ng, 3);
  const int itd = static_cast<int>(std::lround(kTouchdown * kGrfRate));
  path.touchdown = itd;
  pos.row(itd) << 0, 0, 0;
  vel.row(itd) << T.v0, -kG * T.tf / 2, 0;
  auto accel = [&](double t) {
    Eigen::Vector3d a = grf_per_mass(ph, T, t - kTouchdown);
    a.y() -= kG;
    a.x() -= T.drag_per_mass;
    return a;
  };
  const double h = 1.0 / kGrfRate;
  for (int i = itd; i + 1 < ng; ++i) {  // forward
    const Eigen::Vector3d a0 = accel(path.time[i]), a1 = accel(path.time[i + 1]);
    vel.row(i + 1) = vel.row(i) + 0.5 * h * (a0 + a1).transpose();
    pos.row(i + 1) = pos.row(i) + h * vel.row(i) + h * h / 6 * (2 * a0 + a1).transpose();
  }
  for (int i = itd; i > 0; --i) {  // backward
    const Eigen::Vector3d a0 = accel(path.time[i]), a1 = accel(path.time[i - 1]);
    vel.row(i - 1) = vel.row(i) - 0.5 * h * (a0 + a1).transpose();
    pos.row(i - 1) = pos.row(i) - h * vel.row(i) + h * h / 6 * (2 * a0 + a1).transpose();
  }
  return path;
}

double total_mass(const model::ModelSpec& spec) {
  double m = 0;
  for (const auto& b : spec.bodies) m += b.mass;
  return m;
}

Eigen::MatrixXd make_template_grf(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                                  const ComPath& path, const TemplateSeries& poses, bool has_toes,
                                  const std::vector<std::pair<double, Eigen::Vector3d>>& cop) {
  const auto& spec = mb.spec();
  const double m = total_mass(spec);
  const Eigen::Index ng = path.time.size();
  Eigen::MatrixXd grf = Eigen::MatrixXd::Zero(ng, 9);
  // Without toes the centre of pressure rolls along the floor from under the midfoot to under
  // the toes (where both are at touchdown).
  const int calcn = spec.find_body("calcn_r"), toes = spec.find_body("toes_r");
  Eigen::Vector3d cop0(kStartX + path.pos(path.touchdown, 0), 0, 0.1), cop1 = cop0;
  {
    Eigen::VectorXd q(poses.q.cols());
    for (Eigen::Index c = 0; c < q.size(); ++c) q[c] = interpolate_linear(poses.time, poses.q.col(c), kTouchdown);
    if (calcn >= 0) cop0 = cop1 = mb.calc_station_position(q, calcn, {0.12, 0.0, 0.005});
    if (toes >= 0) cop1 = mb.calc_station_position(q, toes, {0.03, 0.0, 0.0});
    else if (calcn >= 0) cop1 = mb.calc_station_position(q, calcn, {0.18, 0.0, 0.005});  // a foot without toes
  }
  // With toes, the centre of pressure is the contact model's on the template's poses (the
  // forefoot and toes spheres' force-weighted contact point), linear between stance samples.
  auto cop_at = [&](double t) -> Eigen::Vector3d {
    if (cop.front().first >= t) return cop.front().second;
    if (cop.back().first <= t) return cop.back().second;
    std::size_t j = 1;
    while (cop[j].first < t) ++j;
    const double u = (t - cop[j - 1].first) / (cop[j].first - cop[j - 1].first);
    return (1 - u) * cop[j - 1].second + u * cop[j].second;
  };
  for (Eigen::Index i = 0; i < ng; ++i) {
    const double tau = path.time[i] - kTouchdown;
    if (tau < 0 || tau > T.tc) continue;
    const Eigen::Vector3d f = m * grf_per_mass(ph, T, tau);
    const double u = tau / T.tc;
    const Eigen::Vector3d p = has_toes && !cop.empty() ? cop_at(path.time[i]) : Eigen::Vector3d((1 - u) * cop0 + u * cop1);
    grf.row(i) << f.x(), f.y(), f.z(), p.x(), 0.0, p.z(), 0, 0, 0;
  }
  return grf;
}

}  // namespace sprintsim::synth
