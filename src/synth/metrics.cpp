// Metrics of a synthetic trial's truth (before the lab's noise) and the published ranges they
// are checked against (docs/synthetic.md §3, §5).
#include "sprintsim/synth/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "synth_internal.hpp"

namespace sprintsim::synth {

Contacts find_contacts(const Eigen::Ref<const Eigen::VectorXd>& fy, double threshold) {
  Contacts c;
  for (Eigen::Index i = 0; i < fy.size(); ++i) {
    const bool on = fy[i] >= threshold;
    if (on && (i == 0 || fy[i - 1] < threshold)) ++c.count;
    if (on && c.count == 1) c.last = i, c.first = c.first < 0 ? i : c.first;
  }
  return c;
}

namespace {

/// The flight time the truth's take-off gives (the window holds only part of each flight): its
/// centre of mass, leaving the ground with the truth's velocity, falls back to the height it
/// had at touchdown (a steady stride), t_f = (v_y + √(v_y² + 2 g (y_to − y_td)))/g
/// (docs/theory.md eq. 124a); with the COM's vertical rates at touchdown and take-off.
void calc_flight(const TruthSolution& s, double t_td, double t_to, SynthResult& res) {
  auto com_at = [&](double t) {
    Eigen::VectorXd q, v;
    truth_state_at(s, std::clamp(t, s.w0, s.w1), q, v);
    return s.mb.calc_com(q);
  };
  const double e = 1e-4;
  const double vy = (com_at(t_to + e).y() - com_at(t_to - e).y()) / (2 * e);
  res.com_rate_takeoff = vy;
  res.com_rate_touchdown = (com_at(t_td + e).y() - com_at(t_td - e).y()) / (2 * e);
  const double disc = vy * vy + 2 * kG * (com_at(t_to).y() - com_at(t_td).y());
  if (disc >= 0) res.flight_time = std::max(0.0, (vy + std::sqrt(disc)) / kG);  // 0: it never comes back up
}

/// The metrics outside the phase's published ranges, and a truth of more than one contact.
void check_ranges(const SprintPhase& ph, SynthResult& res) {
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
}

}  // namespace

void calc_truth_metrics(const TruthSolution& s, const LabRecord& kinematics, const LabRecord& grf, const SprintPhase& ph,
                        double mass, double grf_time_offset, SynthResult& res) {
  // A contact is a run of samples loaded to 20 N or more (the lab's event threshold); contact
  // time, take-off and flight are those of the first one, and a truth with more than one is not
  // a trial of one stance (not in range).
  const Eigen::MatrixXd& fg_true = grf.truth;
  const Eigen::VectorXd& tg = grf.time;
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
  res.flight_time = 0;
  if (first >= 0) calc_flight(s, tg[first] - grf_time_offset, tg[last] - grf_time_offset, res);
  const int ix = s.mb.spec().find_coordinate("pelvis_tx");
  const Eigen::MatrixXd& qk_true = kinematics.truth;
  const Eigen::VectorXd& tk = kinematics.time;
  res.speed = ix >= 0 ? (qk_true(qk_true.rows() - 1, ix) - qk_true(0, ix)) / (tk[tk.size() - 1] - tk[0]) : 0.0;
  res.step_length = res.speed * (res.contact_time + res.flight_time);
  check_ranges(ph, res);
}

}  // namespace sprintsim::synth
