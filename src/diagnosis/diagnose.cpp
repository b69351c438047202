// The diagnosis of one study (docs/diagnosis.md): the baseline track, where it misses the data,
// every candidate's predicted effect from the baseline's KKT point, re-solves of the top ones
// with secant steps on V'(p) = 0, acceptance against the null threshold; diagnosis.json and .md.
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/output_guard.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/diagnosis/diagnosis.hpp"
#include "sprintsim/model/coordinate_groups.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"

namespace sprintsim::diagnosis {
namespace fs = std::filesystem;
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::pair<std::string, std::string> split_name(const std::string& name) {
  const auto dot = name.find('.');
  return {name.substr(0, dot), name.substr(dot + 1)};
}

/// Mean over the where-table's cells of RMSD / range: one number for "how far from the data".
double mean_relative(const std::vector<WhereCell>& cells) {
  double s = 0;
  int n = 0;
  for (const auto& c : cells)
    if (std::isfinite(c.relative)) s += c.relative, ++n;
  return n ? s / n : 0.0;
}

struct SolvedPoint {
  Eigen::VectorXd x, lambda;
  std::vector<WhereCell> where;
  double fit = 0;  ///< the data terms of the objective alone (eq. 164c)
  WrenchSummary wrench;  ///< the pelvis residuals by phase (the probe's wrench when it frees them)
};

/// The objective's data terms at x (eq. 164c): the kinematics and GRF tracking, without the
/// moment tracking (its targets are the model's own inverse dynamics), effort, reserves, controls,
/// COM, floor and step terms, which an effect can change without any change in the fit.
double data_fit(study::Study s, const Eigen::VectorXd& x, const std::string& scratch) {
  for (int k = 1; k < 5; ++k) s.options.weights.w[k] = 0;
  s.options.com_weight = s.options.grf_floor_weight = s.options.grf_step_weight = 0;
  study::RunOptions ro;
  const auto ps = study::prepare_study(s, study::StudyMode::Track, ro, scratch);
  return ps.problem->objective(x);
}

/// The inner x and λ of a run's solve, and its where-table, from the study it solved.
/// `td`, `to`: the phases' touchdown and take-off (the reference's, so that every where-table has
/// the same cells, also when a candidate moves the GRF record's events); NaN: the problem's own.
SolvedPoint solved_point(const study::Study& s, const study::RunResult& rr, const std::string& scratch,
                         double td = kNaN, double to = kNaN) {
  study::RunOptions ro;
  const auto ps = study::prepare_study(s, study::StudyMode::Track, ro, scratch);
  const auto& P = *ps.problem;
  if (rr.solve.x.size() != P.num_variables() || rr.solve.lambda.size() != P.num_constraints())
    throw std::logic_error("diagnosis: a re-solve's layout differs from its study's");
  const auto scaled = nlp::ScaledNlp::from_bounds(P, P.row_scale());
  SolvedPoint sp{scaled.to_inner(rr.solve.x), scaled.inner_multipliers(rr.solve.lambda), {}, 0, {}};
  const auto& spec = ps.model->spec();
  std::vector<std::string> names;
  std::vector<bool> tr;
  for (const auto& c : spec.coordinates) {
    names.push_back(c.name);
    tr.push_back(c.motion == model::MotionType::Translational);
  }
  const auto& t = P.trials().front();
  const auto groups = model::find_coordinate_groups(*ps.model);
  std::vector<bool> moment_tracked;
  for (size_t c = 0; c < names.size(); ++c)
    moment_tracked.push_back(!groups.mtp[c] && groups.group[c] != model::CoordinateGroup::PelvisRotation &&
                             groups.group[c] != model::CoordinateGroup::PelvisTranslation);
  const auto sol = P.solution(sp.x, 0);
  const double ptd = std::isnan(td) ? t.touchdown : td, pto = std::isnan(to) ? t.takeoff : to;
  sp.where = where_table(sol, ptd, pto, names, tr, moment_tracked);
  std::vector<std::string> root_names;
  std::vector<bool> root_tr;
  for (int c : spec.joints.front().coordinates) {
    root_names.push_back(names[static_cast<size_t>(c)]);
    root_tr.push_back(tr[static_cast<size_t>(c)]);
  }
  sp.wrench = wrench_summary(sol, ptd, pto, root_names, root_tr);
  sp.fit = data_fit(s, sp.x, scratch);
  return sp;
}

nlohmann::ordered_json to_json(const WhereCell& c) {
  return {{"channel", c.channel}, {"unit", c.unit}, {"phase", c.phase}, {"samples", c.samples},
          {"rmsd", c.rmsd}, {"relative", c.relative}};
}

nlohmann::ordered_json to_json(const CandidateResult& c) {
  auto num = [](double v) -> nlohmann::ordered_json { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  nlohmann::ordered_json j = {{"effect", c.effect},
                              {"parameter", c.parameter},
                              {"unit", c.unit},
                              {"rank", c.rank},
                              {"null_value", c.null_value},
                              {"range", {c.lower, c.upper}},
                              {"predicted_slope", num(c.prediction.slope)},
                              {"predicted_curvature", num(c.prediction.curvature)},
                              {"predicted_value", num(c.null_value + c.prediction.step)},
                              {"predicted_decrease", num(c.prediction.decrease)},
                              {"resolved", c.resolved}};
  if (c.resolved) {
    j["resolved_values"] = c.resolved_values;
    j["resolved_objectives"] = c.resolved_objectives;
    j["resolved_slopes"] = c.resolved_slopes;
    j["estimate"] = num(c.estimate);
    j["interval"] = {num(c.interval_low), num(c.interval_high)};
    j["identifiable"] = c.identifiable;
    j["null_return_objective"] = num(c.null_return_objective);
    j["objective_decrease"] = num(c.objective_decrease);
    j["fit_decrease"] = num(c.fit_decrease);
    j["gap_closure"] = num(c.gap_closure);
    j["folder"] = c.folder;
    j["reference_relative"] = num(c.reference_relative);
    j["relative"] = num(c.relative);
  }
  if (c.mesh.done) {
    j["mesh_check"] = {{"intervals", c.mesh.intervals},
                       {"estimate", num(c.mesh.estimate)},
                       {"interval", {num(c.mesh.interval_low), num(c.mesh.interval_high)}},
                       {"objective_decrease", num(c.mesh.objective_decrease)},
                       {"fit_decrease", num(c.mesh.fit_decrease)},
                       {"accepted_there", c.mesh.accepted_there},
                       {"extrapolated", num(c.mesh.extrapolated)},
                       {"reference", c.mesh.reference}};
    if (!c.mesh.note.empty()) j["mesh_check"]["note"] = c.mesh.note;
  }
  j["accepted"] = c.accepted;
  if (!c.note.empty()) j["note"] = c.note;
  return j;
}

std::string fmt(double v, int digits = 4) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

std::string markdown(const DiagnoseResult& r, const std::string& study_file) {
  std::ostringstream m;
  m << "# Gap diagnosis\n\nStudy: `" << study_file << "`. Reference objective (the baseline re-solved at the null values) " << fmt(r.baseline_objective, 6)
    << (r.baseline_converged ? " (converged)" : " (NOT converged)") << ".\n\n**Verdict: " << r.verdict << ".**\n\n"
    << "Wall time " << fmt(r.wall_seconds, 4) << " s, " << fmt(r.wall_seconds / r.baseline_seconds, 3) << "× the baseline track's "
    << fmt(r.baseline_seconds, 4) << " s (each step in diagnosis.json `timing`).\n\n";
  if (r.better_reference_objective < r.baseline_objective - r.null_threshold_objective)
    m << "**Warning**: the null model reaches objective " << fmt(r.better_reference_objective, 6) << " (`"
      << r.better_reference << "`), lower than the baseline's: the baseline is a poorer local optimum, and predictions "
      << "made at it may name the wrong effect. Diagnose again with `--baseline " << r.better_reference << "`.\n\n";
  m << "## Which effect\n\nPredicted from the baseline's KKT point (slope and curvature of the optimal objective, "
       "docs/theory.md eqs. 160–163), then confirmed by re-solving with the effect set.\n\n"
       "| rank | candidate | null | predicted value | predicted decrease | re-solved estimate | interval | "
       "objective decrease | fit decrease | gap closure | accepted |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.candidates) {
    m << "| " << c.rank << " | " << c.effect << "." << c.parameter << " [" << c.unit << "] | " << fmt(c.null_value) << " | "
      << fmt(c.null_value + c.prediction.step) << " | " << fmt(c.prediction.decrease) << " | ";
    if (c.resolved)
      m << fmt(c.estimate) << " | " << (c.identifiable ? "[" + fmt(c.interval_low) + ", " + fmt(c.interval_high) + "]" : "not identifiable")
        << " | " << fmt(c.objective_decrease) << " | " << fmt(c.fit_decrease) << " | " << fmt(c.gap_closure, 3) << " | ";
    else
      m << "– | – | – | – | – | ";
    m << (c.accepted ? "**yes**" : "no") << " |\n";
  }
  for (const auto& c : r.candidates)
    if (!c.note.empty()) m << "\n- " << c.effect << "." << c.parameter << ": " << c.note;
  bool checked = false;
  for (const auto& c : r.candidates) {
    if (!c.mesh.done) continue;
    if (!checked)
      m << "\n\n## Mesh check\n\nEvery effect accepted on the study's mesh, confirmed again on a finer one (docs/theory.md "
           "eq. 165a): a discretisation error moves toward the null value as the mesh is refined, an effect does not.\n\n"
           "| candidate | intervals | estimate there | interval | objective decrease | extrapolated (h → 0) | confirmed |\n"
           "|---|---|---|---|---|---|---|\n";
    checked = true;
    m << "| " << c.effect << "." << c.parameter << " | " << c.mesh.intervals << " | " << fmt(c.mesh.estimate) << " | ["
      << fmt(c.mesh.interval_low) << ", " << fmt(c.mesh.interval_high) << "] | " << fmt(c.mesh.objective_decrease) << " | "
      << fmt(c.mesh.extrapolated) << " | " << (c.accepted ? "**yes**" : "no") << " |\n";
  }
  m << "\n\n## Where\n\nRMSD per tracked channel and phase (mesh points), and relative to the channel's range "
       "over the window; the 15 largest relative cells:\n\n| channel | phase | samples | RMSD | relative |\n"
       "|---|---|---|---|---|\n";
  auto cells = r.where;
  std::sort(cells.begin(), cells.end(), [](const WhereCell& a, const WhereCell& b) { return a.relative > b.relative; });
  for (size_t k = 0; k < std::min<size_t>(15, cells.size()); ++k)
    m << "| " << cells[k].channel << " | " << cells[k].phase << " | " << cells[k].samples << " | " << fmt(cells[k].rmsd, 3)
      << " " << cells[k].unit << " | " << fmt(cells[k].relative, 3) << " |\n";
  m << "\nEvery cell is in diagnosis.json (`where`).\n\n";
  if (!r.wrench.cells.empty()) {
    m << "## Free-wrench probe\n\nThe reference's problem with the pelvis's residual forces and moments freed and penalised "
         "(docs/theory.md eq. 165b): the wrench the data demand beyond the model, mean (RMS) per phase. A force in flight "
         "points to a missing external force (drag, wind); one at the stance's edges to contact or timing; one "
         "proportional to the GRF to a mass. Its tracking error, mean relative RMSD "
      << fmt(r.floor_relative, 3) << ", is the floor of every gap closure.\n\n"
      << "Residual force RMS in flight " << fmt(r.wrench.flight_force_rms, 3) << " N, in stance " << fmt(r.wrench.stance_force_rms, 3)
      << " N; best fit to the simulated GRF r ≈ k G: k = " << fmt(r.wrench.grf_fraction, 3) << " (R² " << fmt(r.wrench.grf_fraction_r2, 2)
      << ").\n\n| component | unit | flight_before | impact | mid_stance | push_off | flight_after |\n|---|---|---|---|---|---|---|\n";
    std::vector<std::string> comps;
    for (const auto& c : r.wrench.cells)
      if (std::find(comps.begin(), comps.end(), c.component) == comps.end()) comps.push_back(c.component);
    for (const auto& comp : comps) {
      std::string unit;
      std::ostringstream row;
      for (const char* ph : {"flight_before", "impact", "mid_stance", "push_off", "flight_after"}) {
        row << " | ";
        for (const auto& c : r.wrench.cells)
          if (c.component == comp && c.phase == ph) {
            row << fmt(c.mean, 3) << " (" << fmt(c.rms, 3) << ")";
            unit = c.unit;
          }
      }
      m << "| " << comp << " | " << unit << row.str() << " |\n";
    }
    m << "\n";
  }
  if (std::isfinite(r.muscle_share))
    m << "## Layer ablation\n\nWith ideal joint torques in place of the muscles the mean relative RMSD falls by "
      << fmt(100 * r.muscle_share, 3) << " % of the reference's distance to the probe's floor (docs/theory.md eq. 165c): "
      << (r.muscle_share > 0.5 ? "most of the gap is in the muscle layer (strength, paths, activation)."
                               : "the gap is mostly outside the muscle layer (skeleton, contact, external forces, data).")
      << "\n\n";
  m << "## Figures\n\n![Where: relative RMSD per channel and phase]"
       "(where_heatmap.png)\n\n![Which: predicted and re-solved objective decrease per candidate](candidates.png)\n";
  if (std::any_of(r.candidates.begin(), r.candidates.end(), [](const CandidateResult& c) { return !c.folder.empty(); }))
    m << "\n![Before and after: the candidate that gained most, against the reference and the data](before_after.png)\n";
  if (!r.wrench.cells.empty()) m << "\n![The free-wrench probe's pelvis residuals over time](probe_wrench.png)\n";
  return m.str();
}

/// The registry's candidates that `names` lists (all when empty); InputError for an unknown name.
std::vector<Candidate> select(std::vector<Candidate> registry, const std::vector<std::string>& names) {
  if (names.empty()) return registry;
  std::vector<Candidate> chosen;
  for (const auto& name : names) {
    auto it = std::find_if(registry.begin(), registry.end(), [&](const Candidate& c) { return c.name == name; });
    if (it == registry.end()) {
      std::string known;
      for (const auto& c : registry) known += (known.empty() ? "" : ", ") + c.name;
      throw InputError("--candidates: " + text::quote_token(name) + " is not a candidate of this study (it has: " + known + ")");
    }
    if (std::none_of(chosen.begin(), chosen.end(), [&](const Candidate& c) { return c.name == name; })) chosen.push_back(*it);
  }
  return chosen;
}

}  // namespace

