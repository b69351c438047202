// The template's stance leg (docs/synthetic.md §1, stance foot; docs/theory.md eqs. 122, 122a):
// the foot rolls over, slipping by millimetres, the held sphere at the depth and place where the
// contact model's force on the pose (the spheres moving as they do from the sample before) is the
// template's GRF; hip, knee and ankle corrected for it while the pelvis keeps the COM on its
// path; with toes, the foot pivots on its ball and the MTP angle balances the toes' contact
// moment against the truth's MTP spring. After mid-stance the foot lets go where the leg cannot
// reach; after take-off the correction fades out.
#include <algorithm>
#include <cmath>

#include "sprintsim/contact/smooth_contact.hpp"
#include "synth_internal.hpp"

namespace sprintsim::synth {
namespace {

bool on_toes(const StanceLeg& leg, const contact::ContactSphereSpec& sp) {
  return leg.imtp >= 0 && leg.toes_body >= 0 && leg.mb.spec().find_body(sp.body) == leg.toes_body;
}
/// A foot with toes is held on its rearfoot (the ball), a foot without on any of its spheres.
bool holdable(const StanceLeg& leg, const contact::ContactSphereSpec& sp) { return !(leg.has_toes && on_toes(leg, sp)); }
/// With toes the foot pivots about the ball and rolls over onto no sphere.
bool rolls_onto(const StanceLeg& leg) { return !leg.has_toes; }

Eigen::Vector3d station(const StanceLeg& leg, const Eigen::VectorXd& q, const Anchor& a) {
  return leg.mb.calc_station_position(q, a.body, a.point);
}

/// Hip flexion, knee and ankle angle of the stance leg put an anchor at (tx, ty): Gauss–Newton
/// with minimum-norm steps (two equations, three unknowns), so that the ankle takes over where
/// the knee reaches extension late in the stance.
void place(const StanceLeg& leg, Eigen::VectorXd& q, const Anchor& a, double tx, double ty) {
  const auto& mb = leg.mb;
  const auto& dofs = leg.dofs;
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
      if (q[dofs[j]] <= leg.lo[j] + 1e-9 || q[dofs[j]] >= leg.hi[j] - 1e-9) J.col(static_cast<Eigen::Index>(j)).setZero();
    }
    // Damped (1e-4): where the leg cannot reach, the steps stay small and the poses do not jump
    // between the limits from sample to sample.
    const Eigen::Matrix2d JJt = J * J.transpose() + 1e-4 * Eigen::Matrix2d::Identity();
    const Eigen::VectorXd d = J.transpose() * JJt.ldlt().solve(-r);
    for (std::size_t j = 0; j < dofs.size(); ++j)
      q[dofs[j]] = std::clamp(q[dofs[j]] + std::clamp(d[static_cast<Eigen::Index>(j)], -0.2, 0.2), leg.lo[j], leg.hi[j]);
  }
}

struct SphereForce {
  Eigen::Vector3d force, point;
};

/// The force the spheres of pose qq exert, moving as they do from the previous sample's pose
/// qprev (backward differences over one template sample: the centres' velocities, the bodies'
/// angular velocities from R·R_prevᵀ). The contact model's dissipation raises the force while
/// the spheres sink in and lowers it while they rise, so a pose that carries the template's
/// force at rest does not carry it moving (eq. 122).
Eigen::Vector3d contact_force(const StanceLeg& leg, const Eigen::VectorXd& qq, const Eigen::VectorXd& qprev,
                              std::vector<double>* each = nullptr, std::vector<SphereForce>* forces = nullptr) {
  const auto& mb = leg.mb;
  const auto& layout = leg.layout;
  const double hs = leg.hs;
  const auto P1 = mb.calc_body_poses(qq), P0 = mb.calc_body_poses(qprev);
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  if (each) each->clear();
  if (forces) forces->clear();
  for (const auto& sp : layout.spheres) {
    const auto body = static_cast<std::size_t>(mb.spec().find_body(sp.body));
    const Eigen::Vector3d p1 = P1[body] * sp.location, p0 = P0[body] * sp.location;
    const Eigen::Matrix3d D = P1[body].R * P0[body].R.transpose(), W = (D - D.transpose()) / (2 * hs);
    const auto c = contact::calc_smooth_contact_value(p1, (p1 - p0) / hs, Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)),
                                                      layout.stiffness.value, layout.dissipation.value, layout.params);
    f += c.force;
    if (each) each->push_back(c.force.y());
    if (forces) forces->push_back({c.force, c.point});
  }
  return f;
}

