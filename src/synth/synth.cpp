#include "sprintsim/synth/synth.hpp"

#include <tinyxml2.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <algorithm>
#include <map>
#include <random>
#include <sstream>

#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/contact/smooth_contact.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/interpolate.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/model.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/analysis/solution_file.hpp"
#include "sprintsim/analysis/solver_diagnostics.hpp"
#include "sprintsim/study/study.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/trial/emg.hpp"
#include "sprintsim/trial/filter.hpp"
#include "sprintsim/trial/storage.hpp"

namespace fs = std::filesystem;

namespace sprintsim::synth {
using preprocess::make_trial;
using preprocess::Trial;
using preprocess::TrialOptions;
using study::RunOptions;
using study::RunResult;
using analysis::SolutionSeries;
using study::StudyMode;
using study::read_study;
using analysis::read_solution_csv;
using study::run_study;
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;
constexpr double kDeg = kPi / 180.0;
constexpr double kGrfRate = 2000.0, kMocapRate = 250.0, kTemplateRate = 500.0;
// Rounds of the template's tilt offset and the fraction of each round's correction applied
// (eq. 121a; full steps overshoot at the kinks of touchdown and take-off. Max-velocity seed 1:
// the pelvis-tilt residual over the truth window less the kinks 571 -> 78 N m RMS in 8 rounds).
constexpr int kTiltRounds = 8;
constexpr double kTiltRelax = 0.6;
constexpr double kTouchdown = 0.3;  ///< [s] file time of the right touchdown

std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(10) << v;
  return o.str();
}

