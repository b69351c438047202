// Confirming a candidate by re-solves (docs/theory.md eqs. 164–164c) and again on a finer mesh
// (eq. 165a).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "internal.hpp"

namespace sprintsim::diagnosis {

MeshVerdict mesh_verdict(double null_value, double coarse, double fine, int factor, double fine_half_width,
                         bool accepted_on_fine) {
  if (factor < 2) throw std::invalid_argument("mesh_verdict: the finer mesh must have at least twice the intervals");
  MeshVerdict v;
  v.extrapolated = fine + (fine - coarse) / (factor - 1);
  const double d = v.extrapolated - null_value;
  v.persists = accepted_on_fine && std::isfinite(d) && std::isfinite(fine_half_width) && d * (fine - null_value) > 0 &&
               std::abs(d) > fine_half_width;
  return v;
}

namespace detail {

/// Confirms candidate c on level L (docs/theory.md eqs. 163–164c): re-solves from p, secant steps
/// on V'(p) = 0 from the point (p_prev, s_prev) and curvature h; the null return from the best
/// re-solve; the estimate, its interval and the acceptance rules. Fills cr's confirmation fields.
void confirm(const Level& L, const Candidate& c, double p, double p_prev, double s_prev, double h, const Context& X,
             CandidateResult& cr, BetterReference* better) {
  std::ostream* log = X.o.progress;
  double best = L.V0, best_fit = L.fit;
  std::vector<WhereCell> best_where = L.where;
  std::string best_folder;
  bool converged_any = false;
  for (int k = 1; k <= X.o.resolves; ++k) {
    study::Study sk = L.pinned;
    c.apply(sk, p);
    const std::string folder = L.dir + "/" + c.name + "_" + std::to_string(k);
    if (log) *log << "diagnose: re-solve " << k << " of " << c.name << " at " << fmt(p) << " " << c.unit << " ... " << std::flush;
    const auto rr = run(sk, folder, X);
    const auto sp = solved_point(sk, rr, X.scratch, X.td, X.to);
    const double slope = slope_at(L.pinned, c, p, sp.x, sp.lambda, X.scratch);
    if (log) *log << rr.status << ", objective " << fmt(rr.objective, 6) << ", slope " << fmt(slope) << "\n";
    cr.resolved = true;
    cr.resolved_values.push_back(p);
    cr.resolved_objectives.push_back(rr.objective);
    cr.resolved_slopes.push_back(slope);
    if (!rr.converged) {  // its point does not enter the estimate
      cr.note = "a re-solve did not converge (" + rr.status + "): " + folder;
      break;
    }
    converged_any = true;
    if (rr.objective < best) {
      best = rr.objective;
      best_where = sp.where;
      best_folder = folder;
      best_fit = sp.fit;
    }
    // The secant step on V'(p) = 0 (the curvature between the last two points).
    if (p != p_prev && slope != s_prev) h = (slope - s_prev) / (p - p_prev);
    const double next = std::isfinite(h) && h > 0 ? std::clamp(p - slope / h, c.lower, c.upper) : p;
    p_prev = p;
    s_prev = slope;
    if (std::abs(next - p) <= 1e-6 * (c.upper - c.lower)) break;
    p = next;
  }
  // The estimate from the last converged re-solve (p_prev, s_prev hold it).
  cr.estimate = !converged_any ? kNaN : std::isfinite(h) && h > 0 ? std::clamp(p_prev - s_prev / h, c.lower, c.upper) : p_prev;
  // The null return: the best re-solve's solution re-solved with the effect back at its null
  // value. A re-solve may have left the reference's basin for a better optimum that the null
  // model reaches as well (a multimodal tracking problem); the effect's own gain is measured
  // within the basin it found (docs/diagnosis.md, "The null return").
  double ref_objective = L.V0, ref_fit = L.fit;
  bool null_return_failed = false;
  std::vector<WhereCell> ref_where = L.where;
  if (!best_folder.empty()) {
    study::Study s0 = L.pinned;
    s0.warm_start = {solution_file(best_folder)};
    const std::string folder = L.dir + "/" + c.name + "_null_return";
    if (log) *log << "diagnose: null return of " << c.name << " from its best re-solve ... " << std::flush;
    const auto rz = run(s0, folder, X);
    if (log) *log << rz.status << ", objective " << fmt(rz.objective, 6) << "\n";
    null_return_failed = !rz.converged;
    if (rz.converged) {
      cr.null_return_objective = rz.objective;
      if (better && rz.objective < better->objective) *better = {folder, rz.objective};
      ref_objective = std::min(L.V0, rz.objective);
      if (rz.objective < L.V0) {
        const auto sz = solved_point(s0, rz, X.scratch, X.td, X.to);
        ref_where = sz.where;
        ref_fit = sz.fit;
      }
    }
  }
  cr.folder = best_folder;
  cr.objective_decrease = converged_any ? ref_objective - best : kNaN;  // no converged re-solve: unknown
  cr.fit_decrease = converged_any ? ref_fit - best_fit : kNaN;
  cr.reference_relative = mean_relative(ref_where);
  cr.relative = mean_relative(best_where);
  cr.gap_closure = gap_closure(cr, kNaN);
  // The interval: where the quadratic model stays within τ of its minimum (eq. 164).
  const double half = std::isfinite(h) && h > 0 ? std::sqrt(2 * L.tau / h) : kNaN;
  cr.interval_low = cr.estimate - half;
  cr.interval_high = cr.estimate + half;
  cr.identifiable = std::isfinite(half) && 2 * half < 0.5 * (c.upper - c.lower);
  const double span = c.upper - c.lower;
  const bool at_bound = std::abs(cr.estimate - c.lower) <= 1e-9 * span || std::abs(cr.estimate - c.upper) <= 1e-9 * span;
  const bool fits = cr.fit_decrease >= X.o.null_threshold * ref_fit && !null_return_failed && converged_any;
  cr.accepted = cr.identifiable && !at_bound && cr.objective_decrease >= L.tau && fits && std::abs(cr.estimate - c.null_value) > half;
  if (!converged_any || null_return_failed) {
    if (cr.note.empty()) cr.note = "the null return did not converge: the gain cannot be told from a change of basin";
  } else if (!cr.identifiable)
    cr.note = "not identifiable from this trial (the objective changes by less than the null threshold across half its range)";
  else if (at_bound)
    cr.note = "the estimate is at the bound of the plausible range: not an estimate of this effect";
  else if (!fits && cr.objective_decrease >= L.tau)
    cr.note = "the objective falls but the fit to the measured kinematics and GRF does not (by less than the null "
              "threshold): the effect changes the effort or the model's own moments, not the fit";
}

/// The mesh check of the accepted candidates (docs/theory.md eq. 165a): the reference and each
/// accepted candidate confirmed again on a mesh `factor` times finer, warm-started from the
/// study's mesh. An effect stays accepted when it is accepted there too and its estimate
/// extrapolated to h → 0 (a first-order discretisation error) still lies off the null value by
/// more than the finer mesh's interval.
void mesh_check(const Level& coarse, const std::vector<Candidate>& registry, DiagnoseResult& R, Context& X,
                nlohmann::ordered_json& J) {
  const DiagnoseOptions& o = X.o;
  std::ostream* log = o.progress;
  study::Study fine = coarse.pinned;
  for (auto& t : fine.trials) t.intervals *= o.mesh_check;
  const int intervals = fine.trials.front().intervals;
  if (log) *log << "diagnose: the mesh check on " << intervals << " intervals\n";
  Level F;
  const std::string dir = o.output + "/mesh_check";
  const auto ref = reference(fine, solution_file(coarse.dir + "/null"), dir, X, F);
  J["mesh_check"] = {{"factor", o.mesh_check}, {"intervals", intervals},
                     {"reference", {{"folder", dir + "/null"}, {"converged", ref.converged}, {"objective", ref.objective}}}};
  for (auto& cr : R.candidates) {
    if (!cr.accepted) continue;
    const auto& c = *std::find_if(registry.begin(), registry.end(),
                                  [&](const Candidate& k) { return k.name == cr.effect + "." + cr.parameter; });
    cr.mesh.done = true;
    cr.mesh.intervals = intervals;
    cr.mesh.reference = dir + "/null";
    if (!ref.converged) {
      cr.accepted = false;
      cr.mesh.note = "the finer mesh's reference did not converge (" + ref.status + "): the effect is not confirmed";
      cr.note = cr.mesh.note;
      continue;
    }
    const double s0 = slope_at(F.pinned, c, c.null_value, F.x, F.lambda, X.scratch);
    CandidateResult fr;
    confirm(F, c, cr.estimate, c.null_value, s0, cr.prediction.curvature, X, fr, nullptr);
    cr.mesh.estimate = fr.estimate;
    cr.mesh.interval_low = fr.interval_low;
    cr.mesh.interval_high = fr.interval_high;
    cr.mesh.objective_decrease = fr.objective_decrease;
    cr.mesh.fit_decrease = fr.fit_decrease;
    cr.mesh.accepted_there = fr.accepted;
    const auto mv = mesh_verdict(c.null_value, cr.estimate, fr.estimate, o.mesh_check,
                                 0.5 * (fr.interval_high - fr.interval_low), fr.accepted);
    cr.mesh.extrapolated = mv.extrapolated;
    const bool persists = mv.persists;
    if (!persists) {
      cr.accepted = false;
      cr.mesh.note = !fr.accepted ? "not accepted on the finer mesh" + (fr.note.empty() ? "" : " (" + fr.note + ")")
                                  : "its estimate moves toward the null value as the mesh is refined (" + fmt(cr.estimate) +
                                        " → " + fmt(fr.estimate) + ", extrapolated " + fmt(cr.mesh.extrapolated) +
                                        "): a discretisation error, not an effect";
      cr.note = "not confirmed on " + std::to_string(intervals) + " intervals: " + cr.mesh.note;
    }
    if (log)
      *log << "diagnose: " << c.name << " on " << intervals << " intervals: estimate " << fmt(fr.estimate) << ", extrapolated "
           << fmt(cr.mesh.extrapolated) << ", decrease " << fmt(fr.objective_decrease) << ": "
           << (persists ? "confirmed" : "not confirmed") << "\n";
  }
}

}  // namespace detail
}  // namespace sprintsim::diagnosis