/// The toes' contact moment on the MTP less the truth's MTP spring's (eq. 122a): the
/// generalized force of the toe spheres' contact on the MTP coordinate (the work of each force
/// at its contact point, a point of the toes, per unit MTP angle) minus k θ.
double toe_balance(const StanceLeg& leg, const Eigen::VectorXd& qq, const Eigen::VectorXd& qprev) {
  const auto& mb = leg.mb;
  std::vector<SphereForce> F;
  contact_force(leg, qq, qprev, nullptr, &F);
  Eigen::VectorXd qe = qq;
  qe[leg.imtp] += 1e-6;
  const auto P1 = mb.calc_body_poses(qq), P2 = mb.calc_body_poses(qe);
  double tau = 0;
  for (std::size_t j = 0; j < leg.layout.spheres.size(); ++j) {
    if (!on_toes(leg, leg.layout.spheres[j])) continue;
    const auto b = static_cast<std::size_t>(leg.toes_body);
    const Eigen::Vector3d local = P1[b].inverse() * F[j].point;
    tau += F[j].force.dot((P2[b] * local - P1[b] * local) / 1e-6);
  }
  return tau - leg.mtp_stiffness * qq[leg.imtp];
}

/// The MTP angle where the toes' contact moment is the spring's (eq. 122a; bisection,
/// dorsiflexing lifts the toes off the floor): the toes carry what the spring holds them down
/// with, and the truth's MTP needs no reserve for it. Where the toes do not reach the floor at
/// the lowest angle tried, the template's angle stays.
void balance_toes(const StanceLeg& leg, Eigen::VectorXd& qd, const Eigen::VectorXd& qprev) {
  if (!leg.has_toes) return;
  const int imtp = leg.imtp;
  const double q0 = qd[imtp];
  const auto& range = leg.mb.spec().coordinates[static_cast<std::size_t>(imtp)];
  double lo_m = std::max(range.range_min, q0 - 0.5), hi_m = std::min(range.range_max, q0 + 0.8);
  qd[imtp] = lo_m;
  if (toe_balance(leg, qd, qprev) <= 0) {
    qd[imtp] = q0;
    return;
  }
  for (int it = 0; it < 24; ++it) {
    qd[imtp] = 0.5 * (lo_m + hi_m);
    (toe_balance(leg, qd, qprev) > 0 ? lo_m : hi_m) = qd[imtp];
  }
  qd[imtp] = 0.5 * (lo_m + hi_m);
}

