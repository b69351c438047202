#pragma once
// What the diagnosis's files share (src/diagnosis/, not installed): the solved points of runs,
// one mesh level of a diagnosis, the run context, and the steps each file implements.
#include <chrono>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sprintsim/diagnosis/diagnosis.hpp"

namespace sprintsim::diagnosis::detail {
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct SolvedPoint {
  Eigen::VectorXd x, lambda;
  std::vector<WhereCell> where;
  double fit = 0;  ///< the data terms of the objective alone (eq. 164c)
  WrenchSummary wrench;  ///< the pelvis residuals by phase (the probe's wrench when it frees them)
};

/// The inner x and λ of a run's solve, its where-table, data fit and pelvis wrench, from the study it solved.
/// `td`, `to`: the phases' touchdown and take-off (the reference's, so that every where-table has
/// the same cells, also when a candidate moves the GRF record's events); NaN: the problem's own.
SolvedPoint solved_point(const study::Study& s, const study::RunResult& rr, const std::string& scratch, double td = kNaN,
                         double to = kNaN);
/// Mean over the where-table's cells of RMSD / range: one number for "how far from the data".
double mean_relative(const std::vector<WhereCell>& cells);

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

/// A run folder's solution file (a folder or the file itself).
std::string solution_file(const std::string& run);
/// Runs a study's track in `folder` for the diagnosis (its settled-objective stop on); throws
/// Interrupted when the user interrupts.
study::RunResult run(const study::Study& study, const std::string& folder, const Context& X);
/// The reference of a level: `pinned` re-solved from `start` at the null values (dir/null); fills L
/// when it converged.
study::RunResult reference(study::Study pinned, const std::string& start, const std::string& dir, Context& X, Level& L);
/// G over the where-table's mean relative RMSD with the probe's floor (eq. 165).
double gap_closure(const CandidateResult& c, double floor);

// confirm.cpp
void confirm(const Level& L, const Candidate& c, double p, double p_prev, double s_prev, double h, const Context& X,
             CandidateResult& cr, BetterReference* better);
void mesh_check(const Level& coarse, const std::vector<Candidate>& registry, DiagnoseResult& R, Context& X,
                nlohmann::ordered_json& J);
// probe.cpp
void probe(const Level& L, const Context& X, DiagnoseResult& R, nlohmann::ordered_json& J);
void ablation(const Level& L, const Context& X, DiagnoseResult& R, nlohmann::ordered_json& J);
// report.cpp
std::string fmt(double v, int digits = 4);
nlohmann::ordered_json to_json(const WhereCell& c);
nlohmann::ordered_json to_json(const CandidateResult& c);
std::string markdown(const DiagnoseResult& r, const std::string& study_file);

}  // namespace sprintsim::diagnosis::detail