study::Study pinned_study(const study::Study& s, const std::vector<problem::TrackedTrial>& tracked) {
  study::Study p = s;
  for (size_t t = 0; t < p.trials.size() && t < tracked.size(); ++t) {
    p.trials[t].window_start = tracked[t].t0;
    p.trials[t].window_end = tracked[t].tf;
  }
  p.contact_prefit = false;
  p.stages.clear();
  // Re-solves start at a solution: a small barrier parameter, monotone, iterates not pushed off
  // their bounds (a default μ₀ = 0.1 throws the start away and may end at another optimum), and
  // the tolerance the sensitivities need.
  p.solver.mu_strategy = "monotone";
  for (const auto& [k, v] : {std::pair{"mu_init", "1e-6"}, {"bound_push", "1e-8"}, {"bound_frac", "1e-8"}})
    p.solver.ipopt.emplace(k, v);
  // Ipopt's "acceptable" stop when the tighter tolerance stalls (the dual infeasibility of a
  // full-model track can level off at 1e-4 to 1e-3 while the line search crawls): feasible to
  // 1e-6, an NLP error under 1e-2 and the objective changing by less than 1e-6 of itself for 15
  // iterations in a row. The diagnosis compares objectives at the null threshold (percent of the
  // objective), which such a point settles (docs/theory.md eq. 164).
  for (const auto& [k, v] : {std::pair{"acceptable_tol", "1e-2"}, {"acceptable_constr_viol_tol", "1e-6"},
                             {"acceptable_obj_change_tol", "1e-6"}, {"acceptable_iter", "15"}})
    p.solver.ipopt.emplace(k, v);
  p.solver.tolerance = std::min(p.solver.tolerance, 1e-6);
  p.solver.max_iterations = std::min(p.solver.max_iterations, 1000);
  return p;
}

