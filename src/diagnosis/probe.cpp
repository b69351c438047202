// The free-wrench probe and the layer ablation (docs/theory.md eqs. 165b, 165c): the reference's
// problem with the pelvis residuals freed, and with ideal joint torques in place of the muscles.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "internal.hpp"

namespace sprintsim::diagnosis::detail {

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

}  // namespace sprintsim::diagnosis::detail
