// `synth --effects FILE.toml`: the truth model's effects from a file, every effect the file does
// not name at the value the generated study.toml tracks with (docs/synthetic.md, "Effects file"),
// so that a trial differs from its study by exactly the effects the file names.
#include <cmath>
#include <map>
#include <string>
#include <toml++/toml.h>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/synth/synth.hpp"

namespace sprintsim::synth {

void tracking_defaults(SynthOptions& o) {
  o.drag = false;
  o.drag_coefficient = 0.9;
  o.wind = 0;
  o.mtp_stiffness = 65;
  o.contact_stiffness = 1e6;
  o.contact_dissipation = 0.5;
  o.sphere_shift = 0;
  o.torso_mass_scale = 1;
  o.torso_com_shift = 0;
  o.strength_scale = 2.0;
  o.grf_time_offset = 0;
}

void read_effects_file(const std::string& file, SynthOptions& o) {
  const std::string content = text::read_file(file, "effects file (--effects)");
  toml::table t;
  try {
    t = toml::parse(content, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  tracking_defaults(o);
  o.effects_file = file;
  struct Key {
    double* value;
    double lower, upper;
  };
  const std::map<std::string, Key> keys = {
      {"drag.drag_coefficient", {&o.drag_coefficient, 0, 2}},
      {"drag.wind", {&o.wind, -10, 10}},
      {"mtp_spring.stiffness", {&o.mtp_stiffness, 0, 1000}},
      {"contact.stiffness", {&o.contact_stiffness, 1e5, 1e7}},
      {"contact.dissipation", {&o.contact_dissipation, 0.01, 2}},
      {"contact.sphere_shift", {&o.sphere_shift, 0, 0.02}},
      {"segment_mass.torso_mass_scale", {&o.torso_mass_scale, 0.5, 2}},
      {"segment_mass.torso_com_shift_m", {&o.torso_com_shift, -0.05, 0.05}},
      {"muscle_strength.strength_scale", {&o.strength_scale, 0.5, 5}},
      {"grf_time_offset.seconds", {&o.grf_time_offset, -0.05, 0.05}},
  };
  auto where = [&](const toml::node& n) { return file + ":" + std::to_string(n.source().begin.line); };
  auto known = [&] {
    std::string s = "drag.enabled";
    for (const auto& [k, v] : keys) s += ", " + k;
    return s;
  };
  const toml::table* effects = t["effects"].as_table();
  for (auto&& [k, v] : t)
    if (k.str() != "effects")
      throw InputError(where(v) + ": key " + text::quote_token(std::string(k.str())) + ", expected [effects.*] tables");
  if (!effects) return;
  for (auto&& [ename, enode] : *effects) {
    if (!enode.is_table()) throw InputError(where(enode) + ": 'effects." + std::string(ename.str()) + "' must be a table");
    for (auto&& [pname, pnode] : *enode.as_table()) {
      const std::string key = std::string(ename.str()) + "." + std::string(pname.str());
      if (key == "drag.enabled") {
        if (!pnode.is_boolean()) throw InputError(where(pnode) + ": 'effects.drag.enabled' must be true or false");
        o.drag = pnode.as_boolean()->get();
        continue;
      }
      const auto it = keys.find(key);
      if (it == keys.end())
        throw InputError(where(pnode) + ": " + text::quote_token("effects." + key) +
                         " is not a settable effect (expected one of: " + known() + ")");
      const auto x = pnode.value<double>();
      if (!x || !std::isfinite(*x) || *x < it->second.lower || *x > it->second.upper)
        throw InputError(where(pnode) + ": 'effects." + key + "' must be a number in [" + text::format_number(it->second.lower) +
                         ", " + text::format_number(it->second.upper) + "]");
      *it->second.value = *x;
      if (key.rfind("drag.", 0) == 0) o.drag = o.drag || key == "drag.drag_coefficient";
    }
  }
}

}  // namespace sprintsim::synth