namespace {

/// Thrown when the user interrupts a solve; diagnose() writes the verdict "interrupted".
struct Interrupted {};

/// The lowest null return seen: the null model's better optimum, when below the reference.
struct BetterReference {
  std::string folder;
  double objective = std::numeric_limits<double>::infinity();
};

/// One mesh of the diagnosis: the study pinned on it (warm start: its reference's solution), its
/// reference's objective, data fit and where-table, the threshold in objective units, the folder
/// of its re-solves.
struct Level {
  study::Study pinned;
  double V0 = 0, tau = 0, fit = 0;
  std::vector<WhereCell> where;
  std::string dir;
  Eigen::VectorXd x, lambda;  ///< the reference's inner point
};

struct Context {
  Context(const DiagnoseOptions& options, std::string scratch_folder) : o(options), scratch(std::move(scratch_folder)) {}
  const DiagnoseOptions& o;
  std::string scratch;
  double td = kNaN, to = kNaN;  ///< the first reference's touchdown and take-off (every where-table's phases)
  /// Wall time per step (diagnosis.json `timing`): `lap(step)` adds the time since the last lap.
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), last = start;
  std::vector<std::pair<std::string, double>> laps;
  void lap(const std::string& step) {
    const auto now = std::chrono::steady_clock::now();
    laps.emplace_back(step, std::chrono::duration<double>(now - last).count());
    last = now;
  }
  nlohmann::ordered_json timing() const {
    nlohmann::ordered_json t = nlohmann::ordered_json::object();
    for (const auto& [k, v] : laps) t[k] = t.contains(k) ? t[k].get<double>() + v : v;
    t["total"] = std::chrono::duration<double>(last - start).count();
    return t;
  }
};

