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
#include "internal.hpp"

namespace sprintsim::diagnosis {
namespace fs = std::filesystem;
using namespace detail;
namespace {

std::pair<std::string, std::string> split_name(const std::string& name) {
  const auto dot = name.find('.');
  return {name.substr(0, dot), name.substr(dot + 1)};
}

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

namespace detail {

double mean_relative(const std::vector<WhereCell>& cells) {
  double s = 0;
  int n = 0;
  for (const auto& c : cells)
    if (std::isfinite(c.relative)) s += c.relative, ++n;
  return n ? s / n : 0.0;
}

SolvedPoint solved_point(const study::Study& s, const study::RunResult& rr, const std::string& scratch, double td,
                         double to) {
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

/// G = (r_ref − r_with)/(r_ref − r_floor) over the where-table's mean relative RMSD, the floor
/// the free-wrench probe's (0 when there is none or it is not below the reference; eq. 165).
double gap_closure(const CandidateResult& c, double floor) {
  if (!(c.reference_relative > 0)) return 0.0;
  const double f = std::isfinite(floor) && floor < c.reference_relative ? floor : 0.0;
  return (c.reference_relative - c.relative) / (c.reference_relative - f);
}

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

}  // namespace detail

study::Study pinned_study(const study::Study& s, const std::vector<problem::TrackedTrial>& tracked) {
  study::Study p = s;
  for (size_t t = 0; t < p.trials.size() && t < tracked.size(); ++t) {
    p.trials[t].window_start = tracked[t].t0;
    p.trials[t].window_end = tracked[t].tf;
  }
  p.contact_prefit = false;
  p.stages.clear();
  p.continuation = "none";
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

bool objective_settled(const nlp::SolveResult& s, double null_threshold, int window) {
  return nlp::objective_settled(s.objective_history, s.infeasibility_history, 0.05 * null_threshold, window);
}

namespace {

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
