// The diagnosis's outputs (docs/diagnosis.md, "How to read a diagnosis"): each candidate and
// where-table cell as JSON, and diagnosis.md.
#include <iomanip>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "internal.hpp"

namespace sprintsim::diagnosis::detail {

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

std::string fmt(double v, int digits) {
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

}  // namespace sprintsim::diagnosis::detail