/// G = (r_ref − r_with)/(r_ref − r_floor) over the where-table's mean relative RMSD, the floor
/// the free-wrench probe's (0 when there is none or it is not below the reference; eq. 165).
double gap_closure(const CandidateResult& c, double floor) {
  if (!(c.reference_relative > 0)) return 0.0;
  const double f = std::isfinite(floor) && floor < c.reference_relative ? floor : 0.0;
  return (c.reference_relative - c.relative) / (c.reference_relative - f);
}

}  // namespace

bool objective_settled(const nlp::SolveResult& s, double null_threshold, int window) {
  return nlp::objective_settled(s.objective_history, s.infeasibility_history, 0.05 * null_threshold, window);
}

namespace {

std::string solution_file(const std::string& run) { return fs::is_directory(run) ? run + "/solution.csv" : run; }

study::RunResult run(const study::Study& study, const std::string& folder, const Context& X) {
  study::Study s = study;  // a solve cycling with its objective settled stops after 300 iterations (eq. 164)
  s.solver.settle_tolerance = 0.05 * X.o.null_threshold;
  study::RunOptions r;
  r.output = folder;
  r.force = true;
  r.interrupt = X.o.interrupt;
  auto rr = study::run_study(s, study::StudyMode::Track, r);
  if (rr.interrupted) throw Interrupted{};
  if (!rr.converged && objective_settled(rr.solve, X.o.null_threshold)) {
    rr.converged = true;
    rr.status += " (objective settled)";
  }
  return rr;
}

/// The reference of a level: `pinned` re-solved from `start` at the null values, as every
/// candidate's re-solve is (same start, settings and tolerance), so that a decrease is the
/// effect's and not the re-solve's. Returns the run; fills L when it converged.
study::RunResult reference(study::Study pinned, const std::string& start, const std::string& dir, Context& X, Level& L) {
  std::ostream* log = X.o.progress;
  pinned.warm_start = {start};
  if (log) *log << "diagnose: the baseline re-solved at the null values (the reference) ... " << std::flush;
  auto ref = run(pinned, dir + "/null", X);
  if (log) *log << ref.status << ", objective " << fmt(ref.objective, 8) << " in " << ref.iterations << " iterations\n";
  if (!ref.converged) return ref;
  L.pinned = pinned;
  L.pinned.warm_start = {solution_file(dir + "/null")};
  L.dir = dir;
  L.V0 = ref.objective;
  L.tau = X.o.null_threshold * L.V0;
  const auto sp = solved_point(L.pinned, ref, X.scratch, X.td, X.to);
  L.where = sp.where;
  L.fit = sp.fit;
  L.x = sp.x;
  L.lambda = sp.lambda;
  return ref;
}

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

}  // namespace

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