/// A periodic C¹ curve through keyframes (phase in [0, 1), value), Catmull–Rom.
class PeriodicCurve {
public:
  PeriodicCurve(std::vector<std::pair<double, double>> keys) : k_(std::move(keys)) {
    std::sort(k_.begin(), k_.end());
  }
  double operator()(double phase) const {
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

private:
  std::vector<std::pair<double, double>> k_;
};

/// Joint-angle templates of one leg over the stride (phase 0 = touchdown), degrees.
struct LegTemplate {
  PeriodicCurve hip_flexion, hip_adduction, hip_rotation, knee, ankle, subtalar, mtp;
};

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

/// The template's stride timing and GRF (per unit mass) for one phase.
struct StepTiming {
  double tc, tf, ts, stride;  ///< contact, flight, step, stride [s]
  double v0;                  ///< horizontal speed at touchdown [m/s]
  double drag_per_mass;       ///< [m/s²] at v0 (template only)
  double propulsion;          ///< amplitude N/m of the net-impulse half sine [m/s²]
};

/// Template GRF per unit body mass at time tau after touchdown (zero outside stance).
Eigen::Vector3d grf_per_mass(const SprintPhase& ph, const StepTiming& T, double tau) {
  if (tau < 0 || tau > T.tc) return Eigen::Vector3d::Zero();
  const double sv = std::sin(kPi * tau / T.tc);
  const double fy = kG * (T.ts / T.tc) * (kPi / 2) * sv;
  const double fx = -ph.braking_bw * kG * std::sin(2 * kPi * tau / T.tc) + T.propulsion * sv;
  const double fz = -0.06 * kG * sv;  // medial push of the right foot
  return {fx, fy, fz};
}

struct TemplateSeries {
  Eigen::VectorXd time;            ///< template samples [s]
  Eigen::MatrixXd q;               ///< rows = time, model coordinate order [rad, m]
  Eigen::VectorXd grf_time;        ///< 2000 Hz
  Eigen::MatrixXd grf;             ///< fx fy fz px py pz tx ty tz (right foot)
};

double sphere_bottom(const model::Multibody& mb, const Eigen::VectorXd& q, const contact::FootLayout& L,
                     Eigen::Vector3d* lowest = nullptr) {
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

void set(const model::ModelSpec& spec, Eigen::VectorXd& q, const std::string& name, double value) {
  const int i = spec.find_coordinate(name);
  if (i >= 0) q[i] = value;
}

/// q of the template at time t (pelvis translations left at zero).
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
  // Every coordinate moves (the tracking problem takes a coordinate the data hold constant for
  // one locked in IK and leaves it untracked and free; a free trunk let the truth swing it by 1 rad).
  // The trunk flexes in each stance, twice per stride.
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

TemplateSeries make_template(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                             const contact::FootLayout& layout, double duration, double mtp_stiffness, std::ostream* log) {
  const auto& spec = mb.spec();
  // A foot with toes stands on its forefoot (the rearfoot's spheres under the metatarsal heads),
  // the toes' spheres carrying what the MTP spring holds them down with (eq. 122a); a foot
  // without toes on any of its spheres.
  const int toes_body = spec.find_body("toes_r"), imtp = spec.find_coordinate("mtp_angle_r");
  auto on_toes = [&](const contact::ContactSphereSpec& sp) { return imtp >= 0 && toes_body >= 0 && spec.find_body(sp.body) == toes_body; };
  const bool has_toes = std::any_of(layout.spheres.begin(), layout.spheres.end(), on_toes) &&
                    !std::all_of(layout.spheres.begin(), layout.spheres.end(), on_toes);
  auto holdable = [&](const contact::ContactSphereSpec& sp) { return !(has_toes && on_toes(sp)); };
  // With toes the foot pivots about the ball (below) and rolls over onto no sphere.
  auto rolls_onto = [&](const contact::ContactSphereSpec&) { return !has_toes; };
  const double s = T.tc / T.stride;
  // The stance hip sweep that keeps the stance foot's lowest point in place (bisection).
  double sweep = 1.0;
  {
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
    sweep = 0.5 * (lo + hi);
    if (log) *log << "  template: stance hip sweep " << std::fixed << std::setprecision(1) << 50 * sweep << " deg\n";
  }
  const LegTemplate R = leg_template(ph, s, sweep), L = leg_template(ph, s, 1.0);
  TemplateSeries out;
  // Pelvis path from the template GRF: ballistic flights, stance integrated at 2000 Hz.
  const int ng = static_cast<int>(std::lround(duration * kGrfRate)) + 1;
  out.grf_time = Eigen::VectorXd::LinSpaced(ng, 0.0, (ng - 1) / kGrfRate);
  Eigen::MatrixXd pos(ng, 3), vel(ng, 3);
  const int itd = static_cast<int>(std::lround(kTouchdown * kGrfRate));
  pos.row(itd) << 0, 0, 0;
  vel.row(itd) << T.v0, -kG * T.tf / 2, 0;
  auto accel = [&](double t) {
    Eigen::Vector3d a = grf_per_mass(ph, T, t - kTouchdown);
    a.y() -= kG;
    a.x() -= T.drag_per_mass;
    return a;
  };
  const double h = 1.0 / kGrfRate;
  for (int i = itd; i + 1 < ng; ++i) {  // forward (trapezoid on the acceleration)
    const Eigen::Vector3d a0 = accel(out.grf_time[i]), a1 = accel(out.grf_time[i + 1]);
    vel.row(i + 1) = vel.row(i) + 0.5 * h * (a0 + a1).transpose();
    pos.row(i + 1) = pos.row(i) + h * vel.row(i) + h * h / 6 * (2 * a0 + a1).transpose();
  }
  for (int i = itd; i > 0; --i) {  // backward
    const Eigen::Vector3d a0 = accel(out.grf_time[i]), a1 = accel(out.grf_time[i - 1]);
    vel.row(i - 1) = vel.row(i) - 0.5 * h * (a0 + a1).transpose();
    pos.row(i - 1) = pos.row(i) - h * vel.row(i) + h * h / 6 * (2 * a0 + a1).transpose();
  }
  // The template's angular momentum balance (docs/theory.md eq. 121a): the keyframe limbs do not
  // conserve the body's angular momentum in flight, nor change it as the GRF's moment does in
  // stance. An offset of the pelvis tilt, which turns the whole body, makes up for it in the
  // sagittal plane; it is found in rounds, each building the template with the offset so far.
  const int per = static_cast<int>(std::lround(kGrfRate / kTemplateRate));
  const int nt = (ng - 1) / per + 1;  // template samples on every per-th GRF sample
  Eigen::VectorXd sample_time(nt);
  for (int k = 0; k < nt; ++k) sample_time[k] = out.grf_time[k * per];
  const double hs = sample_time[1] - sample_time[0];
  const int itilt = spec.find_coordinate("pelvis_tilt");
  Eigen::VectorXd tilt = Eigen::VectorXd::Zero(nt);
  auto pose_at = [&](double t) {
    Eigen::VectorXd q = template_pose(mb, ph, T, R, L, t);
    if (itilt >= 0) q[itilt] += interpolate_linear(sample_time, tilt, t);
    return q;
  };
  const int rounds = itilt >= 0 ? kTiltRounds : 0;
  double best_rms = 1e300;
  Eigen::VectorXd best_tilt = tilt;
  bool settled = false;
  int best_rounds = 0;
  for (int round = 0;; ++round) {
    // Height: the stance foot's lowest sphere 2 mm into the floor at touchdown.
    Eigen::VectorXd q_td = pose_at(kTouchdown);
    Eigen::Vector3d low;
    const double y0 = -sphere_bottom(mb, q_td, layout, &low) - 0.002;
    const double x0 = 2.0;
    struct Anchor {
      int body = -1;
      Eigen::Vector3d point;
    };
    Anchor first;  // the lowest sphere at touchdown
    auto height = [&](const Eigen::VectorXd& q, const Anchor& a) { return mb.calc_station_position(q, a.body, a.point).y(); };
    for (const auto& sp : layout.spheres) {
      const Anchor c{spec.find_body(sp.body), sp.location};
      if (holdable(sp) && (first.body < 0 || height(q_td, c) < height(q_td, first))) first = c;
    }
    if (has_toes && first.body >= 0) {
      // The ball of the foot: the rearfoot's point under the MTP joint, at the height and
      // mid-line of its forefoot spheres (those within 2 cm of the foremost). The foot pivots
      // about it; held on a forefoot sphere 6 cm behind the joint, the leg could not reach the
      // floor late in the stance (the knee at its limit, measured 2026-12-17).
      const auto P = mb.calc_body_poses(mb.default_q());
      const auto b = static_cast<std::size_t>(first.body);
      const Eigen::Vector3d joint = P[b].inverse() * P[static_cast<std::size_t>(toes_body)].p;
      double x_max = -1e30;
      for (const auto& sp : layout.spheres)
        if (spec.find_body(sp.body) == first.body) x_max = std::max(x_max, sp.location.x());
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& sp : layout.spheres)
        if (spec.find_body(sp.body) == first.body && sp.location.x() >= x_max - 0.02) mean += sp.location, ++n;
      mean /= n;
      first.point = Eigen::Vector3d(joint.x(), mean.y(), mean.z());
    }
    const Eigen::Vector3d com_td = mb.calc_com(q_td);  // pelvis at the origin
    const int ix = spec.find_coordinate("pelvis_tx"), iy = spec.find_coordinate("pelvis_ty"),
              iz = spec.find_coordinate("pelvis_tz");
    double m = 0;
    for (const auto& b : spec.bodies) m += b.mass;
    out.time.resize(nt);
    out.q.resize(nt, mb.nq());
    const int hip = spec.find_coordinate("hip_flexion_r"), knee = spec.find_coordinate("knee_angle_r"),
              ankle = spec.find_coordinate("ankle_angle_r");
    const std::vector<int> dofs = ankle >= 0 ? std::vector<int>{hip, knee, ankle} : std::vector<int>{hip, knee};
    const double lo[3] = {-45 * kDeg, -110 * kDeg, -50 * kDeg}, hi[3] = {90 * kDeg, -3 * kDeg, 30 * kDeg};
    // Hip flexion, knee and ankle angle of the stance leg put an anchor at (tx, ty): Gauss–Newton
    // with minimum-norm steps (two equations, three unknowns), so that the ankle takes over where
    // the knee reaches extension late in the stance.
    auto place = [&](Eigen::VectorXd& q, const Anchor& a, double tx, double ty) {
      for (int it = 0; it < 60; ++it) {
        const Eigen::Vector3d p = mb.calc_station_position(q, a.body, a.point);
        const Eigen::Vector2d r(p.x() - tx, p.y() - ty);
        if (r.norm() < 1e-7) break;
        Eigen::MatrixXd J(2, dofs.size());
        for (std::size_t j = 0; j < dofs.size(); ++j) {
          Eigen::VectorXd qp = q;
          qp[dofs[j]] += 1e-6;
          const Eigen::Vector3d pp = mb.calc_station_position(qp, a.body, a.point);
          J.col(static_cast<Eigen::Index>(j)) = Eigen::Vector2d(pp.x() - p.x(), pp.y() - p.y()) / 1e-6;
          // A coordinate at its limit takes no further part in the step.
          if (q[dofs[j]] <= lo[j] + 1e-9 || q[dofs[j]] >= hi[j] - 1e-9) J.col(static_cast<Eigen::Index>(j)).setZero();
        }
        // Damped (1e-4): where the leg cannot reach, the steps stay small (with 1e-10 the poses of
        // the acceleration templates jumped between the limits from sample to sample).
        const Eigen::Matrix2d JJt = J * J.transpose() + 1e-4 * Eigen::Matrix2d::Identity();
        const Eigen::VectorXd d = J.transpose() * JJt.ldlt().solve(-r);
        for (std::size_t j = 0; j < dofs.size(); ++j)
          q[dofs[j]] = std::clamp(q[dofs[j]] + std::clamp(d[static_cast<Eigen::Index>(j)], -0.2, 0.2), lo[j], hi[j]);
      }
    };
    // The force the spheres of pose qq exert, moving as they do from the previous sample's pose
    // qprev (backward differences over one template sample: the centres' velocities, the bodies'
    // angular velocities from R·R_prevᵀ). The contact model's dissipation raises the force while
    // the spheres sink in and lowers it while they rise: on poses that carry the template's force
    // at rest the truth's contact model gave up to 3.2 kN where the template has 2.4, and 0.6 kN
    // late in the stance where it has 1.7 (seed 1, measured 2026-12-17).
    struct SphereForce {
      Eigen::Vector3d force, point;
    };
    auto contact_force = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& qprev, std::vector<double>* each = nullptr,
                             std::vector<SphereForce>* forces = nullptr) {
      const auto P1 = mb.calc_body_poses(qq), P0 = mb.calc_body_poses(qprev);
      Eigen::Vector3d f = Eigen::Vector3d::Zero();
      if (each) each->clear();
      if (forces) forces->clear();
      for (const auto& sp : layout.spheres) {
        const auto body = static_cast<std::size_t>(spec.find_body(sp.body));
        const Eigen::Vector3d p1 = P1[body] * sp.location, p0 = P0[body] * sp.location;
        const Eigen::Matrix3d D = P1[body].R * P0[body].R.transpose(), W = (D - D.transpose()) / (2 * hs);
        const auto c = contact::calc_smooth_contact_value(p1, (p1 - p0) / hs, Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)),
                                                          layout.stiffness.value, layout.dissipation.value, layout.params);
        f += c.force;
        if (each) each->push_back(c.force.y());
        if (forces) forces->push_back({c.force, c.point});
      }
      return f;
    };
    // The toes' contact moment on the MTP less the truth's MTP spring's (eq. 122a): the
    // generalized force of the toe spheres' contact on the MTP coordinate (the work of each force
    // at its contact point, a point of the toes, per unit MTP angle) minus k θ.
    auto toe_balance = [&](const Eigen::VectorXd& qq, const Eigen::VectorXd& qprev) {
      std::vector<SphereForce> F;
      contact_force(qq, qprev, nullptr, &F);
      Eigen::VectorXd qe = qq;
      qe[imtp] += 1e-6;
      const auto P1 = mb.calc_body_poses(qq), P2 = mb.calc_body_poses(qe);
      double tau = 0;
      for (std::size_t j = 0; j < layout.spheres.size(); ++j) {
        if (!on_toes(layout.spheres[j])) continue;
        const auto b = static_cast<std::size_t>(toes_body);
        const Eigen::Vector3d local = P1[b].inverse() * F[j].point;
        tau += F[j].force.dot((P2[b] * local - P1[b] * local) / 1e-6);
      }
      return tau - mtp_stiffness * qq[imtp];
    };
    double carried = 0;  // the mean over the stance of the force the poses exert / the template's
    int stance_samples = 0;
    Anchor held = first;
    double held_x = 0;
    // The stance leg's joint corrections (hip, knee, ankle, and with toes the MTP) at the last
    // stance sample they were solved at, and their rate there: after it they fade out as a cubic
    // Hermite from that value and rate to zero over half a flight (C¹: the joints keep their
    // speed as the foot leaves the ground; holding the value made their acceleration jump).
    std::vector<int> fade_dofs = dofs;
    if (has_toes) fade_dofs.push_back(imtp);
    std::vector<double> corr(fade_dofs.size(), 0.0), corr_rate(fade_dofs.size(), 0.0);
    double t_corr = kTouchdown;
    const double t_fade = 0.5 * T.tf;
    auto apply_fade = [&](Eigen::VectorXd& qq, double t) {
      const double u = (t - t_corr) / t_fade;
      if (u < 0 || u >= 1) return;
      const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
      for (std::size_t j = 0; j < fade_dofs.size(); ++j) qq[fade_dofs[j]] += h00 * corr[j] + h10 * t_fade * corr_rate[j];
    };
    bool released = false;        // the leg could not reach the held point any more
    double released_at = T.tc;
    std::vector<std::pair<double, Eigen::Vector3d>> cop;  // the contact model's centre of pressure per stance sample
    double last_ty = layout.params.radius - 0.002;
    // In stance the foot rolls over: the sphere that touched down first keeps its place on the
    // floor (less the slip its friction needs) until a sphere further forward has come below it;
    // from then on that one keeps its place (the heel rises about the forefoot, then the toes).
    // The held sphere sits where the contact model's force on the pose is the template's GRF,
    // while the pelvis follows the path the template GRF gives it (the GRF moves the centre of
    // mass; the pelvis follows it less the limbs' shift of the COM). After take-off the correction
    // of the held sphere's place fades out over half a flight.
    for (int k = 0; k < nt; ++k) {
      const int i = k * per;
      out.time[k] = out.grf_time[i];
      Eigen::VectorXd q = pose_at(out.time[k]);
      const Eigen::Vector3d shift = mb.calc_com(q) - com_td;
      if (ix >= 0) q[ix] = x0 + pos(i, 0) - shift.x();
      if (iy >= 0) q[iy] = y0 + pos(i, 1) - shift.y();
      if (iz >= 0) q[iz] = pos(i, 2) - shift.z();
      // Where the whole body's centre of mass must be: on the path the template GRF gives it.
      const Eigen::Vector3d com_target = mb.calc_com(q);
      // The pelvis moved so that the COM of q is back on that path (the stance-leg correction
      // below moves the leg, and with it the COM, by up to centimetres; without this the
      // template's COM accelerations missed its GRF by up to 2 kN, measured 2026-12-17).
      auto follow_com = [&](Eigen::VectorXd& qq) {
        const Eigen::Vector3d d = com_target - mb.calc_com(qq);
        if (ix >= 0) qq[ix] += d.x();
        if (iy >= 0) qq[iy] += d.y();
        if (iz >= 0) qq[iz] += d.z();
        return d.norm();
      };
      const double tau = out.time[k] - kTouchdown;
      if (hip >= 0 && knee >= 0) {
        if (tau <= 0) {
          held_x = mb.calc_station_position(q, first.body, first.point).x();
        } else if (tau < T.tc) {
          // Where, after mid-stance, the leg cannot reach the held point any more (the last
          // milliseconds of the stance, the knee and ankle at their limits), the foot lets go:
          // the joint corrections fade out from there (apply_fade); the template's force there is
          // not the contact model's (the log says for how long).
          const Eigen::VectorXd q_raw = q;
          auto misses = [&](const Eigen::VectorXd& qq) {
            const Eigen::Vector3d p_held = mb.calc_station_position(qq, held.body, held.point);
            return std::hypot(p_held.x() - held_x, p_held.y() - last_ty) > 1e-3;
          };
          auto let_go = [&]() {
            if (!released) released_at = tau;
            released = true;
            q = q_raw;
            apply_fade(q, out.time[k]);
            follow_com(q);
          };
          if (!released) {
            Eigen::VectorXd qt = q;
            place(qt, held, held_x, last_ty);
            if (tau > 0.5 * T.tc && misses(qt)) let_go();
          } else {
            let_go();
          }
          if (!released) {
            // Roll over onto a sphere further forward that has come 0.5 mm below the held one.
            place(q, held, held_x, last_ty);
            for (const auto& sp : layout.spheres) {
              if (!rolls_onto(sp)) continue;
              const Anchor c{spec.find_body(sp.body), sp.location};
              const Eigen::Vector3d pc = mb.calc_station_position(q, c.body, c.point), pheld = mb.calc_station_position(q, held.body, held.point);
              if (pc.x() > pheld.x() + 0.005 && pc.y() < pheld.y() - 0.0005) held = c, held_x = pc.x();
            }
            // The held sphere at height ty, the pelvis keeping the COM on its path.
            auto pin = [&](Eigen::VectorXd& qq, double ty) {
              place(qq, held, held_x, ty);
              for (int it = 0; it < 20 && follow_com(qq) > 1e-7; ++it) place(qq, held, held_x, ty);
            };
            const Eigen::Vector3d f_target = m * grf_per_mass(ph, T, tau);
            const Eigen::VectorXd qprev = out.q.row(k - 1).transpose();
            const Eigen::VectorXd q_free = q;
            // The held sphere's depth where the contact model's vertical force, moving from the pose
            // before, is the template's (bisection); then its horizontal place where the friction is
            // the template's horizontal force (the foot slips by millimetres: the friction law is
            // zero without slip); twice, the depth changing the friction; the depth once more.
            // The MTP angle where the toes' contact moment is the spring's (eq. 122a; bisection,
            // dorsiflexing lifts the toes off the floor): the toes carry what the spring holds them
            // down with, and the truth's MTP needs no reserve for it. Where the toes do not reach
            // the floor at the lowest angle tried, the template's angle stays.
            auto balance = [&](Eigen::VectorXd& qd) {
              if (!has_toes) return;
              const double q0 = qd[imtp];
              const auto& range = spec.coordinates[static_cast<std::size_t>(imtp)];
              double lo_m = std::max(range.range_min, q0 - 0.5), hi_m = std::min(range.range_max, q0 + 0.8);
              qd[imtp] = lo_m;
              if (toe_balance(qd, qprev) <= 0) {
                qd[imtp] = q0;
                return;
              }
              for (int it = 0; it < 24; ++it) {
                qd[imtp] = 0.5 * (lo_m + hi_m);
                (toe_balance(qd, qprev) > 0 ? lo_m : hi_m) = qd[imtp];
              }
              qd[imtp] = 0.5 * (lo_m + hi_m);
            };
            // The pose with the held point at height ty (the COM on its path) and the toes balanced.
            auto posed = [&](double ty) {
              Eigen::VectorXd qd = q_free;
              pin(qd, ty);
              if (has_toes) balance(qd), pin(qd, ty);  // the toes' mass moves the COM a little
              return qd;
            };
            auto depth = [&]() {
              double lo_d = -0.03, hi_d = 0.05;  // negative: the held sphere above -2 mm, another one carrying
              for (int it = 0; it < 30; ++it) {
                const double d = 0.5 * (lo_d + hi_d);
                (contact_force(posed(-0.002 - d + layout.params.radius), qprev).y() < f_target.y() ? lo_d : hi_d) = d;
              }
              return -0.002 - 0.5 * (lo_d + hi_d) + layout.params.radius;
            };
            auto solve = [&]() {
              const double x_prev = held_x;
              // Depth and slip in turn until the horizontal force is within 1 % + 1 N after the
              // depth's step (the two are coupled: with two rounds the friction missed the
              // template's by up to 50 % late in the stance).
              for (int pass = 0; pass < 10; ++pass) {
                last_ty = depth();
                const double fx = contact_force(posed(last_ty), qprev).x();
                if (std::abs(fx - f_target.x()) <= 0.01 * std::abs(f_target.x()) + 1.0) break;
                // A slip of up to 1.5 m/s of a held sphere; 3 m/s of the ball, which is no sphere:
                // the spheres about it slip as the foot turns (ω r at their contact points).
                const double range = has_toes ? 0.006 : 0.003;
                double lo_x = x_prev - range, hi_x = x_prev + range;
                for (int it = 0; it < 16; ++it) {
                  held_x = 0.5 * (lo_x + hi_x);
                  (contact_force(posed(last_ty), qprev).x() > f_target.x() ? lo_x : hi_x) = held_x;  // forward: friction backward
                }
                held_x = 0.5 * (lo_x + hi_x);
              }
              q = posed(last_ty);
            };
            solve();
            // Where the pose still carries more than the force with the held sphere lifted (another
            // sphere coming down fast, e.g. a heel slapping down after a forefoot strike), the foot is
            // held instead on the sphere more than 5 mm forward of the held one that carries the most
            // (forward only: switching back and forth made the foot rock from sample to sample).
            std::vector<double> each;
            if (contact_force(q, qprev, &each).y() > 1.01 * f_target.y() + 1.0) {
              const double x_held = mb.calc_station_position(q, held.body, held.point).x();
              int top = -1;
              for (std::size_t j = 0; j < each.size(); ++j) {
                const Eigen::Vector3d pc = mb.calc_station_position(q, spec.find_body(layout.spheres[j].body), layout.spheres[j].location);
                if (rolls_onto(layout.spheres[j]) && pc.x() > x_held + 0.005 && (top < 0 || each[j] > each[static_cast<std::size_t>(top)]))
                  top = static_cast<int>(j);
              }
              if (top >= 0) {
                const auto& sp = layout.spheres[static_cast<std::size_t>(top)];
                held = Anchor{spec.find_body(sp.body), sp.location};
                held_x = mb.calc_station_position(q, held.body, held.point).x();
                solve();
              }
            }
            // A joint that would turn by more than 6° in one sample (3000°/s: at the very end of the
            // stance the depth that gives the template's small force on fast-rising spheres asks
            // for it) lets go too.
            bool jumps = false;
            for (int c : dofs) jumps = jumps || std::abs(q[c] - qprev[c]) > 6 * kDeg;
            if (has_toes) jumps = jumps || std::abs(q[imtp] - qprev[imtp]) > 6 * kDeg;
            if (tau > 0.5 * T.tc && (misses(q) || jumps)) let_go();
            if (!released) {
              std::vector<SphereForce> F;
              const Eigen::Vector3d f_model = contact_force(q, qprev, nullptr, &F);
              carried += f_model.y() / f_target.y(), ++stance_samples;
              if (f_model.y() > 1.0) {
                Eigen::Vector3d c = Eigen::Vector3d::Zero();
                for (const auto& sf : F) c += sf.force.y() * sf.point;
                cop.emplace_back(out.time[k], c / f_model.y());
              }
              const Eigen::VectorXd qf = pose_at(out.time[k]);  // the correction at the last stance sample
              for (std::size_t j = 0; j < fade_dofs.size(); ++j) {
                const double c = q[fade_dofs[j]] - qf[fade_dofs[j]];
                corr_rate[j] = (c - corr[j]) / hs, corr[j] = c;
              }
              t_corr = out.time[k];
            }
          }
        } else if (out.time[k] < t_corr + t_fade) {
          // The joint angles' correction fades out (fading the foot's position instead made the
          // leg jump between its limits where the correction was large), and the pelvis puts the
          // COM back on its path.
          apply_fade(q, out.time[k]);
          follow_com(q);
        }
      }
      out.q.row(k) = q.transpose();
    }
    // GRF: template forces, centre of pressure rolling along the floor from under the midfoot to
    // under the toes (where both are at touchdown).
    out.grf = Eigen::MatrixXd::Zero(ng, 9);
    const int calcn = spec.find_body("calcn_r"), toes = spec.find_body("toes_r");
    Eigen::Vector3d cop0(x0 + pos(itd, 0), 0, 0.1), cop1 = cop0;
    {
      Eigen::VectorXd q(out.q.cols());
      for (Eigen::Index c = 0; c < q.size(); ++c) q[c] = interpolate_linear(out.time, out.q.col(c), kTouchdown);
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
    for (int i = 0; i < ng; ++i) {
      const double tau = out.grf_time[i] - kTouchdown;
      if (tau < 0 || tau > T.tc) continue;
      const Eigen::Vector3d f = m * grf_per_mass(ph, T, tau);
      const double u = tau / T.tc;
      const Eigen::Vector3d p = has_toes && !cop.empty() ? cop_at(out.grf_time[i]) : Eigen::Vector3d((1 - u) * cop0 + u * cop1);
      out.grf.row(i) << f.x(), f.y(), f.z(), p.x(), 0.0, p.z(), 0, 0, 0;
    }
    // The pelvis-tilt row of the template's inverse dynamics: the moment about the pelvis's tilt
    // axis that the motion needs beyond the GRF's, the rate at which its angular momentum misses.
    Eigen::VectorXd miss = Eigen::VectorXd::Zero(nt);
    if (itilt >= 0) {
      const int foot = calcn >= 0 ? calcn : spec.find_body("foot_r");
      for (int k = 1; k + 1 < nt; ++k) {
        const Eigen::VectorXd q = out.q.row(k).transpose(), qp = out.q.row(k + 1).transpose(),
                              qm = out.q.row(k - 1).transpose();
        std::vector<model::ExternalLoad> loads;
        const Eigen::RowVectorXd g = out.grf.row(k * per);
        if (foot >= 0 && g[1] > 0)
          loads.push_back({foot, Eigen::Vector3d(g[3], g[4], g[5]), Eigen::Vector3d(g[0], g[1], g[2]), Eigen::Vector3d::Zero()});
        miss[k] = mb.calc_inverse_dynamics(q, (qp - qm) / (2 * hs), (qp - 2 * q + qm) / (hs * hs), loads)[itilt];
      }
    }
    const double t0 = kTouchdown - T.tf, t1 = kTouchdown + T.tc + T.tf;  // the flights and the stance
    // Measured over the truth window (stance ± min(80 ms, 0.9 t_f)) less 6 ms about touchdown and
    // take-off, where the stance correction starts and ends with a kink.
    const double margin = std::min(0.08, 0.9 * T.tf);
    double rms = 0;
    int nw = 0;
    for (int k = 0; k < nt; ++k) {
      const double tt = sample_time[k];
      if (tt > kTouchdown - margin && tt < kTouchdown + T.tc + margin && std::abs(tt - kTouchdown) > 0.006 &&
          std::abs(tt - kTouchdown - T.tc) > 0.006)
        rms += miss[k] * miss[k], ++nw;
    }
    rms = std::sqrt(rms / std::max(nw, 1));
    if (log && round == 0) *log << "  template: pelvis-tilt moment missing " << std::setprecision(0) << rms << " N m RMS";
    // A round that made it worse is taken back (where the stance leg cannot reach its sphere, as
    // late in the acceleration templates' stance, the row's spikes do not settle), and the
    // template built once more with the offset before it.
    if (!settled && round > 0 && rms > best_rms) {
      tilt = best_tilt, settled = true;
      continue;
    }
    if (!settled) best_rms = rms, best_tilt = tilt, best_rounds = round;
    if (round >= rounds || settled) {
      if (log) {
        if (rounds > 0) *log << ", " << rms << " N m with " << best_rounds << " of " << rounds << " rounds of the tilt offset kept";
        *log << "\n";
      }
      if (log && stance_samples > 0)
        *log << "  template: the stance poses' contact force is " << std::setprecision(3) << carried / stance_samples
             << " of the template's vertical force\n";
      if (log && released)
        *log << "  template: the stance leg cannot reach its held point over the last " << std::setprecision(1)
             << 1000 * (T.tc - released_at) << " ms of the stance (joint corrections held, then faded)\n";
      // The stance geometry: where the ball of the foot is under the hip at touchdown, how far
      // the hip travels over the stance and how far the straight leg reaches.
      const int femur = spec.find_body("femur_r");
      if (log && femur >= 0 && first.body >= 0 && hip >= 0 && knee >= 0) {
        const auto fb = static_cast<std::size_t>(femur);
        auto row = [&](double t) {
          const auto kk = static_cast<Eigen::Index>(std::lround((t - out.time[0]) * kTemplateRate));
          return Eigen::VectorXd(out.q.row(std::clamp<Eigen::Index>(kk, 0, out.q.rows() - 1)).transpose());
        };
        const Eigen::VectorXd qa = row(kTouchdown), qb = row(kTouchdown + T.tc);
        const Eigen::Vector3d hip_td = mb.calc_body_poses(qa)[fb].p, hip_to = mb.calc_body_poses(qb)[fb].p;
        const Eigen::Vector3d ball = mb.calc_station_position(qa, first.body, first.point);
        Eigen::VectorXd qs = mb.default_q();
        qs[knee] = -3 * kDeg;
        if (ankle >= 0) qs[ankle] = -30 * kDeg;
        const double reach = (mb.calc_body_poses(qs)[fb].p - mb.calc_station_position(qs, first.body, first.point)).norm();
        const double h_to = hip_to.y() - ball.y();
        *log << "  template: at touchdown the ball is " << std::setprecision(3) << ball.x() - hip_td.x()
             << " m ahead of the hip, the hip " << hip_td.y() - ball.y() << " m above it; the hip travels "
             << hip_to.x() - hip_td.x() << " m over the stance; at take-off the ball " << hip_to.x() - ball.x()
             << " m behind the hip, the leg (knee 3 deg, ankle 30 deg plantarflexed) reaches "
             << std::sqrt(std::max(0.0, reach * reach - h_to * h_to)) << " m\n";
        const int tibia = spec.find_body("tibia_r");
        if (tibia >= 0) {
          const Eigen::Vector3d knee_td = mb.calc_body_poses(qa)[static_cast<std::size_t>(tibia)].p, d = knee_td - hip_td;
          *log << "  template: at touchdown the thigh is " << std::setprecision(1) << std::atan2(d.x(), -d.y()) / kDeg
               << " deg forward of the vertical, the knee at " << qa[knee] / kDeg << " deg\n";
        }
      }
      break;
    }
    // The offset's rate: the missing angular momentum ΔH(t) = ∫ miss dt taken out by turning the
    // whole body about its COM, ω = −(ΔH − C)/I_c, with C such that the offset is zero at both
    // ends of the window (the template's tilt outside it unchanged).
    {
      Eigen::VectorXd dH = Eigen::VectorXd::Zero(nt), inv_i = Eigen::VectorXd::Zero(nt);
      double sum_hi = 0, sum_i = 0;
      for (int k = 0; k < nt; ++k) {
        if (!(sample_time[k] >= t0 && sample_time[k] <= t1)) continue;
        if (k > 0 && sample_time[k - 1] >= t0) dH[k] = dH[k - 1] + 0.5 * hs * (miss[k - 1] + miss[k]);
        const Eigen::VectorXd q = out.q.row(k).transpose();
        const Eigen::Vector3d c = mb.calc_com(q), o(ix >= 0 ? q[ix] : 0, iy >= 0 ? q[iy] : 0, 0);
        const Eigen::Vector2d r((c - o).x(), (c - o).y());  // the COM from the pelvis origin, sagittal
        const double ic = mb.calc_mass_matrix(q)(itilt, itilt) - m * r.squaredNorm();
        inv_i[k] = 1.0 / std::max(ic, 1e-3);
        sum_hi += dH[k] * inv_i[k], sum_i += inv_i[k];
      }
      const double C = sum_i > 0 ? sum_hi / sum_i : 0.0;
      double offset = 0, w_prev = 0;
      bool inside = false;
      for (int k = 0; k < nt; ++k) {
        if (!(sample_time[k] >= t0 && sample_time[k] <= t1)) continue;
        const double w = -(dH[k] - C) * inv_i[k];
        if (inside) offset += 0.5 * hs * (w_prev + w);
        tilt[k] += kTiltRelax * offset;
        w_prev = w, inside = true;
      }
    }
  }  // rounds
  return out;
}

