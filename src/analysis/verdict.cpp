#include "sprintsim/analysis/verdict.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace sprintsim::analysis {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
}  // namespace

bool TrialVerdict::passed() const {
  for (const auto& c : checks)
    if (!c.passed) return false;
  return true;
}

std::string TrialVerdict::text() const {
  if (passed()) return "tracks the data";
  std::string out = "does not track the data:";
  bool first = true;
  for (const auto& c : checks)
    if (!c.passed) {
      out += (first ? " " : "; ") + c.detail;
      first = false;
    }
  return out;
}

std::pair<double, double> simulated_events(const problem::TrialSolution& s, double threshold) {
  const Eigen::Index M = s.time.size();
  double on = kNaN, off = kNaN;
  if (M < 2 || s.grf_force.rows() != M) return {on, off};
  const auto fy = s.grf_force.col(1);
  auto crossing = [&](Eigen::Index i) {  // between mesh points i and i + 1
    const double a = fy[i] - threshold, b = fy[i + 1] - threshold;
    const double f = a == b ? 0.0 : a / (a - b);
    return s.time[i] + f * (s.time[i + 1] - s.time[i]);
  };
  for (Eigen::Index i = 0; i + 1 < M && std::isnan(on); ++i)
    if (fy[i] < threshold && fy[i + 1] >= threshold) on = crossing(i);
  if (std::isnan(on) && fy[0] >= threshold) on = s.time[0];
  for (Eigen::Index i = M - 1; i-- > 0 && std::isnan(off);)
    if (fy[i] >= threshold && fy[i + 1] < threshold) off = crossing(i);
  if (std::isnan(off) && fy[M - 1] >= threshold) off = s.time[M - 1];
  return {on, off};
}

TrialVerdict judge_trial(const problem::TrackingProblem& P, const Eigen::VectorXd& x, int trial,
                         const problem::TrialSolution& s, const TrialRmsd& rmsd, double data_dt,
                         const std::vector<std::string>& muscle_names, const VerdictLimits& L) {
  TrialVerdict v;
  v.trial = s.name;
  const auto& tr = P.trials()[static_cast<size_t>(trial)];
  // Vertical GRF (only when the window holds a stance).
  const bool stance = tr.takeoff > tr.touchdown && tr.touchdown < tr.tf && tr.takeoff > tr.t0;
  if (stance) {
    VerdictCheck c{"vertical_grf", rmsd.vertical_grf_percent, L.vertical_grf_percent, true, ""};
    c.passed = rmsd.vertical_grf_percent < L.vertical_grf_percent;
    c.detail = std::isnan(c.value)
                   ? "vertical GRF not compared: the measured force stays below 1 % of body weight at every mesh "
                     "point (too few intervals for the stance)"
                   : "vertical GRF " + fixed(c.value, 1) + " % RMSD (limit " + fixed(c.limit, 0) + " %)";
    v.checks.push_back(c);
    // Touchdown and take-off within a sample (the data's or the mesh's, whichever is coarser).
    const double h = (tr.tf - tr.t0) / tr.intervals, tol = std::max(h, data_dt) + 1e-9;
    const auto [on, off] = simulated_events(s, L.event_threshold_n);
    auto event = [&](const char* name, double sim, double measured, bool inside) {
      if (!inside) return;  // the measured event lies outside the window
      VerdictCheck e{name, std::isnan(sim) ? kNaN : sim - measured, tol, true, ""};
      e.passed = !std::isnan(sim) && std::abs(sim - measured) <= tol;
      e.detail = std::string(name) + (std::isnan(sim) ? " never reached by the simulated GRF"
                                                       : " " + fixed(1e3 * (sim - measured), 1) + " ms from the measured") +
                 " (limit ±" + fixed(1e3 * tol, 1) + " ms)";
      v.checks.push_back(e);
    };
    event("touchdown", on, tr.touchdown, tr.touchdown > tr.t0 && tr.touchdown < tr.tf);
    event("takeoff", off, tr.takeoff, tr.takeoff > tr.t0 && tr.takeoff < tr.tf);
  }
  {
    const double ll = rmsd.category("lower_limb_angles_deg");
    if (!std::isnan(ll)) {
      VerdictCheck c{"lower_limb_angles", ll, L.lower_limb_angles_deg, ll < L.lower_limb_angles_deg, ""};
      c.detail = "lower-limb angles " + fixed(ll, 2) + " deg RMSD (limit " + fixed(c.limit, 1) + " deg)";
      v.checks.push_back(c);
    }
  }
  // Contact parameters on a bound: the calibration pushed the model as far as it was let.
  {
    Eigen::VectorXd xl, xu, gl, gu;
    P.bounds(xl, xu, gl, gu);
    const auto names = P.parameter_names();
    std::vector<std::string> on_bound;
    for (const auto& n : names) {
      if (n.rfind("foot_contact.", 0) != 0) continue;
      const int j = P.layout().variable("parameters", "", 0, n);
      const double range = xu[j] - xl[j], tol = L.bound_fraction * range;
      if (range > 0 && (x[j] - xl[j] <= tol || xu[j] - x[j] <= tol))
        on_bound.push_back(n + (xu[j] - x[j] <= tol ? " at its upper bound" : " at its lower bound"));
    }
    VerdictCheck c{"contact_bounds", static_cast<double>(on_bound.size()), 0, on_bound.empty(), ""};
    c.detail = std::to_string(on_bound.size()) + " contact parameter" + (on_bound.size() == 1 ? "" : "s") + " on a bound";
    for (size_t k = 0; k < on_bound.size() && k < 3; ++k) c.detail += (k ? ", " : " (") + on_bound[k];
    if (!on_bound.empty()) c.detail += on_bound.size() > 3 ? ", ...)" : ")";
    v.checks.push_back(c);
  }
  // Muscles at full activation: the model cannot make the moment the data demand.
  if (s.activation.cols() > 0) {
    const double upper = P.options().activation_upper;
    std::vector<std::string> full;
    for (Eigen::Index m = 0; m < s.activation.cols(); ++m)
      if (s.activation.col(m).maxCoeff() >= upper - L.activation_margin)
        full.push_back(static_cast<size_t>(m) < muscle_names.size() ? muscle_names[static_cast<size_t>(m)] : std::to_string(m));
    VerdictCheck c{"activations", static_cast<double>(full.size()), 0, full.empty(), ""};
    c.detail = std::to_string(full.size()) + " MTU" + (full.size() == 1 ? "" : "s") + " at full activation";
    for (size_t k = 0; k < full.size() && k < 3; ++k) c.detail += (k ? ", " : " (") + full[k];
    if (!full.empty()) c.detail += full.size() > 3 ? ", ...)" : ")";
    v.checks.push_back(c);
  }
  return v;
}

}  // namespace sprintsim::analysis