namespace {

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

/// The free-wrench probe (docs/theory.md eq. 165b): the reference's problem with the pelvis's
/// residual forces and moments freed within ±probe_wrench body weights and penalised as the
/// reserves, warm-started from the reference. Its wrench says what the data demand beyond the
/// model; its where-table is the attainable floor of every gap closure.
void probe(const Level& L, const Context& X, DiagnoseResult& R, nlohmann::ordered_json& J) {
  const DiagnoseOptions& o = X.o;
  std::ostream* log = o.progress;
  study::Study s = L.pinned;
  s.options.pelvis_wrench = o.probe_wrench;
  const std::string folder = o.output + "/probe";
  if (log) *log << "diagnose: the free-wrench probe (the pelvis residuals freed) ... " << std::flush;
  const auto rr = run(s, folder, X);
  if (log) *log << rr.status << ", objective " << fmt(rr.objective, 6) << "\n";
  J["probe"] = {{"folder", folder}, {"converged", rr.converged}, {"objective", rr.objective}, {"bound_bw", o.probe_wrench}};
  R.probe_converged = rr.converged;
  if (!rr.converged) return;
  const auto sp = solved_point(s, rr, X.scratch, X.td, X.to);
  R.floor_relative = mean_relative(sp.where);
  R.wrench = sp.wrench;
  for (auto& c : R.candidates)
    if (c.resolved) c.gap_closure = gap_closure(c, R.floor_relative);
  auto num = [](double v) -> nlohmann::ordered_json { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  J["probe"]["floor_relative"] = num(R.floor_relative);
  J["probe"]["reference_relative"] = num(mean_relative(L.where));
  J["probe"]["flight_force_rms"] = num(sp.wrench.flight_force_rms);
  J["probe"]["stance_force_rms"] = num(sp.wrench.stance_force_rms);
  J["probe"]["grf_fraction"] = num(sp.wrench.grf_fraction);
  J["probe"]["grf_fraction_r2"] = num(sp.wrench.grf_fraction_r2);
  J["probe"]["wrench"] = nlohmann::ordered_json::array();
  for (const auto& c : sp.wrench.cells)
    J["probe"]["wrench"].push_back({{"component", c.component}, {"unit", c.unit}, {"phase", c.phase}, {"samples", c.samples},
                                    {"mean", c.mean}, {"rms", c.rms}});
  J["probe"]["where"] = nlohmann::ordered_json::array();
  for (const auto& c : sp.where) J["probe"]["where"].push_back(to_json(c));
}

/// The layer ablation (docs/theory.md eq. 165c): the reference's problem with ideal joint torques in
/// place of the muscles (model.muscles = false), warm-started from the reference. The fall of the
/// where-table's mean relative RMSD, over the reference's distance to the probe's floor, is the
/// share of the gap the muscle layer holds.
void ablation(const Level& L, const Context& X, DiagnoseResult& R, nlohmann::ordered_json& J) {
  std::ostream* log = X.o.progress;
  if (!L.pinned.muscles) {
    J["ablation"] = {{"torques", {{"skipped", "the study is torque-driven (model.muscles = false)"}}}};
    return;
  }
  study::Study s = L.pinned;
  s.muscles = false;
  for (auto& t : s.trials) {  // no muscles: no EMG to compare activations with
    t.emg.clear();
    t.emg_muscles.clear();
  }
  const std::string folder = X.o.output + "/ablation_torques";
  if (log) *log << "diagnose: the layer ablation (ideal joint torques in place of the muscles) ... " << std::flush;
  const auto rr = run(s, folder, X);
  if (log) *log << rr.status << ", objective " << fmt(rr.objective, 6) << "\n";
  auto num = [](double v) -> nlohmann::ordered_json { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; };
  nlohmann::ordered_json a = {{"folder", folder}, {"converged", rr.converged}, {"objective", rr.objective}};
  if (rr.converged) {
    const auto sp = solved_point(s, rr, X.scratch, X.td, X.to);
    const double ref = mean_relative(L.where), with = mean_relative(sp.where);
    const double floor = std::isfinite(R.floor_relative) && R.floor_relative < ref ? R.floor_relative : 0.0;
    R.muscle_share = ref > floor ? (ref - with) / (ref - floor) : kNaN;
    a["relative"] = num(with);
    a["muscle_share"] = num(R.muscle_share);
    a["fit"] = num(sp.fit);
  }
  J["ablation"] = {{"torques", a}};
}

/// The rounds of a diagnosis after its baseline `rb` (docs/diagnosis.md): the reference, every
/// candidate's prediction, the confirmations, the mesh check; writes diagnosis.json and .md.
DiagnoseResult diagnose_from(const study::Study& study, const study::RunResult& rb, Context& X, DiagnoseResult& R,
                             nlohmann::ordered_json& J) {
  const DiagnoseOptions& o = X.o;
  std::ostream* log = o.progress;
  // Rounds: a null return that finds a better optimum of the null model (by more than the
  // threshold) restarts the diagnosis from it, at most kRounds times: predictions made at a poorer
  // local optimum may name the wrong effect (docs/diagnosis.md, "Rounds").
  constexpr int kRounds = 3;
  std::string start = solution_file(o.output + "/baseline");
  Level L;
  bool kkt_ok = false;
  double stationarity = kNaN;
  BetterReference better;
  std::vector<Candidate> registry;
  J["rounds"] = nlohmann::ordered_json::array();
  for (int round = 1;; ++round) {
    const std::string dir = round == 1 ? o.output + "/resolves" : o.output + "/round" + std::to_string(round) + "/resolves";
    R.candidates.clear();
    better = {};
    const auto ref = reference(pinned_study(study, rb.tracked), start, dir, X, L);
    X.lap("reference");
    J["reference"] = {{"folder", dir + "/null"}, {"converged", ref.converged}, {"objective", ref.objective},
                      {"iterations", ref.iterations}, {"round", round}};
    J["rounds"].push_back(J["reference"]);
    if (!ref.converged) {
      R.verdict = "baseline not converged";
      R.baseline_converged = false;  // the reference is the diagnosis's baseline
      J["verdict"] = R.verdict;
      text::write_file_atomic(o.output + "/diagnosis.json", J.dump(2) + "\n");
      return R;
    }
    R.baseline_objective = L.V0;
    R.where = L.where;
    R.reference_fit = L.fit;
    study::RunOptions quiet;
    const auto ps = study::prepare_study(L.pinned, study::StudyMode::Track, quiet, X.scratch);
    const KktSystem kkt(*ps.problem, ps.problem->row_scale(), ref.solve);
    if (round == 1) {
      X.td = ps.problem->trials().front().touchdown;
      X.to = ps.problem->trials().front().takeoff;
      J["events"] = {{"touchdown", X.td}, {"takeoff", X.to}};
    }
    if (log)
      *log << "diagnose: the baseline's KKT matrix " << (kkt.ok() ? "factorised" : "could not be factorised (curvatures unknown)")
           << "; stationarity " << std::scientific << std::setprecision(2) << kkt.stationarity() << std::defaultfloat << "\n";
    registry = select(candidate_registry(study, ps.model->spec().total_mass(), &ps.problem->contact_with(kkt.x())), o.candidates);

    // Which: every candidate's prediction, ranked by predicted decrease.
    for (const auto& c : registry) {
      CandidateResult cr;
      std::tie(cr.effect, cr.parameter) = split_name(c.name);
      cr.unit = c.unit;
      cr.null_value = c.null_value;
      cr.lower = c.lower;
      cr.upper = c.upper;
      try {
        cr.prediction = predict(L.pinned, c, kkt, X.scratch);
      } catch (const InputError& e) {  // e.g. a GRF record moved so far that its stance leaves the window
        cr.prediction = {0, kNaN, 0, 0};
        cr.note = std::string("could not be evaluated: ") + e.what();
      }
      if (log)
        *log << "diagnose: " << c.name << ": slope " << fmt(cr.prediction.slope) << ", curvature " << fmt(cr.prediction.curvature)
             << ", predicted decrease " << fmt(cr.prediction.decrease) << " at " << fmt(c.null_value + cr.prediction.step) << " "
             << c.unit << "\n";
      R.candidates.push_back(cr);
    }
    std::vector<size_t> order(registry.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return R.candidates[a].prediction.decrease > R.candidates[b].prediction.decrease;
    });
    X.lap("predictions");
    R.null_threshold_objective = L.tau;
    kkt_ok = kkt.ok();
    stationarity = kkt.stationarity();

    // Confirm: the top `confirm` and every candidate predicted above the threshold.
    for (size_t r = 0; r < order.size(); ++r) {
      auto& cr = R.candidates[order[r]];
      const auto& c = registry[order[r]];
      cr.rank = static_cast<int>(r) + 1;
      if (!cr.note.empty()) continue;  // not evaluated
      if (cr.prediction.slope == 0 && (cr.prediction.curvature == 0 || !std::isfinite(cr.prediction.curvature))) {
        cr.note = "no effect in this study: the objective does not depend on it (e.g. wind while the drag is off)";
        continue;
      }
      if (cr.prediction.step == 0 || cr.prediction.decrease <= 1e-9 * L.V0) {
        cr.note = "the reference is at this candidate's optimum within its range (no decrease predicted)";
        continue;
      }
      if (static_cast<int>(r) >= o.confirm && cr.prediction.decrease < L.tau) continue;
      confirm(L, c, c.null_value + cr.prediction.step, c.null_value, cr.prediction.slope, cr.prediction.curvature, X, cr,
              &better);
    }
    X.lap("confirmations");
    R.better_reference = better.folder;
    R.better_reference_objective = better.objective;
    if (!(better.objective < L.V0 - L.tau) || round == kRounds) break;
    if (log)
      *log << "diagnose: the null model reaches " << fmt(better.objective, 6) << " from " << better.folder
           << ", below the reference's " << fmt(L.V0, 6) << ": round " << round + 1 << " starts there\n";
    start = solution_file(better.folder);
  }
  std::sort(R.candidates.begin(), R.candidates.end(), [](const CandidateResult& a, const CandidateResult& b) { return a.rank < b.rank; });
  // The probe and the ablation inform the reading; one that cannot run is noted, not an abort.
  auto attempt = [&](const char* key, auto&& step) {
    try {
      step();
    } catch (const InputError& e) {
      J[key] = {{"error", e.what()}};
      if (log) *log << "diagnose: " << key << ": not run: " << e.what() << "\n";
    }
  };
  if (o.probe_wrench > 0) attempt("probe", [&] { probe(L, X, R, J); });
  X.lap("probe");
  if (o.ablation) attempt("ablation", [&] { ablation(L, X, R, J); });
  X.lap("ablation");
  if (o.mesh_check > 1 && std::any_of(R.candidates.begin(), R.candidates.end(), [](const auto& c) { return c.accepted; }))
    mesh_check(L, registry, R, X, J);
  X.lap("mesh_check");
  J["timing"] = X.timing();
  R.wall_seconds = J["timing"]["total"].get<double>();
  R.baseline_seconds = J["timing"]["baseline"].get<double>();
  R.verdict = "no effect found";
  for (const auto& c : R.candidates)
    if (c.accepted) R.verdict = "effect found";

  J["verdict"] = R.verdict;
  if (R.better_reference_objective < L.V0 - L.tau) {
    J["better_reference"] = {{"folder", R.better_reference}, {"objective", R.better_reference_objective}};
    if (log)
      *log << "diagnose: warning: the null model reaches a lower objective (" << fmt(R.better_reference_objective, 6)
           << ") than the baseline's (" << fmt(L.V0, 6) << ") from " << R.better_reference
           << ": the baseline is a poorer local optimum; diagnose again with --baseline " << R.better_reference << "\n";
  }
  J["null_threshold"] = {{"relative", o.null_threshold}, {"objective", L.tau}, {"fit", o.null_threshold * R.reference_fit}};
  J["reference_fit"] = R.reference_fit;
  J["kkt"] = {{"factorised", kkt_ok}, {"stationarity", stationarity}};
  J["candidates"] = nlohmann::ordered_json::array();
  for (const auto& c : R.candidates) J["candidates"].push_back(to_json(c));
  J["where"] = nlohmann::ordered_json::array();
  for (const auto& c : R.where) J["where"].push_back(to_json(c));
  text::write_file_atomic(o.output + "/diagnosis.json", J.dump(2) + "\n");
  text::write_file_atomic(o.output + "/diagnosis.md", markdown(R, study.file));
  if (log) *log << "diagnose: " << R.verdict << "; " << o.output << "/diagnosis.md\n";
  return R;
}

}  // namespace