/// The lowest holdable sphere at touchdown; with toes, the ball of the foot: the rearfoot's
/// point under the MTP joint, at the height and mid-line of its forefoot spheres (those within
/// 2 cm of the foremost). The foot pivots about it (eq. 122): held on a forefoot sphere behind
/// the joint, the leg cannot reach the floor late in the stance.
Anchor find_touchdown_anchor(const StanceLeg& leg, const Eigen::VectorXd& q_td) {
  const auto& mb = leg.mb;
  const auto& spec = mb.spec();
  const auto& layout = leg.layout;
  Anchor first;
  auto height = [&](const Eigen::VectorXd& q, const Anchor& a) { return mb.calc_station_position(q, a.body, a.point).y(); };
  for (const auto& sp : layout.spheres) {
    const Anchor c{spec.find_body(sp.body), sp.location};
    if (holdable(leg, sp) && (first.body < 0 || height(q_td, c) < height(q_td, first))) first = c;
  }
  if (leg.has_toes && first.body >= 0) {
    const auto P = mb.calc_body_poses(mb.default_q());
    const auto b = static_cast<std::size_t>(first.body);
    const Eigen::Vector3d joint = P[b].inverse() * P[static_cast<std::size_t>(leg.toes_body)].p;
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
  return first;
}

/// The held point is off its place on the floor by more than 1 mm.
bool misses(const StanceLeg& leg, const StanceState& st, const Eigen::VectorXd& qq) {
  const Eigen::Vector3d p_held = station(leg, qq, st.held);
  return std::hypot(p_held.x() - st.held_x, p_held.y() - st.last_ty) > 1e-3;
}

/// The foot lets go: the uncorrected pose with the fading correction, the COM back on its path.
void let_go(StanceState& st, const StanceSample& s, const Eigen::VectorXd& q_raw, Eigen::VectorXd& q) {
  if (!st.released) st.released_at = s.tau;
  st.released = true;
  q = q_raw;
  apply_fade(st, q, s.t);
  follow_com(s.com, q);
}

/// Roll over onto a sphere further forward that has come 0.5 mm below the held one.
void roll_over(const StanceLeg& leg, StanceState& st, const Eigen::VectorXd& q) {
  const auto& spec = leg.mb.spec();
  for (const auto& sp : leg.layout.spheres) {
    if (!rolls_onto(leg)) continue;
    const Anchor c{spec.find_body(sp.body), sp.location};
    const Eigen::Vector3d pc = station(leg, q, c), pheld = station(leg, q, st.held);
    if (pc.x() > pheld.x() + 0.005 && pc.y() < pheld.y() - 0.0005) st.held = c, st.held_x = pc.x();
  }
}

/// The held sphere at height ty, the pelvis keeping the COM on its path.
void pin(const StanceLeg& leg, const StanceState& st, const ComTarget& com, Eigen::VectorXd& qq, double ty) {
  place(leg, qq, st.held, st.held_x, ty);
  for (int it = 0; it < 20 && follow_com(com, qq) > 1e-7; ++it) place(leg, qq, st.held, st.held_x, ty);
}

/// The pose with the held point at height ty (the COM on its path) and the toes balanced.
Eigen::VectorXd posed(const StanceLeg& leg, const StanceState& st, const StanceSample& s, const Eigen::VectorXd& q_free,
                      double ty) {
  Eigen::VectorXd qd = q_free;
  pin(leg, st, s.com, qd, ty);
  if (leg.has_toes) balance_toes(leg, qd, s.qprev), pin(leg, st, s.com, qd, ty);  // the toes' mass moves the COM a little
  return qd;
}

/// The held sphere's height where the contact model's vertical force, moving from the pose
/// before, is the template's (bisection on its depth).
double find_depth(const StanceLeg& leg, const StanceState& st, const StanceSample& s, const Eigen::VectorXd& q_free) {
  const double radius = leg.layout.params.radius;
  double lo_d = -0.03, hi_d = 0.05;  // negative: the held sphere above -2 mm, another one carrying
  for (int it = 0; it < 30; ++it) {
    const double d = 0.5 * (lo_d + hi_d);
    (contact_force(leg, posed(leg, st, s, q_free, -0.002 - d + radius), s.qprev).y() < s.force.y() ? lo_d : hi_d) = d;
  }
  return -0.002 - 0.5 * (lo_d + hi_d) + radius;
}

/// The held sphere's depth (find_depth), then its horizontal place where the friction is the
/// template's horizontal force (the foot slips by millimetres: the friction law is zero without
/// slip), in turn until the horizontal force is within 1 % + 1 N after the depth's step (the two
/// are coupled); q the pose solved.
void solve_held(const StanceLeg& leg, StanceState& st, const StanceSample& s, const Eigen::VectorXd& q_free,
                Eigen::VectorXd& q) {
  const double x_prev = st.held_x;
  for (int pass = 0; pass < 10; ++pass) {
    st.last_ty = find_depth(leg, st, s, q_free);
    const double fx = contact_force(leg, posed(leg, st, s, q_free, st.last_ty), s.qprev).x();
    if (std::abs(fx - s.force.x()) <= 0.01 * std::abs(s.force.x()) + 1.0) break;
    // A slip of up to 1.5 m/s of a held sphere; 3 m/s of the ball, which is no sphere: the
    // spheres about it slip as the foot turns (ω r at their contact points).
    const double range = leg.has_toes ? 0.006 : 0.003;
    double lo_x = x_prev - range, hi_x = x_prev + range;
    for (int it = 0; it < 16; ++it) {
      st.held_x = 0.5 * (lo_x + hi_x);
      // forward: friction backward
      (contact_force(leg, posed(leg, st, s, q_free, st.last_ty), s.qprev).x() > s.force.x() ? lo_x : hi_x) = st.held_x;
    }
    st.held_x = 0.5 * (lo_x + hi_x);
  }
  q = posed(leg, st, s, q_free, st.last_ty);
}

/// Where the pose still carries more than the force with the held sphere lifted (another sphere
/// coming down fast, e.g. a heel slapping down after a forefoot strike), the foot is held instead
/// on the sphere more than 5 mm forward of the held one that carries the most (forward only, so
/// that the foot does not rock from sample to sample). True when the held sphere changed.
bool hold_on_heaviest_forward(const StanceLeg& leg, StanceState& st, const StanceSample& s, const Eigen::VectorXd& q) {
  const auto& spec = leg.mb.spec();
  const auto& spheres = leg.layout.spheres;
  std::vector<double> each;
  if (!(contact_force(leg, q, s.qprev, &each).y() > 1.01 * s.force.y() + 1.0)) return false;
  const double x_held = station(leg, q, st.held).x();
  int top = -1;
  for (std::size_t j = 0; j < each.size(); ++j) {
    const Eigen::Vector3d pc = leg.mb.calc_station_position(q, spec.find_body(spheres[j].body), spheres[j].location);
    if (rolls_onto(leg) && pc.x() > x_held + 0.005 && (top < 0 || each[j] > each[static_cast<std::size_t>(top)]))
      top = static_cast<int>(j);
  }
  if (top < 0) return false;
  const auto& sp = spheres[static_cast<std::size_t>(top)];
  st.held = Anchor{spec.find_body(sp.body), sp.location};
  st.held_x = station(leg, q, st.held).x();
  return true;
}

/// A joint that would turn by more than 6° in one sample (3000°/s: at the very end of the
/// stance the depth that gives the template's small force on fast-rising spheres asks for it).
bool joint_jumps(const StanceLeg& leg, const Eigen::VectorXd& qprev, const Eigen::VectorXd& q) {
  bool jumps = false;
  for (int c : leg.dofs) jumps = jumps || std::abs(q[c] - qprev[c]) > 6 * kDeg;
  if (leg.has_toes) jumps = jumps || std::abs(q[leg.imtp] - qprev[leg.imtp]) > 6 * kDeg;
  return jumps;
}

/// A solved stance sample: the poses' force against the template's, the contact model's centre
/// of pressure, and the correction and its rate (what fades out after the stance).
void record_stance_sample(const StanceLeg& leg, StanceState& st, const StanceSample& s, const Eigen::VectorXd& q) {
  std::vector<SphereForce> F;
  const Eigen::Vector3d f_model = contact_force(leg, q, s.qprev, nullptr, &F);
  st.carried += f_model.y() / s.force.y(), ++st.stance_samples;
  if (f_model.y() > 1.0) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& sf : F) c += sf.force.y() * sf.point;
    st.cop.emplace_back(s.t, c / f_model.y());
  }
  for (std::size_t j = 0; j < st.fade_dofs.size(); ++j) {
    const double c = q[st.fade_dofs[j]] - s.q_template[st.fade_dofs[j]];
    st.corr_rate[j] = (c - st.corr[j]) / leg.hs, st.corr[j] = c;
  }
  st.t_corr = s.t;
}

}  // namespace