void write_grf(const std::string& mot, const std::string& xml, const Eigen::VectorXd& t, const Eigen::MatrixXd& g,
               const std::string& title) {
  trial::Table tb;
  tb.name = title;
  tb.labels = {"ground_force_r_vx", "ground_force_r_vy", "ground_force_r_vz", "ground_force_r_px",
               "ground_force_r_py", "ground_force_r_pz", "ground_torque_r_x", "ground_torque_r_y",
               "ground_torque_r_z"};
  tb.time = t;
  tb.data = g;
  trial::write_storage(mot, tb);
  trial::write_file_atomic(
      xml, "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n  <ExternalLoads>\n"
           "    <objects>\n      <ExternalForce name=\"RightGRF\">\n        <applied_to_body>calcn_r</applied_to_body>\n"
           "        <force_expressed_in_body>ground</force_expressed_in_body>\n"
           "        <point_expressed_in_body>ground</point_expressed_in_body>\n"
           "        <force_identifier>ground_force_r_v</force_identifier>\n"
           "        <point_identifier>ground_force_r_p</point_identifier>\n"
           "        <torque_identifier>ground_torque_r_</torque_identifier>\n      </ExternalForce>\n"
           "    </objects>\n    <datafile>" +
               fs::path(mot).filename().string() + "</datafile>\n  </ExternalLoads>\n</OpenSimDocument>\n");
}

