// The template of one right stance with the flights about it (docs/synthetic.md §1): keyframe
// poses on the COM path of the template GRF, the stance leg corrected so that the contact model
// carries that GRF, and the pelvis-tilt offset that makes up for the keyframe limbs' angular
// momentum (docs/theory.md eq. 121a), found in rounds, each building the template again.
#include <algorithm>
#include <cmath>
#include <iomanip>

#include "sprintsim/core/interpolate.hpp"
#include "synth_internal.hpp"

namespace sprintsim::synth {
namespace {

// Rounds of the template's tilt offset and the fraction of each round's correction applied
// (eq. 121a; full steps overshoot at the kinks of touchdown and take-off).
constexpr int kTiltRounds = 8;
constexpr double kTiltRelax = 0.6;

/// The keyframe poses on the template's sample grid, with the pelvis-tilt offset so far.
struct TemplatePoses {
  const model::Multibody& mb;
  const SprintPhase& ph;
  const StepTiming& T;
  LegTemplate right, left;
  Eigen::VectorXd sample_time;  ///< [s] every per-th COM path sample
  Eigen::VectorXd tilt;         ///< [rad] the offset of the pelvis tilt at the samples
  int itilt;                    ///< pelvis_tilt (−1: none)
};

Eigen::VectorXd pose_at(const TemplatePoses& P, double t) {
  Eigen::VectorXd q = template_pose(P.mb, P.ph, P.T, P.right, P.left, t);
  if (P.itilt >= 0) q[P.itilt] += interpolate_linear(P.sample_time, P.tilt, t);
  return q;
}

/// One round's poses into out.time and out.q: the pelvis where it puts the COM of each pose on
/// the COM path (the stance foot's lowest sphere 2 mm into the floor at touchdown), the stance
/// leg corrected. Returns the stance's record (held points, centre of pressure, release).
StanceState build_poses(const TemplatePoses& P, const StanceLeg& leg, const ComPath& path, int per, TemplateSeries& out) {
  const auto& mb = P.mb;
  const auto& spec = mb.spec();
  const auto nt = P.sample_time.size();
  const Eigen::VectorXd q_td = pose_at(P, kTouchdown);
  Eigen::Vector3d low;
  const double y0 = -sphere_bottom(mb, q_td, leg.layout, &low) - 0.002;
  StanceState st = start_stance(leg, q_td, P.T);
  const Eigen::Vector3d com_td = mb.calc_com(q_td);  // pelvis at the origin
  const int ix = spec.find_coordinate("pelvis_tx"), iy = spec.find_coordinate("pelvis_ty"),
            iz = spec.find_coordinate("pelvis_tz");
  const double m = total_mass(spec);
  out.time.resize(nt);
  out.q.resize(nt, mb.nq());
  for (Eigen::Index k = 0; k < nt; ++k) {
    const Eigen::Index i = k * per;
    out.time[k] = path.time[i];
    const Eigen::VectorXd q_template = pose_at(P, out.time[k]);
    Eigen::VectorXd q = q_template;
    // The pelvis follows the COM path less the limbs' shift of the COM.
    const Eigen::Vector3d shift = mb.calc_com(q) - com_td;
    if (ix >= 0) q[ix] = kStartX + path.pos(i, 0) - shift.x();
    if (iy >= 0) q[iy] = y0 + path.pos(i, 1) - shift.y();
    if (iz >= 0) q[iz] = path.pos(i, 2) - shift.z();
    // Where the whole body's centre of mass must be; the pelvis puts it back there after the
    // stance leg's correction, so that the template's COM accelerations are its GRF's.
    const ComTarget com{mb, ix, iy, iz, mb.calc_com(q)};
    const double tau = out.time[k] - kTouchdown;
    if (leg.hip >= 0 && leg.knee >= 0) {
      if (tau <= 0) {
        st.held_x = mb.calc_station_position(q, st.first.body, st.first.point).x();
      } else if (tau < P.T.tc) {
        const StanceSample s{com, m * grf_per_mass(P.ph, P.T, tau), out.time[k], tau, P.T.tc,
                             out.q.row(k - 1).transpose(), q_template};
        correct_stance_sample(leg, st, s, q);
      } else if (out.time[k] < st.t_corr + st.t_fade) {
        // The joint angles' correction fades out (the angles, not the foot's position: fading
        // the position makes the leg jump between its limits where the correction is large),
        // and the pelvis puts the COM back on its path.
        apply_fade(st, q, out.time[k]);
        follow_com(com, q);
      }
    }
    out.q.row(k) = q.transpose();
  }
  return st;
}

/// The pelvis-tilt row of the template's inverse dynamics: the moment about the pelvis's tilt
/// axis that the motion needs beyond the GRF's, the rate at which its angular momentum misses.
Eigen::VectorXd calc_tilt_miss(const model::Multibody& mb, const TemplateSeries& out, int per, double hs, int itilt) {
  const auto& spec = mb.spec();
  const auto nt = out.time.size();
  Eigen::VectorXd miss = Eigen::VectorXd::Zero(nt);
  if (itilt < 0) return miss;
  const int calcn = spec.find_body("calcn_r");
  const int foot = calcn >= 0 ? calcn : spec.find_body("foot_r");
  for (Eigen::Index k = 1; k + 1 < nt; ++k) {
    const Eigen::VectorXd q = out.q.row(k).transpose(), qp = out.q.row(k + 1).transpose(),
                          qm = out.q.row(k - 1).transpose();
    std::vector<model::ExternalLoad> loads;
    const Eigen::RowVectorXd g = out.grf.row(k * per);
    if (foot >= 0 && g[1] > 0)
      loads.push_back({foot, Eigen::Vector3d(g[3], g[4], g[5]), Eigen::Vector3d(g[0], g[1], g[2]), Eigen::Vector3d::Zero()});
    miss[k] = mb.calc_inverse_dynamics(q, (qp - qm) / (2 * hs), (qp - 2 * q + qm) / (hs * hs), loads)[itilt];
  }
  return miss;
}

/// The RMS of the miss over the truth window (stance ± min(80 ms, 0.9 t_f)) less 6 ms about
/// touchdown and take-off, where the stance correction starts and ends with a kink.
double window_rms(const Eigen::VectorXd& sample_time, const Eigen::VectorXd& miss, const StepTiming& T) {
  const double margin = std::min(0.08, 0.9 * T.tf);
  double rms = 0;
  int nw = 0;
  for (Eigen::Index k = 0; k < sample_time.size(); ++k) {
    const double tt = sample_time[k];
    if (tt > kTouchdown - margin && tt < kTouchdown + T.tc + margin && std::abs(tt - kTouchdown) > 0.006 &&
        std::abs(tt - kTouchdown - T.tc) > 0.006)
      rms += miss[k] * miss[k], ++nw;
  }
  return std::sqrt(rms / std::max(nw, 1));
}

/// The offset's rate: the missing angular momentum ΔH(t) = ∫ miss dt taken out by turning the
/// whole body about its COM, ω = −(ΔH − C)/I_c, with C such that the offset is zero at both
/// ends of the flights and the stance (the template's tilt outside them unchanged; eq. 121a).
void update_tilt(const TemplatePoses& P, const TemplateSeries& out, const Eigen::VectorXd& miss, double hs,
                 Eigen::VectorXd& tilt) {
  const auto& mb = P.mb;
  const auto& spec = mb.spec();
  const auto& sample_time = P.sample_time;
  const auto nt = sample_time.size();
  const int ix = spec.find_coordinate("pelvis_tx"), iy = spec.find_coordinate("pelvis_ty");
  const double m = total_mass(spec);
  const double t0 = kTouchdown - P.T.tf, t1 = kTouchdown + P.T.tc + P.T.tf;
  Eigen::VectorXd dH = Eigen::VectorXd::Zero(nt), inv_i = Eigen::VectorXd::Zero(nt);
  double sum_hi = 0, sum_i = 0;
  for (Eigen::Index k = 0; k < nt; ++k) {
    if (!(sample_time[k] >= t0 && sample_time[k] <= t1)) continue;
    if (k > 0 && sample_time[k - 1] >= t0) dH[k] = dH[k - 1] + 0.5 * hs * (miss[k - 1] + miss[k]);
    const Eigen::VectorXd q = out.q.row(k).transpose();
    const Eigen::Vector3d c = mb.calc_com(q), o(ix >= 0 ? q[ix] : 0, iy >= 0 ? q[iy] : 0, 0);
    const Eigen::Vector2d r((c - o).x(), (c - o).y());  // the COM from the pelvis origin, sagittal
    const double ic = mb.calc_mass_matrix(q)(P.itilt, P.itilt) - m * r.squaredNorm();
    inv_i[k] = 1.0 / std::max(ic, 1e-3);
    sum_hi += dH[k] * inv_i[k], sum_i += inv_i[k];
  }
  const double C = sum_i > 0 ? sum_hi / sum_i : 0.0;
  double offset = 0, w_prev = 0;
  bool inside = false;
  for (Eigen::Index k = 0; k < nt; ++k) {
    if (!(sample_time[k] >= t0 && sample_time[k] <= t1)) continue;
    const double w = -(dH[k] - C) * inv_i[k];
    if (inside) offset += 0.5 * hs * (w_prev + w);
    tilt[k] += kTiltRelax * offset;
    w_prev = w, inside = true;
  }
}

/// The stance geometry: where the ball of the foot is under the hip at touchdown, how far the
/// hip travels over the stance and how far the straight leg reaches (docs/synthetic.md §1).
void log_stance_geometry(const StanceLeg& leg, const Anchor& first, const TemplateSeries& out, const StepTiming& T,
                         std::ostream& log) {
  const auto& mb = leg.mb;
  const auto& spec = mb.spec();
  const int femur = spec.find_body("femur_r");
  if (femur < 0 || first.body < 0 || leg.hip < 0 || leg.knee < 0) return;
  const auto fb = static_cast<std::size_t>(femur);
  auto row = [&](double t) {
    const auto kk = static_cast<Eigen::Index>(std::lround((t - out.time[0]) * kTemplateRate));
    return Eigen::VectorXd(out.q.row(std::clamp<Eigen::Index>(kk, 0, out.q.rows() - 1)).transpose());
  };
  const Eigen::VectorXd qa = row(kTouchdown), qb = row(kTouchdown + T.tc);
  const Eigen::Vector3d hip_td = mb.calc_body_poses(qa)[fb].p, hip_to = mb.calc_body_poses(qb)[fb].p;
  const Eigen::Vector3d ball = mb.calc_station_position(qa, first.body, first.point);
  Eigen::VectorXd qs = mb.default_q();
  qs[leg.knee] = -3 * kDeg;
  if (leg.ankle >= 0) qs[leg.ankle] = -30 * kDeg;
  const double reach = (mb.calc_body_poses(qs)[fb].p - mb.calc_station_position(qs, first.body, first.point)).norm();
  const double h_to = hip_to.y() - ball.y();
  log << "  template: at touchdown the ball is " << std::setprecision(3) << ball.x() - hip_td.x()
      << " m ahead of the hip, the hip " << hip_td.y() - ball.y() << " m above it; the hip travels "
      << hip_to.x() - hip_td.x() << " m over the stance; at take-off the ball " << hip_to.x() - ball.x()
      << " m behind the hip, the leg (knee 3 deg, ankle 30 deg plantarflexed) reaches "
      << std::sqrt(std::max(0.0, reach * reach - h_to * h_to)) << " m\n";
  const int tibia = spec.find_body("tibia_r");
  if (tibia >= 0) {
    const Eigen::Vector3d knee_td = mb.calc_body_poses(qa)[static_cast<std::size_t>(tibia)].p, d = knee_td - hip_td;
    log << "  template: at touchdown the thigh is " << std::setprecision(1) << std::atan2(d.x(), -d.y()) / kDeg
        << " deg forward of the vertical, the knee at " << qa[leg.knee] / kDeg << " deg\n";
  }
}

/// The last round's report: the pelvis-tilt row after the rounds kept, the poses' contact force
/// against the template's, the release, the stance geometry.
void log_result(const StanceLeg& leg, const StanceState& st, const TemplateSeries& out, const StepTiming& T, double rms,
                int best_rounds, int rounds, std::ostream& log) {
  if (rounds > 0) log << ", " << rms << " N m with " << best_rounds << " of " << rounds << " rounds of the tilt offset kept";
  log << "\n";
  if (st.stance_samples > 0)
    log << "  template: the stance poses' contact force is " << std::setprecision(3) << st.carried / st.stance_samples
        << " of the template's vertical force\n";
  if (st.released)
    log << "  template: the stance leg cannot reach its held point over the last " << std::setprecision(1)
        << 1000 * (T.tc - st.released_at) << " ms of the stance (joint corrections held, then faded)\n";
  log_stance_geometry(leg, st.first, out, T, log);
}

}  // namespace

TemplateSeries make_template(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                             const contact::FootLayout& layout, double duration, double mtp_stiffness, std::ostream* log) {
  const double s = T.tc / T.stride;
  const double sweep = find_stance_sweep(mb, ph, T, layout, log);
  TemplateSeries out;
  const ComPath path = integrate_com_path(ph, T, duration);
  out.grf_time = path.time;
  const int ng = static_cast<int>(path.time.size());
  const int per = static_cast<int>(std::lround(kGrfRate / kTemplateRate));
  const int nt = (ng - 1) / per + 1;  // template samples on every per-th GRF sample
  TemplatePoses P{mb, ph, T, leg_template(ph, s, sweep), leg_template(ph, s, 1.0), Eigen::VectorXd(nt),
                  Eigen::VectorXd::Zero(nt), mb.spec().find_coordinate("pelvis_tilt")};
  for (int k = 0; k < nt; ++k) P.sample_time[k] = out.grf_time[k * per];
  const double hs = P.sample_time[1] - P.sample_time[0];
  const StanceLeg leg = make_stance_leg(mb, layout, mtp_stiffness, hs);
  const int rounds = P.itilt >= 0 ? kTiltRounds : 0;
  double best_rms = 1e300;
  Eigen::VectorXd best_tilt = P.tilt;
  bool settled = false;
  int best_rounds = 0;
  for (int round = 0;; ++round) {
    const StanceState st = build_poses(P, leg, path, per, out);
    out.grf = make_template_grf(mb, ph, T, path, out, leg.has_toes, st.cop);
    const Eigen::VectorXd miss = calc_tilt_miss(mb, out, per, hs, P.itilt);
    const double rms = window_rms(P.sample_time, miss, T);
    if (log && round == 0) *log << "  template: pelvis-tilt moment missing " << std::setprecision(0) << rms << " N m RMS";
    // A round that made it worse is taken back (where the stance leg cannot reach its sphere,
    // the row's spikes do not settle), and the template built once more with the offset before it.
    if (!settled && round > 0 && rms > best_rms) {
      P.tilt = best_tilt, settled = true;
      continue;
    }
    if (!settled) best_rms = rms, best_tilt = P.tilt, best_rounds = round;
    if (round >= rounds || settled) {
      if (log) log_result(leg, st, out, T, rms, best_rounds, rounds, *log);
      break;
    }
    update_tilt(P, out, miss, hs, P.tilt);
  }
  return out;
}

}  // namespace sprintsim::synth