StanceLeg make_stance_leg(const model::Multibody& mb, const contact::FootLayout& layout, double mtp_stiffness, double hs) {
  const auto& spec = mb.spec();
  StanceLeg leg{mb, layout, mtp_stiffness, hs};
  leg.toes_body = spec.find_body("toes_r"), leg.imtp = spec.find_coordinate("mtp_angle_r");
  // A foot with toes stands on its forefoot (the rearfoot's spheres under the metatarsal heads),
  // the toes' spheres carrying what the MTP spring holds them down with (eq. 122a); a foot
  // without toes on any of its spheres.
  auto toes = [&](const contact::ContactSphereSpec& sp) { return on_toes(leg, sp); };
  leg.has_toes = std::any_of(layout.spheres.begin(), layout.spheres.end(), toes) &&
                 !std::all_of(layout.spheres.begin(), layout.spheres.end(), toes);
  leg.hip = spec.find_coordinate("hip_flexion_r"), leg.knee = spec.find_coordinate("knee_angle_r");
  leg.ankle = spec.find_coordinate("ankle_angle_r");
  leg.dofs = leg.ankle >= 0 ? std::vector<int>{leg.hip, leg.knee, leg.ankle} : std::vector<int>{leg.hip, leg.knee};
  return leg;
}

StanceState start_stance(const StanceLeg& leg, const Eigen::VectorXd& q_td, const StepTiming& T) {
  StanceState st;
  st.first = find_touchdown_anchor(leg, q_td);
  st.held = st.first;
  // The stance leg's joint corrections (hip, knee, ankle, and with toes the MTP) fade out after
  // the last solved stance sample as a cubic Hermite from its value and rate to zero over half
  // a flight (C¹: the joints keep their speed as the foot leaves the ground).
  st.fade_dofs = leg.dofs;
  if (leg.has_toes) st.fade_dofs.push_back(leg.imtp);
  st.corr.assign(st.fade_dofs.size(), 0.0), st.corr_rate.assign(st.fade_dofs.size(), 0.0);
  st.t_corr = kTouchdown;
  st.t_fade = 0.5 * T.tf;
  st.released_at = T.tc;
  st.last_ty = leg.layout.params.radius - 0.002;
  return st;
}