void write_kinematics(const std::string& path, const model::ModelSpec& spec, const Eigen::VectorXd& t,
                      const Eigen::MatrixXd& q, const std::string& title) {
  trial::Table tb;
  tb.name = title;
  tb.labels = spec.coordinate_names();
  tb.time = t;
  tb.data = q;
  tb.in_degrees = true;
  for (size_t c = 0; c < spec.coordinates.size(); ++c)
    if (spec.coordinates[c].motion == model::MotionType::Rotational) tb.data.col(static_cast<Eigen::Index>(c)) /= kDeg;
  trial::write_storage(path, tb);
}

/// The truth model: the base model's XML with the torso's mass and COM changed.
std::string write_truth_model(const std::string& base, const std::string& out, double mass_scale, double com_shift) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(base.c_str()) != tinyxml2::XML_SUCCESS) throw InputError(base + ": cannot read the model");
  std::vector<tinyxml2::XMLElement*> stack{doc.RootElement()};
  bool done = false;
  while (!stack.empty()) {
    auto* e = stack.back();
    stack.pop_back();
    if (std::string(e->Name()) == "Body" && e->Attribute("name") && std::string(e->Attribute("name")) == "torso") {
      auto* m = e->FirstChildElement("mass");
      auto* c = e->FirstChildElement("mass_center");
      if (m && c) {
        m->SetText(num(std::stod(m->GetText()) * mass_scale).c_str());
        auto v = text::parse_doubles(c->GetText(), base, "torso mass_center", 3);
        c->SetText((num(v[0]) + " " + num(v[1] + com_shift) + " " + num(v[2])).c_str());
        done = true;
      }
    }
    for (auto* ch = e->FirstChildElement(); ch; ch = ch->NextSiblingElement()) stack.push_back(ch);
  }
  if (doc.SaveFile(out.c_str()) != tinyxml2::XML_SUCCESS) throw InputError(out + ": cannot write the truth model");
  return done ? "" : "the model has no body 'torso': its mass and COM are left as they are";
}

