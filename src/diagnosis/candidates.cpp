// The candidate effects of the gap diagnosis (docs/diagnosis.md, "Candidates"): each a scalar
// a study can set, its null value the baseline study's own, a plausible range from the literature.
#include <algorithm>
#include <cmath>

#include "sprintsim/contact/drag.hpp"
#include "sprintsim/diagnosis/diagnosis.hpp"

namespace sprintsim::diagnosis {
namespace {
bool calibrated(const study::Study& s, const std::string& name) {
  return std::find(s.contact_calibrate.begin(), s.contact_calibrate.end(), name) != s.contact_calibrate.end();
}
}  // namespace

std::vector<Candidate> candidate_registry(const study::Study& base, double model_mass, const effects::FootContact* contact) {
  std::vector<Candidate> out;
  // Samozino et al. 2016: C_d·A of a sprinter 0.2–0.3 m² (C_d 0.9 on A_f ≈ 0.3 m²); the range
  // allows twice the model's frontal area at C_d 1.
  const double area = contact::frontal_area(base.height, model_mass);
  const double cda0 = base.drag ? base.drag_coefficient * area : 0.0;
  if (!(base.drag && base.drag_calibrate))
    out.push_back({"drag.drag_area", "m^2", cda0, 0.0, 2.0 * area, 2e-3 * area, [area](study::Study& s, double v) {
                     s.drag = true;
                     s.drag_coefficient = v / area;
                   }});
  // Wind along the running direction (tail wind positive); no effect while the drag is off.
  out.push_back({"drag.wind", "m/s", base.drag_wind, base.drag_wind - 5.0, base.drag_wind + 5.0, 0.01,
                 [](study::Study& s, double v) { s.drag_wind = v; }});
  // A delay of the GRF record behind the kinematics (added to every trial's own offset); the
  // step spans half a millisecond, about one sample of a force plate at 1 kHz.
  out.push_back({"grf_time_offset.seconds", "s", 0.0, -0.02, 0.02, 5e-4, [base](study::Study& s, double v) {
                   for (size_t t = 0; t < s.trials.size(); ++t) s.trials[t].grf_time_offset = base.trials[t].grf_time_offset + v;
                 }});
  if (base.mtp_spring && !base.mtp_calibrate)
    out.push_back({"mtp_spring.stiffness", "N m/rad", base.mtp_stiffness, 0.0, std::max(500.0, 2 * base.mtp_stiffness), 0.5,
                   [](study::Study& s, double v) { s.mtp_stiffness = v; }});
  // The contact's shared stiffness and dissipation when the study does not calibrate them: the
  // null value and range are the prepared problem's (the layout file's, with the study's keys).
  for (const char* name : {"stiffness", "dissipation"}) {
    if (calibrated(base, name)) continue;
    const bool k = std::string(name) == "stiffness";
    double v = k ? 1e6 : 0.5, lo = k ? 1e5 : 0.01, hi = k ? 1e7 : 2.0;
    if (contact) {
      const auto& p = contact->parameter(name);
      v = p.value, lo = p.lower, hi = p.upper;
    }
    out.push_back({std::string("contact.") + name, k ? "N/m^2" : "s/m", v, lo, hi, 1e-3 * (k ? std::max(v, lo) : 1.0),
                   [k](study::Study& s, double x) { (k ? s.contact_stiffness : s.contact_dissipation).value = x; }});
  }
  // Segment masses (inverse dynamics is linear in them): each group's masses and inertias, and
  // the torso's centre of mass along its y axis; null values the study's (model.mass_scale).
  for (const char* g : {"trunk", "thighs", "shanks", "feet"}) {
    const auto it = base.mass_scale.find(g);
    const double v = it == base.mass_scale.end() ? 1.0 : it->second;
    const std::string group = g;
    out.push_back({"segment_mass." + group + "_scale", "-", v, 0.7 * v, 1.3 * v, 1e-3,
                   [group](study::Study& s, double x) { s.mass_scale[group] = x; }});
  }
  out.push_back({"segment_mass.trunk_com_shift", "m", base.trunk_com_shift, base.trunk_com_shift - 0.05,
                 base.trunk_com_shift + 0.05, 1e-4, [](study::Study& s, double x) { s.trunk_com_shift = x; }});
  // All muscles' maximal isometric forces, as a multiple of the study's model.strength_scale.
  if (base.muscles)
    out.push_back({"muscle_strength.scale", "-", 1.0, 0.5, 2.0, 1e-3, [base](study::Study& s, double v) {
                     s.strength_scale = base.strength_scale * v;
                   }});
  // A candidate needs a positive step that fits its range twice (the stencil, eq. 161).
  out.erase(std::remove_if(out.begin(), out.end(), [](const Candidate& c) {
              return !(c.step > 0) || !(c.upper - c.lower >= 2 * c.step) || c.null_value < c.lower || c.null_value > c.upper;
            }),
            out.end());
  return out;
}

}  // namespace sprintsim::diagnosis