double follow_com(const ComTarget& target, Eigen::VectorXd& q) {
  const Eigen::Vector3d d = target.com - target.mb.calc_com(q);
  if (target.ix >= 0) q[target.ix] += d.x();
  if (target.iy >= 0) q[target.iy] += d.y();
  if (target.iz >= 0) q[target.iz] += d.z();
  return d.norm();
}

void apply_fade(const StanceState& st, Eigen::VectorXd& q, double t) {
  const double u = (t - st.t_corr) / st.t_fade;
  if (u < 0 || u >= 1) return;
  const double h00 = 2 * u * u * u - 3 * u * u + 1, h10 = u * u * u - 2 * u * u + u;
  for (std::size_t j = 0; j < st.fade_dofs.size(); ++j) q[st.fade_dofs[j]] += h00 * st.corr[j] + h10 * st.t_fade * st.corr_rate[j];
}

void correct_stance_sample(const StanceLeg& leg, StanceState& st, const StanceSample& s, Eigen::VectorXd& q) {
  // In stance the foot rolls over: the sphere that touched down first keeps its place on the
  // floor (less the slip its friction needs) until a sphere further forward has come below it;
  // from then on that one keeps its place. Where, after mid-stance, the leg cannot reach the
  // held point any more (the knee and ankle at their limits), the foot lets go: the joint
  // corrections fade out from there; the template's force there is not the contact model's.
  const Eigen::VectorXd q_raw = q;
  if (!st.released) {
    Eigen::VectorXd qt = q;
    place(leg, qt, st.held, st.held_x, st.last_ty);
    if (s.tau > 0.5 * s.tc && misses(leg, st, qt)) let_go(st, s, q_raw, q);
  } else {
    let_go(st, s, q_raw, q);
  }
  if (st.released) return;
  place(leg, q, st.held, st.held_x, st.last_ty);
  roll_over(leg, st, q);
  const Eigen::VectorXd q_free = q;
  solve_held(leg, st, s, q_free, q);
  if (hold_on_heaviest_forward(leg, st, s, q)) solve_held(leg, st, s, q_free, q);
  if (s.tau > 0.5 * s.tc && (misses(leg, st, q) || joint_jumps(leg, s.qprev, q))) let_go(st, s, q_raw, q);
  if (!st.released) record_stance_sample(leg, st, s, q);
}

}  // namespace sprintsim::synth