/// Cubic Hermite interpolation of a series with its derivative.
double hermite(const Eigen::VectorXd& t, const Eigen::VectorXd& y, const Eigen::VectorXd& dy, double x, double* d) {
  Eigen::Index i = 0;
  const Eigen::Index n = t.size();
  if (x <= t[0]) i = 0;
  else if (x >= t[n - 1]) i = n - 2;
  else i = std::upper_bound(t.data(), t.data() + n, x) - t.data() - 1;
  const double h = t[i + 1] - t[i], s = std::clamp((x - t[i]) / h, 0.0, 1.0);
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  if (d)
    *d = ((6 * s2 - 6 * s) * y[i] + (3 * s2 - 4 * s + 1) * h * dy[i] + (-6 * s2 + 6 * s) * y[i + 1] +
          (3 * s2 - 2 * s) * h * dy[i + 1]) / h;
  return h00 * y[i] + h10 * h * dy[i] + h01 * y[i + 1] + h11 * h * dy[i + 1];
}

std::string toml_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += (c == '\\' || c == '"') ? std::string("\\") + c : std::string(1, c);
  return o + "\"";
}

struct EmgChannel {
  const char* name;
  std::vector<std::string> mtus;
};

const std::vector<EmgChannel>& emg_channels() {
  static const std::vector<EmgChannel> c{
      {"TA", {"tib_ant_r"}},   {"VL", {"vas_lat_r"}},   {"VM", {"vas_med_r"}},  {"RF", {"rect_fem_r"}},
      {"BF", {"bifemlh_r"}},   {"ST", {"semimem_r", "semiten_r"}}, {"MG", {"med_gas_r"}},
      {"LG", {"lat_gas_r"}},   {"SOL", {"soleus_r"}},
      {"GMAX", {"glut_max1_r", "glut_max2_r", "glut_max3_r"}},
      {"GMED", {"glut_med1_r", "glut_med2_r", "glut_med3_r"}}};
  return c;
}

}  // namespace

SprintPhase sprint_phase(const std::string& name) {
  SprintPhase p;
  p.name = name;
  auto range = [](double* r, double a, double b) { r[0] = a, r[1] = b; };
  if (name == "max-velocity") {
    p.speed = 9.5, p.contact_time = 0.100, p.flight_time = 0.120, p.acceleration = 0.0, p.braking_bw = 0.35;
    p.trunk_lean_deg = 8, p.hip_offset_deg = 0, p.swing_hip_offset_deg = 0, p.knee_touchdown_deg = -25;
    range(p.range_speed, 8.5, 11.5), range(p.range_contact, 0.08, 0.12), range(p.range_flight, 0.10, 0.15);
    range(p.range_vertical_bw, 2.8, 4.8), range(p.range_propulsive_bw, 0.1, 0.6);
  } else if (name == "mid-acceleration") {
    // a = 1.2 m/s²: (v_max − v)/τ of a mono-exponential velocity profile (τ ≈ 1.3 s, v_max ≈ 9.4 m/s);
    // with 1.8 the truths pushed 0.93–1.03 BW, above the phase's range (docs/synthetic.md §1, §6).
    p.speed = 7.8, p.contact_time = 0.125, p.flight_time = 0.105, p.acceleration = 1.2, p.braking_bw = 0.25;
    p.trunk_lean_deg = 20, p.hip_offset_deg = 16, p.swing_hip_offset_deg = 3, p.knee_touchdown_deg = -56;
    range(p.range_speed, 7.0, 9.0), range(p.range_contact, 0.10, 0.15), range(p.range_flight, 0.08, 0.13);
    range(p.range_vertical_bw, 2.3, 3.6), range(p.range_propulsive_bw, 0.2, 0.8);
  } else if (name == "early-acceleration") {
    p.speed = 5.8, p.contact_time = 0.150, p.flight_time = 0.075, p.acceleration = 2.8, p.braking_bw = 0.12;
    p.trunk_lean_deg = 40, p.hip_offset_deg = 32, p.swing_hip_offset_deg = 12, p.knee_touchdown_deg = -60;
    range(p.range_speed, 4.5, 7.0), range(p.range_contact, 0.13, 0.20), range(p.range_flight, 0.04, 0.10);
    range(p.range_vertical_bw, 1.8, 2.8), range(p.range_propulsive_bw, 0.4, 1.1);
  } else {
    throw InputError("unknown sprint phase '" + name +
                     "'; expected early-acceleration, mid-acceleration or max-velocity");
  }
  return p;
}

Contacts find_contacts(const Eigen::Ref<const Eigen::VectorXd>& fy, double threshold) {
  Contacts c;
  for (Eigen::Index i = 0; i < fy.size(); ++i) {
    const bool on = fy[i] >= threshold;
    if (on && (i == 0 || fy[i - 1] < threshold)) ++c.count;
    if (on && c.count == 1) c.last = i, c.first = c.first < 0 ? i : c.first;
  }
  return c;
}