DiagnoseResult diagnose(const study::Study& study, const DiagnoseOptions& o) {
  if (study.trials.size() != 1)
    throw InputError(study.file + ": diagnose takes a study of one trial; this one has " + std::to_string(study.trials.size()));
  if (o.output.empty()) throw InputError("diagnose needs --output DIR");
  if (o.confirm < 0 || o.resolves < 1 || o.resolves > 10) throw InputError("diagnose: --confirm must be >= 0 and --resolves in [1, 10]");
  if (!(o.null_threshold >= 0 && o.null_threshold < 1))
    throw InputError("diagnose: --null-threshold must be in [0, 1), a fraction of the baseline objective");
  if (!(o.probe_wrench >= 0 && o.probe_wrench <= 2))
    throw InputError("diagnose: --probe-wrench must be in [0, 2] body weights (0: no free-wrench probe)");
  if (o.mesh_check < 1 || o.mesh_check > 8)
    throw InputError("diagnose: --mesh-check must be in [1, 8] (the finer mesh's intervals per study interval; 1: no check)");
  std::ostream* log = o.progress;
  select(candidate_registry(study, 70.0), o.candidates);  // names checked before any work
  check_folder_writable(o.output, "the diagnosis folder");
  if (fs::exists(o.output) && !fs::is_directory(o.output)) throw InputError("output " + o.output + " exists and is not a folder");
  if (!o.force && fs::exists(o.output + "/diagnosis.json"))
    throw InputError("output folder " + o.output + " already holds a diagnosis (diagnosis.json); use --force to replace it");
  fs::create_directories(o.output);
  Context X{o, o.output + "/work"};
  fs::create_directories(X.scratch);

  // The baseline.
  study::Study base = study;
  if (!o.baseline.empty()) base.warm_start = {solution_file(o.baseline)};
  study::RunOptions ro;
  ro.output = o.output + "/baseline";
  ro.force = o.force;
  ro.progress = log;
  ro.interrupt = o.interrupt;
  if (log) *log << "diagnose: the baseline track\n";
  const study::RunResult rb = study::run_study(base, study::StudyMode::Track, ro);
  X.lap("baseline");
  DiagnoseResult R;
  R.baseline_objective = rb.objective;
  R.baseline_converged = rb.converged;
  nlohmann::ordered_json J = {{"study", study.file}, {"baseline", ro.output}, {"baseline_converged", rb.converged},
                              {"baseline_objective", rb.objective}};
  auto stop = [&](const std::string& verdict) {
    R.verdict = verdict;
    J["verdict"] = R.verdict;
    text::write_file_atomic(o.output + "/diagnosis.json", J.dump(2) + "\n");
    return R;
  };
  if (rb.interrupted || !rb.converged) return stop(rb.interrupted ? "interrupted" : "baseline not converged");
  try {
    return diagnose_from(study, rb, X, R, J);
  } catch (const Interrupted&) {
    return stop("interrupted");
  }
}

}  // namespace sprintsim::diagnosis
