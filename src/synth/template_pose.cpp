// The template's keyframe poses (docs/synthetic.md §1, joint angles): periodic C¹ curves of the
// legs' joints over the stride, the arms swinging against the opposite hip, pelvis and trunk,
// and the stance hip sweep that keeps the stance foot in place.
#include <algorithm>
#include <cmath>
#include <iomanip>

#include "synth_internal.hpp"

namespace sprintsim::synth {

PeriodicCurve::PeriodicCurve(std::vector<std::pair<double, double>> keys) : k_(std::move(keys)) {
  std::sort(k_.begin(), k_.end());
}

double PeriodicCurve::operator()(double phase) const {
  const int n = static_cast<int>(k_.size());
  if (n == 1) return k_[0].second;
  double p = phase - std::floor(phase);
  int i = n - 1;
  for (int j = 0; j < n; ++j)
    if (k_[j].first <= p) i = j;
  auto key = [&](int j) {
    const int m = ((j % n) + n) % n;
    const double wrap = std::floor(static_cast<double>(j) / n);
    return std::make_pair(k_[m].first + wrap, k_[m].second);
  };
  if (p < k_[0].first) p += 1.0, i = n - 1;  // between the last key and the first of the next cycle
  const auto [t0, y0] = key(i - 1);
  const auto [t1, y1] = key(i);
  const auto [t2, y2] = key(i + 1);
  const auto [t3, y3] = key(i + 2);
  const double h = t2 - t1, s = (p - t1) / h;
  const double m1 = (y2 - y0) / (t2 - t0) * h, m2 = (y3 - y1) / (t3 - t1) * h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * y1 + (s3 - 2 * s2 + s) * m1 + (-2 * s3 + 3 * s2) * y2 + (s3 - s2) * m2;
}

LegTemplate leg_template(const SprintPhase& ph, double s, double sweep) {
  const double H = ph.hip_offset_deg, Hs = ph.swing_hip_offset_deg, Kt = ph.knee_touchdown_deg;
  const double mid = 15 + H, half = 25 * sweep;
  return LegTemplate{
      PeriodicCurve({{0, mid + half}, {s, mid - half}, {s + 0.07, mid - half - 6}, {0.45, 20 + Hs},
                     {0.62, 65 + Hs}, {0.75, 80 + Hs}, {0.88, 62 + Hs}}),
      PeriodicCurve({{0, 3}, {0.5 * s, 6}, {s, 2}, {0.5, -3}, {0.8, 0}}),
      PeriodicCurve({{0, -3}, {s, 5}, {0.6, 0}}),
      PeriodicCurve({{0, Kt}, {0.5 * s, Kt - 18}, {s, -22}, {s + 0.12, -75}, {0.55, -125}, {0.65, -125},
                     {0.78, -85}, {0.9, -40 + 0.5 * (Kt + 25)}}),
      PeriodicCurve({{0, -12}, {0.35 * s, 5}, {0.75 * s, -2}, {s, -25}, {s + 0.08, -25}, {0.5, -5}, {0.75, 2},
                     {0.92, -6}}),
      PeriodicCurve({{0, 5}, {0.5 * s, 0}, {s, 8}, {0.6, 5}}),
      PeriodicCurve({{0, 0}, {0.5 * s, 8}, {0.9 * s, 25}, {s + 0.05, 10}, {s + 0.15, 0}, {0.9, 0}}),
  };
}

namespace {

void set(const model::ModelSpec& spec, Eigen::VectorXd& q, const std::string& name, double value) {
  const int i = spec.find_coordinate(name);
  if (i >= 0) q[i] = value;
}

}  // namespace

Eigen::VectorXd template_pose(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                              const LegTemplate& right, const LegTemplate& left, double t) {
  const auto& spec = mb.spec();
  Eigen::VectorXd q = mb.default_q();
  const double pr = (t - kTouchdown) / T.stride, pl = pr + 0.5;
  const double c = std::cos(2 * kPi * pr);
  for (const char* n : {"pelvis_tx", "pelvis_ty", "pelvis_tz"}) set(spec, q, n, 0.0);
  auto leg = [&](const LegTemplate& L, double p, const std::string& s) {
    set(spec, q, "hip_flexion_" + s, L.hip_flexion(p) * kDeg);
    set(spec, q, "hip_adduction_" + s, L.hip_adduction(p) * kDeg);
    set(spec, q, "hip_rotation_" + s, L.hip_rotation(p) * kDeg);
    set(spec, q, "knee_angle_" + s, L.knee(p) * kDeg);
    set(spec, q, "ankle_angle_" + s, L.ankle(p) * kDeg);
    set(spec, q, "subtalar_angle_" + s, L.subtalar(p) * kDeg);
    set(spec, q, "mtp_angle_" + s, L.mtp(p) * kDeg);
  };
  leg(right, pr, "r");
  leg(left, pl, "l");
  set(spec, q, "pelvis_tilt", (-(10 + 0.4 * ph.trunk_lean_deg) + 3 * std::sin(2 * kPi * pr)) * kDeg);
  set(spec, q, "pelvis_list", 3 * std::sin(2 * kPi * pr) * kDeg);
  set(spec, q, "pelvis_rotation", 6 * c * kDeg);
  // Every coordinate moves: the tracking problem takes a coordinate the data hold constant for
  // one locked in IK and leaves it untracked and free (docs/theory.md eq. 108), which a truth
  // solve would use. The trunk flexes in each stance, twice per stride.
  set(spec, q, "lumbar_extension", (-0.6 * ph.trunk_lean_deg - 2 * std::cos(4 * kPi * pr)) * kDeg);
  set(spec, q, "lumbar_bending", -2 * std::sin(2 * kPi * pr) * kDeg);
  set(spec, q, "lumbar_rotation", -4 * c * kDeg);
  for (const std::string s : {"r", "l"}) {
    const auto& opposite = s == "r" ? left : right;
    const double p = s == "r" ? pl : pr;
    set(spec, q, "arm_flex_" + s, (opposite.hip_flexion(p) - 40) * kDeg);
    const double sa = std::sin(2 * kPi * p), ca = std::cos(2 * kPi * p);
    set(spec, q, "arm_add_" + s, (-8 - 4 * sa) * kDeg);
    set(spec, q, "arm_rot_" + s, 5 * ca * kDeg);
    set(spec, q, "elbow_flex_" + s, (85 + 20 * sa) * kDeg);
    set(spec, q, "pro_sup_" + s, (60 + 5 * ca) * kDeg);
    set(spec, q, "wrist_flex_" + s, 5 * sa * kDeg);
    set(spec, q, "wrist_dev_" + s, 3 * ca * kDeg);
  }
  return q;
}

double sphere_bottom(const model::Multibody& mb, const Eigen::VectorXd& q, const contact::FootLayout& L,
                     Eigen::Vector3d* lowest) {
  double y = 1e30;
  for (const auto& s : L.spheres) {
    const int b = mb.spec().find_body(s.body);
    if (b < 0) continue;
    const Eigen::Vector3d p = mb.calc_station_position(q, b, s.location);
    if (p.y() - L.params.radius < y) {
      y = p.y() - L.params.radius;
      if (lowest) *lowest = p;
    }
  }
  return y;
}

double find_stance_sweep(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                         const contact::FootLayout& layout, std::ostream* log) {
  const double s = T.tc / T.stride;
  // Relative to the pelvis, the foot's lowest sphere at take-off lies v t_c behind the lowest at
  // touchdown (docs/synthetic.md §1).
  auto slip = [&](double k) {
    const LegTemplate R = leg_template(ph, s, k), L = leg_template(ph, s, 1.0);
    Eigen::Vector3d a, b;
    sphere_bottom(mb, template_pose(mb, ph, T, R, L, kTouchdown), layout, &a);
    sphere_bottom(mb, template_pose(mb, ph, T, R, L, kTouchdown + T.tc), layout, &b);
    return (b.x() - a.x()) + T.v0 * T.tc;  // > 0: the foot moves forward over the ground
  };
  double lo = 0.3, hi = 3.0;
  for (int it = 0; it < 40; ++it) {
    const double m = 0.5 * (lo + hi);
    (slip(m) > 0 ? lo : hi) = m;
  }
  const double sweep = 0.5 * (lo + hi);
  if (log) *log << "  template: stance hip sweep " << std::fixed << std::setprecision(1) << 50 * sweep << " deg\n";
  return sweep;
}

}  // namespace sprintsim::synth