SynthResult synth_trial(const SynthOptions& options, std::ostream* log) {
  SynthOptions o = options;
  if (o.output.empty()) throw InputError("synth: no output folder given (--output DIR)");
  if (o.intervals < 3 * 2) throw InputError("synth: the truth mesh needs at least 6 intervals, found " + std::to_string(o.intervals));
  if (o.tracking_intervals * 3 > o.intervals)
    throw InputError("synth: the truth mesh (" + std::to_string(o.intervals) +
                     " intervals) must be at least 3 times the tracking mesh (" + std::to_string(o.tracking_intervals) + ")");
  SprintPhase ph = sprint_phase(o.phase);
  const std::string base_model = o.model;
  if (!fs::exists(base_model)) throw InputError("synth: model file " + base_model + " does not exist");
  const fs::path out = fs::absolute(o.output);
  if (fs::exists(out) && !fs::is_empty(out) && !o.force)
    throw InputError(out.string() + " exists and is not empty; give --force to replace its files");
  fs::create_directories(out / "truth");
  {
    const fs::path probe = out / ".write_test";
    std::ofstream t(probe);
    if (!t) throw InputError(out.string() + " is not writable");
    t.close();
    fs::remove(probe);
  }
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  // Seeded variation of the template within ±3 % (speed, times).
  ph.speed *= 1 + 0.03 * uni(rng);
  ph.contact_time *= 1 + 0.04 * uni(rng);
  ph.flight_time *= 1 + 0.04 * uni(rng);
  ph.trunk_lean_deg += 2 * uni(rng);

  // Truth model and contact layout.
  const std::string truth_model = (out / "truth" / "model.osim").string();
  const std::string note = write_truth_model(base_model, truth_model, o.torso_mass_scale, o.torso_com_shift);
  if (!note.empty() && log) *log << "  note: " << note << "\n";
  const model::Multibody mb(model::read_osim(truth_model));
  const auto& spec = mb.spec();
  if (spec.muscles.empty()) o.muscles = false;  // a muscle-free model: torque-driven truth, no EMG
  double mass = 0;
  for (const auto& b : spec.bodies) mass += b.mass;
  contact::FootLayout layout = contact::default_foot_layout("r");
  // As the study does: a model without a forefoot segment keeps the rearfoot spheres.
  layout.spheres.erase(std::remove_if(layout.spheres.begin(), layout.spheres.end(),
                                      [&](const contact::ContactSphereSpec& s) { return spec.find_body(s.body) < 0; }),
                       layout.spheres.end());
  if (layout.spheres.empty()) throw InputError(base_model + ": no body of the default contact layout (calcn_r/toes_r) exists");
  for (auto& s : layout.spheres) {
    for (int k : {0, 2}) {
      const double room = std::min(s.location[k] - s.lower[k], s.upper[k] - s.location[k]);
      s.location[k] += std::min(o.sphere_shift, 0.8 * room) * uni(rng);
    }
  }
  layout.stiffness.value = o.contact_stiffness;
  layout.dissipation.value = o.contact_dissipation;
  layout.params.transition_velocity = o.transition_velocity;
  // Smoothed friction: with Simbody's kink at v_slip = v_t the truth solve cycled near its
  // optimum (as the Dorn runs did, docs/benchmarks.md).
  layout.params.friction_smoothing = o.friction_smoothing;
  contact::check_foot_layout(layout);
  const std::string truth_layout = (out / "truth" / "contact_layout.xml").string();
  contact::write_foot_layout(truth_layout, layout);

  // Template.
  StepTiming T{};
  T.tc = ph.contact_time, T.tf = ph.flight_time, T.ts = T.tc + T.tf, T.stride = 2 * T.ts, T.v0 = ph.speed;
  const double height = 1.79, area = 0.2025 * std::pow(height, 0.725) * std::pow(mass, 0.425) * 0.266;
  T.drag_per_mass = o.drag ? 0.5 * 1.2 * o.drag_coefficient * area * std::pow(T.v0 - o.wind, 2) / mass : 0.0;
  T.propulsion = (ph.acceleration + T.drag_per_mass) * T.ts * kPi / (2 * T.tc);
  const double margin = std::min(0.08, 0.9 * T.tf);            // truth window: stance ± margin
  const double duration = kTouchdown + T.tc + kTouchdown;
  if (log) *log << "synth " << ph.name << " (seed " << o.seed << "): speed " << std::fixed << std::setprecision(2)
                << ph.speed << " m/s, contact " << std::setprecision(3) << T.tc << " s, flight " << T.tf << " s\n";
  const TemplateSeries tmpl = make_template(mb, ph, T, layout, duration, o.mtp_stiffness, log);
  fs::create_directories(out / "truth" / "template");
  const std::string tkin = (out / "truth" / "template" / "kinematics.mot").string();
  const std::string tgrf = (out / "truth" / "template" / "grf.mot").string();
  const std::string txml = (out / "truth" / "template" / "grf.xml").string();
  write_kinematics(tkin, spec, tmpl.time, tmpl.q, "sprintsim synth template kinematics");
  write_grf(tgrf, txml, tmpl.grf_time, tmpl.grf, "sprintsim synth template GRF");

  // The truth solve: the template tracked by the truth model, two stages (docs/synthetic.md).
  const int truth_frames = static_cast<int>(std::lround(margin * kGrfRate));
  // Its window: the stance ± truth_frames, as the trial builder finds it on the template, moved
  // inward onto the lab's 250 Hz samples, so that the lab's kinematics span it exactly and the
  // truth studies' mesh points fall on the truth solve's (the template's 500 Hz samples alone
  // left the end 2 ms past the last lab sample for some stances).
  double window_start = 0, window_end = 0;
  {
    TrialOptions to;
    to.search_frames = truth_frames;
    to.kinematics_cutoff = 0;
    to.grf_cutoff = 0;
    const Trial tw = make_trial(mb, tkin, txml, to);
    window_start = std::ceil(tw.window.start * kMocapRate - 1e-6) / kMocapRate;
    window_end = std::floor(tw.window.end * kMocapRate + 1e-6) / kMocapRate;
  }
  std::ostringstream st;
  st << "# The truth solve of a synthetic trial (written by track_sprint synth).\n[model]\nfile = "
     << toml_string(truth_model) << "\nmuscles = " << (o.muscles ? "true" : "false") << "\n";
  if (!o.polynomials.empty()) st << "polynomials = " << toml_string(fs::absolute(o.polynomials).string()) << "\n";
  st << "strength_scale = " << num(o.strength_scale) << "\nheight = 1.79\n\n[contact]\nlayout = " << toml_string(truth_layout)
     << "\ntransition_velocity = " << num(o.transition_velocity) << "\ncalibrate = []\n\n[effects.drag]\nenabled = "
     << (o.drag ? "true" : "false") << "\nwind = " << num(o.wind) << "\ndrag_coefficient = " << num(o.drag_coefficient)
     << "\n\n[effects.mtp_spring]\nenabled = true\nstiffness = " << num(o.mtp_stiffness) << "\n\n[[trial]]\nname = \"truth\"\n"
     << "kinematics = " << toml_string(tkin) << "\nloads = " << toml_string(txml) << "\nintervals = " << o.intervals
     << "\nsearch_frames = " << truth_frames << "\nstart = " << num(window_start) << "\nend = " << num(window_end)
     << "\nkinematics_cutoff = 0\ngrf_cutoff = 0\n\n"
     // The template's joint moments are the inverse dynamics of a motion and GRF that do not
     // agree with each other; the truth tracks the motion and the GRF only.
     // The whole-body COM tracked (eq. 107b) and the GRF 3 × harder: tracking the limbs and the
     // pelvis alone, the truth moved its COM far flatter than the template's (flight 0.038 s,
     // seed 1; docs/synthetic.md §6).
     << "[weights]\njoint_moments = 0\ncom = " << num(o.truth_com_weight) << "\ngrf = " << num(o.truth_grf_weight)
     << "\n\n[solver]\nmax_iterations = 300\n"
     << "hessian = \"gauss-newton\"\nprint_level = 5\n";
  const std::string truth_study = (out / "truth" / "study.toml").string();
  trial::write_file_atomic(truth_study, st.str());
  RunOptions ro;
  ro.force = true;
  ro.progress = log;
  ro.output = (out / "truth" / "stage1").string();
  if (log) *log << "truth solve, stage 1 (Gauss-Newton Hessian, " << o.intervals << " intervals)\n";
  const RunResult r1 = run_study(read_study(truth_study, o.overrides), StudyMode::Track, ro);
  std::vector<std::string> ov;
  const std::string polys = o.polynomials.empty() ? ro.output + "/polynomials.txt" : fs::absolute(o.polynomials).string();
  ov.push_back("solver.hessian=\"differenced\"");
  ov.push_back("solver.warm_start=" + toml_string(ro.output));
  ov.push_back("solver.max_iterations=400");
  ov.push_back("solver.mu_strategy=\"monotone\"");
  ov.push_back("solver.ipopt={mu_init = 1e-4, bound_push = 1e-8, bound_frac = 1e-8}");
  if (o.muscles && fs::exists(polys)) ov.push_back("model.polynomials=" + toml_string(polys));
  ov.insert(ov.end(), o.overrides.begin(), o.overrides.end());  // the user's --set win
  ro.output = (out / "truth" / "stage2").string();
  if (log) *log << "truth solve, stage 2 (warm start, differenced Hessian)\n";
  const RunResult r2 = run_study(read_study(truth_study, ov), StudyMode::Track, ro);
  if (log) *log << "truth solve: stage 1 " << r1.status << " (" << r1.iterations << " iterations), stage 2 " << r2.status << " ("
                << r2.iterations << " iterations, " << std::setprecision(1) << r2.wall_seconds << " s)\n";
  SynthResult res;
  res.folder = out.string();
  res.converged = r2.converged;
  res.status = r2.status;

  // The lab: measure the truth solution.
  const SolutionSeries sol = read_solution_csv(ro.output + "/solution.csv");
  auto series = [&](const std::string& key) -> const std::pair<Eigen::VectorXd, Eigen::VectorXd>& {
    const auto it = sol.series.find(key);
    if (it == sol.series.end()) throw InputError(ro.output + "/solution.csv: no series '" + key + "'");
    return it->second;
  };
  const int nq = mb.nq();
  const auto& q0s = series("q[" + spec.coordinates[0].name + "]@truth");
  const double w0 = q0s.first[0], w1 = q0s.first[q0s.first.size() - 1];
  auto state_at = [&](double t, Eigen::VectorXd& q, Eigen::VectorXd& v) {
    q.resize(nq), v.resize(nq);
    for (int c = 0; c < nq; ++c) {
      const auto& Q = series("q[" + spec.coordinates[c].name + "]@truth");
      const auto& V = series("v[" + spec.coordinates[c].name + "]@truth");
      double d = 0;
      q[c] = hermite(Q.first, Q.second, V.second, t, &d);
      v[c] = interpolate_linear(V.first, V.second, t);
    }
  };
  // Kinematics at 250 Hz over the truth window.
  const int k0 = static_cast<int>(std::ceil(w0 * kMocapRate - 1e-9)), k1 = static_cast<int>(std::floor(w1 * kMocapRate + 1e-9));
  Eigen::VectorXd tk(k1 - k0 + 1);
  Eigen::MatrixXd qk(tk.size(), nq), qk_true(tk.size(), nq);
  for (Eigen::Index k = 0; k < tk.size(); ++k) {
    tk[k] = (k0 + k) / kMocapRate;
    Eigen::VectorXd q, v;
    state_at(tk[k], q, v);
    qk_true.row(k) = q.transpose();
    for (int c = 0; c < nq; ++c) {
      const double sd = spec.coordinates[c].motion == model::MotionType::Rotational ? o.noise_angle_deg * kDeg
                                                                                    : o.noise_translation;
      q[c] += sd * normal(rng);
    }
    qk.row(k) = q.transpose();
  }
  // GRF: the truth contact model at the mesh points (where the solve makes the GRF controls equal
  // to it), force and moment about the origin interpolated to 2000 Hz (C¹ cubic), then shifted by
  // the GRF time offset.
  Eigen::VectorXd tn;
  {
    const auto it = sol.series.find("grf[" + layout.spheres.front().name + "_x]@truth");
    if (it == sol.series.end()) throw InputError(ro.output + "/solution.csv: no GRF controls of sphere " + layout.spheres.front().name);
    tn = it->second.first;
    tn.conservativeResize(tn.size() + 1);
    tn[tn.size() - 1] = w1;
  }
  Eigen::MatrixXd FM(tn.size(), 6);
  for (Eigen::Index n = 0; n < tn.size(); ++n) {
    Eigen::VectorXd q, v;
    state_at(tn[n], q, v);
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
    for (const auto& s : layout.spheres) {
      const auto k = mb.calc_station_kinematics(q, v, spec.find_body(s.body), s.location);
      const auto c = contact::calc_smooth_contact_value(k.p, k.v, k.w, layout.stiffness.value,
                                                        layout.dissipation.value, layout.params);
      F += c.force;
      M += c.point.cross(c.force);
    }
    FM.row(n) << F.transpose(), M.transpose();
  }
  Eigen::MatrixXd dFM = Eigen::MatrixXd::Zero(tn.size(), 6);
  for (Eigen::Index n = 0; n < tn.size(); ++n) {
    const Eigen::Index a0 = std::max<Eigen::Index>(n - 1, 0), a1 = std::min<Eigen::Index>(n + 1, tn.size() - 1);
    dFM.row(n) = (FM.row(a1) - FM.row(a0)) / (tn[a1] - tn[a0]);
  }
  const int g0 = static_cast<int>(std::ceil(w0 * kGrfRate - 1e-9)), g1 = static_cast<int>(std::floor(w1 * kGrfRate + 1e-9));
  Eigen::VectorXd tg(g1 - g0 + 1);
  Eigen::MatrixXd fg = Eigen::MatrixXd::Zero(tg.size(), 9), fg_true = fg;
  for (Eigen::Index i = 0; i < tg.size(); ++i) {
    tg[i] = (g0 + i) / kGrfRate;
    const double tt = std::clamp(tg[i] - o.grf_time_offset, w0, w1);
    Eigen::Vector3d F, M;
    for (int c = 0; c < 6; ++c) {
      const double val = hermite(tn, FM.col(c), dFM.col(c), tt, nullptr);
      (c < 3 ? F[c] : M[c - 3]) = val;
    }
    if (F.y() > 1.0) {
      const double px = M.z() / F.y(), pz = -M.x() / F.y();
      const double ty = M.y() - (pz * F.x() - px * F.z());
      fg_true.row(i) << F.x(), F.y(), F.z(), px, 0, pz, 0, ty, 0;
    }
  }
  // The lab's processing: noise, low-pass, 20 N threshold (forces, COP and torque zeroed below).
  fg = fg_true;
  for (int c = 0; c < 3; ++c) {
    for (Eigen::Index i = 0; i < fg.rows(); ++i) fg(i, c) += o.noise_force * normal(rng);
    fg.col(c) = trial::lowpass_zero_lag(Eigen::VectorXd(fg.col(c)), kGrfRate, o.lab_grf_cutoff, 4);
  }
  for (Eigen::Index i = 0; i < fg.rows(); ++i)
    if (fg(i, 1) < 20.0) fg.row(i).setZero();
  // Metrics of the truth (before noise).
  // A contact is a run of samples loaded to 20 N or more (the lab's event threshold); contact
  // time, take-off and flight are those of the first one, and a truth with more than one is not
  // a trial of one stance (not in range).
  double peak_y = 0, peak_brake = 0, peak_prop = 0;
  for (Eigen::Index i = 0; i < fg_true.rows(); ++i) {
    peak_y = std::max(peak_y, fg_true(i, 1));
    peak_brake = std::min(peak_brake, fg_true(i, 0));
    peak_prop = std::max(peak_prop, fg_true(i, 0));
  }
  const Contacts runs = find_contacts(fg_true.col(1), 20.0);
  const Eigen::Index first = runs.first, last = runs.last;
  res.contacts = runs.count;
  const double bw = mass * kG;
  res.peak_vertical_bw = peak_y / bw;
  res.peak_braking_bw = -peak_brake / bw;
  res.peak_propulsive_bw = peak_prop / bw;
  res.contact_time = first < 0 ? 0.0 : double(last - first + 1) / kGrfRate;
  // The flight time the truth's take-off gives (the window holds only part of each flight): its
  // centre of mass, leaving the ground with the truth's velocity, falls back to the height it
  // had at touchdown (a steady stride), t_f = (v_y + √(v_y² + 2 g (y_to − y_td)))/g.
  res.flight_time = 0;
  {
    if (first >= 0) {
      auto com_at = [&](double t) {
        Eigen::VectorXd q, v;
        state_at(std::clamp(t, w0, w1), q, v);
        return mb.calc_com(q);
      };
      const double t_td = tg[first] - o.grf_time_offset, t_to = tg[last] - o.grf_time_offset, e = 1e-4;
      const double vy = (com_at(t_to + e).y() - com_at(t_to - e).y()) / (2 * e);
      res.com_rate_takeoff = vy;
      res.com_rate_touchdown = (com_at(t_td + e).y() - com_at(t_td - e).y()) / (2 * e);
      const double disc = vy * vy + 2 * kG * (com_at(t_to).y() - com_at(t_td).y());
      if (disc >= 0) res.flight_time = std::max(0.0, (vy + std::sqrt(disc)) / kG);  // 0: it never comes back up
    }
  }
  {
    const int ix = spec.find_coordinate("pelvis_tx");
    res.speed = ix >= 0 ? (qk_true(qk_true.rows() - 1, ix) - qk_true(0, ix)) / (tk[tk.size() - 1] - tk[0]) : 0.0;
  }
  res.step_length = res.speed * (res.contact_time + res.flight_time);
  auto check = [&](const char* what, double v, const double* r) {
    if (v < r[0] || v > r[1])
      res.in_range_failures.push_back(std::string(what) + " " + num(v) + " outside " + num(r[0]) + "–" + num(r[1]));
  };
  if (res.contacts != 1)
    res.in_range_failures.push_back(std::to_string(res.contacts) + " contacts (runs of samples loaded to 20 N), one expected");
  check("speed [m/s]", res.speed, ph.range_speed);
  check("contact time [s]", res.contact_time, ph.range_contact);
  check("flight time [s]", res.flight_time, ph.range_flight);
  check("peak vertical GRF [BW]", res.peak_vertical_bw, ph.range_vertical_bw);
  check("peak propulsive GRF [BW]", res.peak_propulsive_bw, ph.range_propulsive_bw);

  // What the lab writes.
  const std::string name = "sprint";
  const std::string kin = (out / (name + "_kinematics.mot")).string(), grf = (out / (name + "_grf.mot")).string(),
                    xml = (out / (name + "_grf.xml")).string(), emg = (out / (name + "_emg.csv")).string();
  write_kinematics(kin, spec, tk, qk, "sprintsim synthetic sprint: kinematics (250 Hz, with measurement noise)");
  write_grf(grf, xml, tg, fg, "sprintsim synthetic sprint: GRF (2000 Hz, force plate)");
  res.files = {kin, grf, xml};
  std::ostringstream emg_map;
  if (o.muscles) {
    trial::Table e;
    e.name = "emg";
    e.time = tg;
    e.data = Eigen::MatrixXd::Zero(tg.size(), static_cast<Eigen::Index>(emg_channels().size()));
    int col = 0;
    emg_map << "{ ";
    for (const auto& ch : emg_channels()) {
      const double gain = 1e-3 * (0.8 + 0.4 * (uni(rng) + 1) / 2);  // 0.8–1.2 mV at full activation
      e.labels.push_back(ch.name);
      emg_map << (col ? ", " : "") << ch.name << " = [";
      for (size_t j = 0; j < ch.mtus.size(); ++j) emg_map << (j ? ", " : "") << toml_string(ch.mtus[j]);
      emg_map << "]";
      for (Eigen::Index i = 0; i < tg.size(); ++i) {
        double a = 0;
        int n = 0;
        for (const auto& m : ch.mtus) {
          const auto it = sol.series.find("activation[" + m + "]@truth");
          if (it == sol.series.end()) continue;
          a += interpolate_linear(it->second.first, it->second.second, tg[i]);
          ++n;
        }
        a = n ? a / n : 0.0;
        e.data(i, col) = gain * (a * normal(rng) + 0.01 * normal(rng));
      }
      ++col;
    }
    emg_map << " }";
    trial::write_emg_csv(emg, e);
    res.files.push_back(emg);
  }
  // Polynomials for the study files (the base model's MTU geometry is the truth's).
  std::string poly_copy;
  if (o.muscles && fs::exists(polys)) {
    poly_copy = (out / "polynomials.txt").string();
    fs::copy_file(polys, poly_copy, fs::copy_options::overwrite_existing);
  }
  // Study files that track the trial.
  const int frames = static_cast<int>(std::lround(0.75 * margin * kGrfRate));
  auto study = [&](const std::string& file, const std::string& title, bool truth, bool drag) {
    std::ostringstream s;
    s << "# " << title << "\n#   track_sprint track " << fs::path(file).filename().string() << " --output RUN\n[model]\nfile = "
      << toml_string(truth ? "truth/model.osim" : fs::relative(fs::absolute(base_model), out).string()) << "\n";
    if (!poly_copy.empty()) s << "polynomials = \"polynomials.txt\"\n";
    if (!o.muscles) s << "muscles = false\n";
    s << "strength_scale = " << (truth ? num(o.strength_scale) : std::string("2.0")) << "\nheight = 1.79\n\n[contact]\n";
    if (truth) s << "layout = \"truth/contact_layout.xml\"\ncalibrate = []\n";
    s << "transition_velocity = " << num(o.transition_velocity) << "\n\n[effects.drag]\nenabled = " << (drag ? "true" : "false")
      << "\n";
    if (drag) s << "wind = " << num(o.wind) << "\ndrag_coefficient = " << num(o.drag_coefficient) << "\n";
    s << "\n[effects.mtp_spring]\nenabled = true\nstiffness = " << (truth ? num(o.mtp_stiffness) : std::string("65.0"))
      << "\n\n[[trial]]\nname = \"" << name << "\"\nkinematics = \"" << name << "_kinematics.mot\"\nloads = \"" << name
      << "_grf.xml\"\nintervals = " << o.tracking_intervals << "\nsearch_frames = " << frames << "\n";
    if (truth)  // nothing withheld: the record's delay is known, and the lab's low-pass is its only filter;
                // the truth's window, so that the mesh points fall on the truth's (every k-th for a coarser mesh)
      s << "grf_time_offset = " << num(o.grf_time_offset) << "\ngrf_cutoff = 0\nstart = " << num(w0) << "\nend = " << num(w1)
        << "\n";
    if (o.muscles) s << "emg = [\"" << name << "_emg.csv\"]\nemg_muscles = " << emg_map.str() << "\n";
    s << "\n[solver]\nmax_iterations = 3000\n";
    trial::write_file_atomic((out / file).string(), s.str());
    res.files.push_back((out / file).string());
  };
  study("study.toml", "Tracking the synthetic sprint with the bundled model, contact calibrated (what a user would do).", false, false);
  study("study_truth.toml", "Tracking with the truth model, nothing withheld (every effect at its truth value).", true, o.drag);
  study("study_no_drag.toml", "Tracking with the truth model, drag withheld.", true, false);

  // The truth file: every effect and its value, the template, the noise, the metrics.
  std::ostringstream t;
  t << std::setprecision(10);
  t << "# Truth of a synthetic sprint trial (track_sprint synth). Every effect of the truth model and its value.\n"
    << "phase = \"" << ph.name << "\"\nseed = " << o.seed << "\nconverged = " << (res.converged ? "true" : "false")
    << "\nstatus = \"" << res.status << "\"\ntruth_mesh_intervals = " << o.intervals << "\ntruth_window_s = [" << num(w0) << ", " << num(w1) << "]\nmodel = \"truth/model.osim\"\n"
    << "base_model = " << toml_string(fs::relative(fs::absolute(base_model), out).string()) << "\nbody_mass_kg = " << mass;
  if (!o.overrides.empty()) {  // --set on the truth solve: they win over the effect values listed below
    t << "\ntruth_study_overrides = [";
    for (std::size_t i = 0; i < o.overrides.size(); ++i) t << (i ? ", " : "") << toml_string(o.overrides[i]);
    t << "]  # --set on the truth solve; they win over the values below";
  }
  t << "\n\n[template]\nspeed = " << ph.speed << "\ncontact_time = " << T.tc << "\nflight_time = " << T.tf
    << "\nacceleration = " << ph.acceleration << "\nbraking_bw = " << ph.braking_bw << "\ntrunk_lean_deg = " << ph.trunk_lean_deg
    << "\ntouchdown_time = " << kTouchdown << "\n\n[effects.drag]\nenabled = " << (o.drag ? "true" : "false")
    << "\ndrag_coefficient = " << o.drag_coefficient << "\nwind = " << o.wind << "\nfrontal_area_m2 = " << area
    << "\n\n[effects.mtp_spring]\nstiffness = " << o.mtp_stiffness << "\n\n[effects.contact]\nlayout = \"truth/contact_layout.xml\"\n"
    << "stiffness = " << layout.stiffness.value << "\ndissipation = " << layout.dissipation.value
    << "\ntransition_velocity = " << o.transition_velocity << "\nfriction_smoothing = " << o.friction_smoothing << "\n";
  for (const auto& s : layout.spheres)
    t << s.name << " = [" << s.location.x() << ", " << s.location.y() << ", " << s.location.z() << "]  # in " << s.body << "\n";
  t << "\n[effects.segment_mass]\ntorso_mass_scale = " << o.torso_mass_scale << "\ntorso_com_shift_m = " << o.torso_com_shift
    << "\n\n[effects.muscle_strength]\nstrength_scale = " << o.strength_scale << "\n\n[effects.grf_time_offset]\nseconds = "
    << o.grf_time_offset << "  # the GRF record lags the kinematics\n\n[effects.grf_cutoff]\nlab_lowpass_hz = " << o.lab_grf_cutoff
    << "\n\n[lab]\nkinematics_rate_hz = " << kMocapRate << "\ngrf_rate_hz = " << kGrfRate << "\nnoise_angle_deg = "
    << o.noise_angle_deg << "\nnoise_translation_m = " << o.noise_translation << "\nnoise_force_n = " << o.noise_force
    << "\nforce_threshold_n = 20\nemg = \"activation x white noise x gain (0.8-1.2 mV), 1 % baseline noise\"\n\n[metrics]\n"
    << "speed = " << res.speed << "\ncontacts = " << res.contacts << "\ncontact_time = " << res.contact_time << "\nflight_time = " << res.flight_time
    << "\nstep_length = " << res.step_length << "\ncom_vertical_rate_touchdown = " << res.com_rate_touchdown
    << "\ncom_vertical_rate_takeoff = " << res.com_rate_takeoff << "  # m/s; the template's " << -kG * T.tf / 2 << " and "
    << kG * T.tf / 2 << "\npeak_vertical_bw = " << res.peak_vertical_bw
    << "\npeak_braking_bw = " << res.peak_braking_bw << "\npeak_propulsive_bw = " << res.peak_propulsive_bw
    << "\nin_published_ranges = " << (res.in_range_failures.empty() ? "true" : "false") << "\n";
  trial::write_file_atomic((out / "truth.toml").string(), t.str());
  res.files.push_back((out / "truth.toml").string());
  return res;
}

}  // namespace sprintsim::synth
