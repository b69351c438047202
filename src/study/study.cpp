#include "sprintsim/study/study.hpp"

#include "sprintsim/analysis/solution_file.hpp"
#include "sprintsim/analysis/solver_diagnostics.hpp"
#include "sprintsim/core/interpolate.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>
#include <toml++/toml.h>

#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/model.hpp"
#include "sprintsim/muscle/polynomial.hpp"
#include "sprintsim/nlp/scaled_nlp.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "sprintsim/preprocess/tracked_trial.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

namespace sprintsim::study {
using namespace preprocess;
using namespace analysis;

namespace {

// ---- the schema: every key, its default and meaning (docs/study.md) ----------
struct KeyDoc {
  const char* key;
  const char* def;
  const char* doc;
};
const std::vector<KeyDoc>& schema() {
  static const std::vector<KeyDoc> k = {
      {"model.file", "(required)", "OpenSim model (.osim, 3.x or 4.x)"},
      {"model.polynomials", "\"\" (fit now)", "MTU polynomial file from `track_sprint fit-polynomials`"},
      {"model.muscles", "true", "false: every non-pelvis coordinate torque-driven (no MTUs)"},
      {"model.strength_scale", "2.0", "factor on every maximal isometric force (the paper's 2)"},
      {"model.max_contraction_velocity", "12.0", "[optimal fibre lengths/s]"},
      {"model.passive_zero_length", "1.0", "normalised fibre length where the passive force-length curve is zero (eq. 61a), in [0, 1]: 1 is De Groote 2016's curve (slightly negative below 1, as the paper's), 0.2 keeps it >= 0 above 0.2"},
      {"model.fiber_damping", "0.01", "β of the Hill equilibrium (eq. 69; Falisse et al. 2019): the fibre's damping force β ṽ, >= 0"},
      {"model.height", "1.80", "[m] athlete height: drag frontal area, moment-row scaling"},
      {"contact.layout", "\"\" (default)", "contact sphere layout .xml (track_sprint writes one per run)"},
      {"contact.transition_velocity", "0 (the layout's: 0.001)", "[m/s] friction transition velocity of every sphere; larger is smoother (continuation), the paper's 0.001"},
      {"contact.friction_smoothing", "0 (the layout's: 0)", "[-] eps of a smooth min(v_slip / v_t, 1) in the friction law (docs/theory.md eq. 37a); 0 (Simbody's exact min, whose kink at v_slip = v_t can make Newton steps cycle) or the layout's <friction_smoothing>"},
      {"contact.calibrate", "[\"positions\", \"stiffness\", \"dissipation\"]",
       "contact parameters free in track/calibrate: groups or names like \"s1_x\"; [] fixes all"},
      {"contact.stiffness", "{} (the layout's: 1e6 in [1e5, 1e7])",
       "[N/m^2] { value = V, lower = L, upper = U } (any of the three) replaces the layout's initial value and bounds of the shared stiffness"},
      {"contact.dissipation", "{} (the layout's: 0.5 in [0.01, 2])",
       "[s/m] { value, lower, upper } as contact.stiffness, for the shared Hunt-Crossley dissipation"},
      {"effects.drag.enabled", "false", "aerodynamic drag (Samozino et al. 2016) at the pelvis"},
      {"effects.drag.wind", "0.0", "[m/s] tail wind positive"},
      {"effects.drag.drag_coefficient", "0.9", "[-]"},
      {"effects.drag.calibrate", "false", "calibrate the drag coefficient"},
      {"effects.mtp_spring.enabled", "true", "linear MTP springs (the paper's 65 N m/rad)"},
      {"effects.mtp_spring.stiffness", "65.0", "[N m/rad]"},
      {"effects.mtp_spring.calibrate", "false", "calibrate the stiffness"},
      {"trial.name", "trial<k>", "name used in files and tables (array of [[trial]] tables)"},
      {"trial.kinematics", "\"\"", "coordinates .mot (IK result); or"},
      {"trial.markers", "\"\"", "markers .trc: inverse kinematics is run first (over the whole file)"},
      {"trial.loads", "(required)", "ExternalLoads .xml naming the GRF .mot"},
      {"trial.foot", "\"r\"", "stance foot (contact spheres go on it)"},
      {"trial.stance", "0", "which complete stance of that foot inside the kinematics"},
      {"trial.intervals", "80", "mesh intervals over the window (the paper's 80)"},
      {"trial.kinematics_cutoff", "20.0", "[Hz] zero-lag Butterworth; <= 0: none"},
      {"trial.grf_cutoff", "20.0", "[Hz]"},
      {"trial.grf_time_offset", "0.0", "[s] delay of the GRF record behind the kinematics; its times are moved back by it before processing"},
      {"trial.filter_order", "4", "Butterworth order"},
      {"trial.search_frames", "50", "GRF frames before touchdown and after take-off in the window"},
      {"trial.start", "(from the events)", "[s] explicit window start (with trial.end; snapped to motion-capture samples; must hold the stance)"},
      {"trial.end", "(from the events)", "[s] explicit window end"},
      {"trial.ik_locks", "{}", "inline table coordinate = value (degrees or m) held during IK"},
      {"trial.track_constant", "[]", "coordinates tracked although the data hold them constant (by default such a coordinate counts as locked in IK: free and untracked)"},
      {"trial.emg", "[]", "EMG CSV files (envelopes compared with activations)"},
      {"trial.emg_muscles", "{}", "inline table channel = [\"mtu\", ...]: MTUs whose mean activation an EMG channel is compared with (default: the MTU named like the channel)"},
      {"weights.kinematics_grf", "0.1", "w1: tracking of coordinates and GRF"},
      {"weights.grf", "1.0", "multiplier of w1 on the six GRF terms"},
      {"weights.com", "0.0", "multiplier of w1 on tracking the whole-body centre of mass (the COM of the data's q; 0: off)"},
      {"weights.grf_floor", "0.0", "multiplier of w1 on the one-sided penalty of a vertical GRF below grf_floor_fraction of the tracked one (0: off)"},
      {"weights.grf_floor_fraction", "0.5", "the stance floor's fraction of the tracked vertical GRF, in [0, 1]"},
      {"weights.grf_step", "0.0", "multiplier of w1 on the squared step of each GRF component between neighbouring mesh points (0: off)"},
      {"weights.coordinates", "{}", "inline table coordinate = multiplier of w1 on its kinematics term (1 where not named; 0: untracked)"},
      {"weights.joint_moments", "0.01", "w2: tracking of joint moments"},
      {"weights.effort", "0.001", "w3: squared activations weighted by maximal isometric force"},
      {"weights.reserves", "0.01", "w4: squared reserves / bound"},
      {"weights.controls", "0.0001", "w5: implicit-dynamics controls"},
      {"bounds.reserve", "10.0", "[N m] lower-limb and trunk reserves"},
      {"bounds.mtp_reserve", "40.0", "[N m] MTP reserves"},
      {"bounds.margin", "0.25", "skeletal bounds: fraction of the experimental range beyond min and max"},
      {"bounds.tendon_force_rate", "100.0", "[1/s] |dF/dt| of normalised tendon force"},
      {"bounds.activation", "0.05", "lower bound of every activation, in (0, 1) (Falisse et al. 2019: 0.05)"},
      {"bounds.grf_bw", "4.0", "[body weights] per sphere and component"},
      {"solver.initial_guess", "\"paper\"", "\"paper\" (u_GRF 0, F and a 0.1) or \"consistent\" (contact model's GRF, isometric F)"},
      {"solver.tolerance", "1e-4", "Ipopt tol (the paper's)"},
      {"solver.max_iterations", "3000", "Ipopt max_iter"},
      {"solver.hessian", "\"differenced\"", "\"differenced\" (forward differences of exact gradients), \"gauss-newton\" (objective only, no constraint curvature) or \"limited-memory\""},
      {"solver.warm_start", "\"\"", "start from a previous run: its folder or solution.csv (values interpolated in time onto this mesh; parameters by name); or an array of them (e.g. one run per trial for a calibration; the first that has a variable gives it)"},
      {"solver.mu_strategy", "\"adaptive\"", "Ipopt mu_strategy"},
      {"solver.stop_at_infeasibility", "0.0", "stop (not converged) at the first iteration after the start with inf_pr at most this; <= 0: off (a continuation's first stage)"},
      {"solver.print_level", "5", "Ipopt print level of the solver log in the run folder"},
      {"solver.ipopt", "{}", "any other Ipopt option: name = value"},
      {"output.folder", "\"run\"", "run folder (relative to the study file); --output overrides"},
  };
  return k;
}

std::vector<std::string> keys_of(const std::string& section) {
  std::vector<std::string> out;
  for (const auto& k : schema()) {
    const std::string s = k.key;
    if (s.rfind(section + ".", 0) == 0 && s.find('.', section.size() + 1) == std::string::npos)
      out.push_back(s.substr(section.size() + 1));
  }
  return out;
}

class Reader {
public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void fail(const toml::node* n, const std::string& msg) const {
    std::ostringstream m;
    m << file_;
    if (n && n->source().begin.line > 0) m << ":" << n->source().begin.line << ":" << n->source().begin.column;
    m << ": " << msg;
    throw InputError(m.str());
  }
  [[noreturn]] void fail_at(const toml::source_region& r, const std::string& msg) const {
    std::ostringstream m;
    m << file_;
    if (r.begin.line > 0) m << ":" << r.begin.line << ":" << r.begin.column;
    m << ": " << msg;
    throw InputError(m.str());
  }
  /// Unknown keys are errors naming the nearest valid key.
  void check_keys(const toml::table& t, const std::string& section, const std::vector<std::string>& allowed) const {
    for (auto&& [k, v] : t) {
      const std::string key(k.str());
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      const std::string hint = text::nearest(key, allowed);
      (void)v;
      fail_at(k.source(), "unknown key '" + (section.empty() ? key : section + "." + key) + "'" +
                   (hint.empty() ? std::string() : " (did you mean '" + (section.empty() ? hint : section + "." + hint) + "'?)"));
    }
  }
  const toml::table* table(const toml::table& t, const std::string& key, const std::string& where) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, "'" + where + "' must be a table, found " + type_name(*n));
    return n->as_table();
  }
  double number(const toml::table& t, const std::string& key, const std::string& where, double def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (auto v = n->value<double>(); v && (n->is_floating_point() || n->is_integer())) return *v;
    fail(n, "'" + where + "' must be a number, found " + type_name(*n));
  }
  int integer(const toml::table& t, const std::string& key, const std::string& where, int def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (n->is_integer()) return static_cast<int>(*n->value<int64_t>());
    fail(n, "'" + where + "' must be an integer, found " + type_name(*n));
  }
  bool boolean(const toml::table& t, const std::string& key, const std::string& where, bool def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (n->is_boolean()) return *n->value<bool>();
    fail(n, "'" + where + "' must be true or false, found " + type_name(*n));
  }
  std::string string(const toml::table& t, const std::string& key, const std::string& where, const std::string& def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (n->is_string()) return *n->value<std::string>();
    fail(n, "'" + where + "' must be a string, found " + type_name(*n));
  }
  std::vector<std::string> strings(const toml::table& t, const std::string& key, const std::string& where,
                                   const std::vector<std::string>& def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (!n->is_array()) fail(n, "'" + where + "' must be an array of strings, found " + type_name(*n));
    std::vector<std::string> out;
    for (const auto& e : *n->as_array()) {
      if (!e.is_string()) fail(&e, "'" + where + "' must hold strings, found " + type_name(e));
      out.push_back(*e.value<std::string>());
    }
    return out;
  }
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date/time";
    }
  }

private:
  std::string file_;
};

std::string resolve(const std::string& dir, const std::string& p) {
  if (p.empty() || p[0] == '/') return p;
  return dir + "/" + p;
}

bool exists(const std::string& p) {
  struct stat s {};
  return stat(p.c_str(), &s) == 0;
}

void apply_override(toml::table& root, const std::string& ov, const std::string& file) {
  const auto eq = ov.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("override '" + ov + "': expected KEY=VALUE (e.g. solver.max_iterations=50)");
  const std::string path = text::trim(ov.substr(0, eq)), value = text::trim(ov.substr(eq + 1));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    try {
      parsed = toml::parse("v = \"" + value + "\"");  // a bare string
    } catch (const toml::parse_error& e) {
      throw InputError("override '" + ov + "': cannot read the value: " + std::string(e.description()));
    }
  }
  const auto parts = text::split(path, '.');
  toml::node* cur = &root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (auto* t = cur->as_table()) {
      if (!t->get(parts[i])) t->insert(parts[i], toml::table{});
      cur = t->get(parts[i]);
    } else if (auto* a = cur->as_array()) {
      char* end = nullptr;
      const long k = std::strtol(parts[i].c_str(), &end, 10);
      if (*end || k < 0 || static_cast<size_t>(k) >= a->size())
        throw InputError("override '" + ov + "': '" + parts[i] + "' is not an index of the " + std::to_string(a->size()) +
                         " entries of " + file);
      cur = a->get(static_cast<size_t>(k));
    } else {
      throw InputError("override '" + ov + "': '" + parts[i] + "' is not a table");
    }
  }
  auto* t = cur->as_table();
  if (!t) throw InputError("override '" + ov + "': the key's parent is not a table");
  t->insert_or_assign(parts.back(), *parsed.get("v"));
}

}  // namespace

std::string study_keys_help(bool markdown) {
  std::ostringstream s;
  for (const auto& k : schema()) {
    if (markdown)
      s << "| `" << k.key << "` | `" << k.def << "` | " << k.doc << " |\n";
    else
      s << "  " << std::left << std::setw(34) << k.key << std::setw(24) << k.def << " " << k.doc << "\n";
  }
  return s.str();
}

Study read_study(const std::string& path, const std::vector<std::string>& overrides) {
  Study st;
  st.file = path;
  const auto slash = path.find_last_of('/');
  st.directory = slash == std::string::npos ? "." : path.substr(0, slash);
  st.text = text::read_file(path, "study file");
  toml::table root;
  try {
    root = toml::parse(st.text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    throw InputError(m.str());
  }
  for (const auto& o : overrides) {
    apply_override(root, o, path);
    st.text += "\n# override: " + o;
  }
  Reader R(path);
  R.check_keys(root, "", {"model", "contact", "effects", "trial", "weights", "bounds", "solver", "output"});
  // [model]
  const toml::table* m = R.table(root, "model", "model");
  if (!m) R.fail(nullptr, "missing table [model] (with file = \"MODEL.osim\")");
  R.check_keys(*m, "model", keys_of("model"));
  st.model = resolve(st.directory, R.string(*m, "file", "model.file", ""));
  if (st.model.empty()) R.fail(m, "missing key 'model.file'");
  st.polynomials = resolve(st.directory, R.string(*m, "polynomials", "model.polynomials", ""));
  st.muscles = R.boolean(*m, "muscles", "model.muscles", true);
  st.strength_scale = R.number(*m, "strength_scale", "model.strength_scale", 2.0);
  st.max_contraction_velocity = R.number(*m, "max_contraction_velocity", "model.max_contraction_velocity", 12.0);
  st.fiber_damping = R.number(*m, "fiber_damping", "model.fiber_damping", 0.01);
  st.passive_zero_length = R.number(*m, "passive_zero_length", "model.passive_zero_length", 1.0);
  if (!(st.passive_zero_length >= 0 && st.passive_zero_length <= 1))
    R.fail(m->get("passive_zero_length"), "'model.passive_zero_length' must be in [0, 1], found " + std::to_string(st.passive_zero_length));
  if (!(st.fiber_damping >= 0)) R.fail(m->get("fiber_damping"), "'model.fiber_damping' must be >= 0, found " + std::to_string(st.fiber_damping));
  st.height = R.number(*m, "height", "model.height", 1.80);
  if (!(st.strength_scale > 0)) R.fail(m->get("strength_scale"), "'model.strength_scale' must be > 0");
  if (!(st.height > 0)) R.fail(m->get("height"), "'model.height' must be > 0");
  // [contact]
  if (const auto* c = R.table(root, "contact", "contact")) {
    R.check_keys(*c, "contact", keys_of("contact"));
    st.contact_layout = resolve(st.directory, R.string(*c, "layout", "contact.layout", ""));
    st.contact_calibrate = R.strings(*c, "calibrate", "contact.calibrate", st.contact_calibrate);
    st.contact_transition_velocity = R.number(*c, "transition_velocity", "contact.transition_velocity", 0.0);
    if (st.contact_transition_velocity < 0)
      R.fail(c->get("transition_velocity"), "'contact.transition_velocity' must be > 0 (or 0: the layout's value)");
    for (const char* name : {"stiffness", "dissipation"}) {
      const std::string where = std::string("contact.") + name;
      const toml::table* b = R.table(*c, name, where);
      if (!b) continue;
      R.check_keys(*b, where, {"value", "lower", "upper"});
      auto& o = std::string(name) == "stiffness" ? st.contact_stiffness : st.contact_dissipation;
      o = {R.number(*b, "value", where + ".value", NAN), R.number(*b, "lower", where + ".lower", NAN),
           R.number(*b, "upper", where + ".upper", NAN)};
      for (const char* k : {"value", "lower", "upper"})
        if (const toml::node* n = b->get(k); n && !(*n->value<double>() >= 0))
          R.fail(n, "'" + where + "." + k + "' must be >= 0, found " + std::to_string(*n->value<double>()));
      const double lo = std::isnan(o.lower) ? -INFINITY : o.lower, hi = std::isnan(o.upper) ? INFINITY : o.upper;
      if (lo > hi) R.fail(b->get("lower"), "'" + where + ".lower' (" + std::to_string(lo) + ") is above its upper bound (" + std::to_string(hi) + ")");
      if (!std::isnan(o.value) && (o.value < lo || o.value > hi))
        R.fail(b->get("value"), "'" + where + ".value' (" + std::to_string(o.value) + ") is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    st.contact_friction_smoothing = R.number(*c, "friction_smoothing", "contact.friction_smoothing", 0.0);
    if (!(st.contact_friction_smoothing >= 0) || st.contact_friction_smoothing > 1)
      R.fail(c->get("friction_smoothing"), "'contact.friction_smoothing' must be in [0, 1] (0: Simbody's exact law)");
  }
  // [effects.*]
  if (const auto* e = R.table(root, "effects", "effects")) {
    R.check_keys(*e, "effects", {"drag", "mtp_spring"});
    if (const auto* d = R.table(*e, "drag", "effects.drag")) {
      R.check_keys(*d, "effects.drag", keys_of("effects.drag"));
      st.drag = R.boolean(*d, "enabled", "effects.drag.enabled", false);
      st.drag_wind = R.number(*d, "wind", "effects.drag.wind", 0.0);
      st.drag_coefficient = R.number(*d, "drag_coefficient", "effects.drag.drag_coefficient", 0.9);
      st.drag_calibrate = R.boolean(*d, "calibrate", "effects.drag.calibrate", false);
    }
    if (const auto* s = R.table(*e, "mtp_spring", "effects.mtp_spring")) {
      R.check_keys(*s, "effects.mtp_spring", keys_of("effects.mtp_spring"));
      st.mtp_spring = R.boolean(*s, "enabled", "effects.mtp_spring.enabled", true);
      st.mtp_stiffness = R.number(*s, "stiffness", "effects.mtp_spring.stiffness", 65.0);
      st.mtp_calibrate = R.boolean(*s, "calibrate", "effects.mtp_spring.calibrate", false);
    }
  }
  // [weights], [bounds]
  if (const auto* w = R.table(root, "weights", "weights")) {
    R.check_keys(*w, "weights", keys_of("weights"));
    const char* names[5] = {"kinematics_grf", "joint_moments", "effort", "reserves", "controls"};
    for (int i = 0; i < 5; ++i) {
      st.options.weights.w[i] = R.number(*w, names[i], std::string("weights.") + names[i], st.options.weights.w[i]);
      if (st.options.weights.w[i] < 0) R.fail(w->get(names[i]), std::string("'weights.") + names[i] + "' must be >= 0");
    }
    st.options.grf_weight = R.number(*w, "grf", "weights.grf", 1.0);
    if (!(st.options.grf_weight >= 0)) R.fail(w->get("grf"), "'weights.grf' must be >= 0");
    st.options.com_weight = R.number(*w, "com", "weights.com", 0.0);
    if (!(st.options.com_weight >= 0)) R.fail(w->get("com"), "'weights.com' must be >= 0");
    st.options.grf_floor_weight = R.number(*w, "grf_floor", "weights.grf_floor", 0.0);
    if (!(st.options.grf_floor_weight >= 0)) R.fail(w->get("grf_floor"), "'weights.grf_floor' must be >= 0");
    st.options.grf_floor_fraction = R.number(*w, "grf_floor_fraction", "weights.grf_floor_fraction", 0.5);
    if (!(st.options.grf_floor_fraction >= 0 && st.options.grf_floor_fraction <= 1))
      R.fail(w->get("grf_floor_fraction"), "'weights.grf_floor_fraction' must be in [0, 1], found " + std::to_string(st.options.grf_floor_fraction));
    st.options.grf_step_weight = R.number(*w, "grf_step", "weights.grf_step", 0.0);
    if (!(st.options.grf_step_weight >= 0))
      R.fail(w->get("grf_step"), "'weights.grf_step' must be >= 0, found " + std::to_string(st.options.grf_step_weight));
    if (const auto* cw = R.table(*w, "coordinates", "weights.coordinates"))
      for (auto&& [key, v] : *cw) {
        const std::string k = "weights.coordinates." + std::string(key.str());
        const auto val = v.value<double>();
        if (!val) R.fail(&v, "'" + k + "' must be a number (a multiplier of w1)");
        if (!(*val >= 0)) R.fail(&v, "'" + k + "' must be >= 0, found " + std::to_string(*val));
        st.options.coordinate_weights[std::string(key.str())] = *val;
      }
  }
  if (const auto* b = R.table(root, "bounds", "bounds")) {
    R.check_keys(*b, "bounds", keys_of("bounds"));
    st.options.reserve_bound = R.number(*b, "reserve", "bounds.reserve", 10.0);
    st.options.mtp_reserve_bound = R.number(*b, "mtp_reserve", "bounds.mtp_reserve", 40.0);
    st.options.bound_margin = R.number(*b, "margin", "bounds.margin", 0.25);
    st.options.tendon_force_rate_bound = R.number(*b, "tendon_force_rate", "bounds.tendon_force_rate", 100.0);
    st.options.grf_bound_bw = R.number(*b, "grf_bw", "bounds.grf_bw", 4.0);
    st.options.activation_lower = R.number(*b, "activation", "bounds.activation", 0.05);
    if (!(st.options.activation_lower > 0 && st.options.activation_lower < 1))
      R.fail(b->get("activation"), "'bounds.activation' must be in (0, 1), found " + std::to_string(st.options.activation_lower));
  }
  st.options.height = st.height;
  // [solver]
  st.solver.hessian = "exact";  // "differenced": the problem's own Hessian (TrackingProblem::hessian_values)
  st.solver.print_level = 5;
  if (const auto* s = R.table(root, "solver", "solver")) {
    R.check_keys(*s, "solver", keys_of("solver"));
    st.solver.tolerance = R.number(*s, "tolerance", "solver.tolerance", 1e-4);
    st.solver.max_iterations = R.integer(*s, "max_iterations", "solver.max_iterations", 3000);
    const std::string h = R.string(*s, "hessian", "solver.hessian", "differenced");
    if (h != "limited-memory" && h != "differenced" && h != "gauss-newton")
      R.fail(s->get("hessian"), "'solver.hessian' = \"" + h + "\": expected \"differenced\", \"gauss-newton\" or \"limited-memory\"");
    st.solver.hessian = h == "limited-memory" ? h : "exact";
    st.options.hessian = h == "limited-memory" ? "differenced" : h;
    st.solver.mu_strategy = R.string(*s, "mu_strategy", "solver.mu_strategy", "adaptive");
    st.stop_at_infeasibility = R.number(*s, "stop_at_infeasibility", "solver.stop_at_infeasibility", 0.0);
    const toml::node* ws = s->get("warm_start");
    std::vector<std::string> starts =
        ws && ws->is_array() ? R.strings(*s, "warm_start", "solver.warm_start", {})
                             : std::vector<std::string>{R.string(*s, "warm_start", "solver.warm_start", "")};
    for (auto& f : starts) {
      if (f.empty()) continue;
      f = resolve(st.directory, f);
      if (exists(f + "/solution.csv")) f += "/solution.csv";
      else if (!exists(f))
        R.fail(ws, "'solver.warm_start': " + f + " does not exist (expected a run folder or its solution.csv)");
      st.warm_start.push_back(f);
    }
    st.options.initial_guess = R.string(*s, "initial_guess", "solver.initial_guess", "paper");
    if (st.options.initial_guess != "paper" && st.options.initial_guess != "consistent")
      R.fail(s->get("initial_guess"), "'solver.initial_guess' = \"" + st.options.initial_guess + "\": expected \"paper\" or \"consistent\"");
    st.solver.print_level = R.integer(*s, "print_level", "solver.print_level", 5);
    if (const auto* ip = R.table(*s, "ipopt", "solver.ipopt"))
      for (auto&& [key, v] : *ip) {
        std::ostringstream val;
        if (v.is_string())
          val << *v.value<std::string>();
        else if (v.is_integer())
          val << *v.value<int64_t>();
        else if (v.is_floating_point())
          val << std::setprecision(17) << *v.value<double>();
        else
          R.fail(&v, "'solver.ipopt." + std::string(key.str()) + "' must be a string or a number");
        st.solver.ipopt[std::string(key.str())] = val.str();
      }
  }
  // [output]
  st.output = resolve(st.directory, "run");
  if (const auto* o = R.table(root, "output", "output")) {
    R.check_keys(*o, "output", keys_of("output"));
    st.output = resolve(st.directory, R.string(*o, "folder", "output.folder", "run"));
  }
  // [[trial]]
  const toml::node* tn = root.get("trial");
  if (!tn) R.fail(nullptr, "no trials: add at least one [[trial]] table with kinematics (or markers) and loads");
  if (!tn->is_array_of_tables()) R.fail(tn, "'trial' must be an array of tables ([[trial]])");
  int k = 0;
  for (const auto& node : *tn->as_array()) {
    const auto& t = *node.as_table();
    const std::string w = "trial[" + std::to_string(k) + "]";
    R.check_keys(t, w, keys_of("trial"));
    StudyTrial s;
    s.name = R.string(t, "name", w + ".name", "trial" + std::to_string(k));
    s.kinematics = resolve(st.directory, R.string(t, "kinematics", w + ".kinematics", ""));
    s.markers = resolve(st.directory, R.string(t, "markers", w + ".markers", ""));
    s.loads = resolve(st.directory, R.string(t, "loads", w + ".loads", ""));
    if (s.kinematics.empty() == s.markers.empty())
      R.fail(&node, "'" + w + "' needs exactly one of 'kinematics' (.mot) and 'markers' (.trc)");
    if (s.loads.empty()) R.fail(&node, "'" + w + "' needs 'loads' (an ExternalLoads .xml)");
    s.foot = R.string(t, "foot", w + ".foot", "r");
    if (s.foot != "r" && s.foot != "l") R.fail(t.get("foot"), "'" + w + ".foot' must be \"r\" or \"l\", found \"" + s.foot + "\"");
    s.stance = R.integer(t, "stance", w + ".stance", 0);
    s.intervals = R.integer(t, "intervals", w + ".intervals", 80);
    if (s.intervals < 1) R.fail(t.get("intervals"), "'" + w + ".intervals' must be >= 1");
    s.kinematics_cutoff = R.number(t, "kinematics_cutoff", w + ".kinematics_cutoff", 20.0);
    s.grf_cutoff = R.number(t, "grf_cutoff", w + ".grf_cutoff", 20.0);
    s.grf_time_offset = R.number(t, "grf_time_offset", w + ".grf_time_offset", 0.0);
    if (!(std::abs(s.grf_time_offset) < 0.1))
      R.fail(t.get("grf_time_offset"), "'" + w + ".grf_time_offset' must be a delay in seconds below 0.1 in magnitude");
    s.filter_order = R.integer(t, "filter_order", w + ".filter_order", 4);
    s.search_frames = R.integer(t, "search_frames", w + ".search_frames", 50);
    if (t.contains("start") || t.contains("end")) {
      if (!t.contains("start") || !t.contains("end"))
        R.fail(t.get(t.contains("start") ? "start" : "end"), "'" + w + ".start' and '" + w + ".end' go together (an explicit window)");
      s.window_start = R.number(t, "start", w + ".start", 0.0);
      s.window_end = R.number(t, "end", w + ".end", 0.0);
      if (!(s.window_end > s.window_start))
        R.fail(t.get("end"), "'" + w + ".end' = " + std::to_string(s.window_end) + " must be after '" + w + ".start' = " +
                                 std::to_string(s.window_start));
    }
    s.emg = R.strings(t, "emg", w + ".emg", {});
    s.track_constant = R.strings(t, "track_constant", w + ".track_constant", {});
    for (auto& f : s.emg) f = resolve(st.directory, f);
    if (const auto* locks = R.table(t, "ik_locks", w + ".ik_locks"))
      for (auto&& [key, v] : *locks) {
        auto val = v.value<double>();
        if (!val) R.fail(&v, "'" + w + ".ik_locks." + std::string(key.str()) + "' must be a number");
        s.ik_locks[std::string(key.str())] = *val;
      }
    if (const auto* map = R.table(t, "emg_muscles", w + ".emg_muscles"))
      for (auto&& [key, v] : *map) {
        const std::string kk = w + ".emg_muscles." + std::string(key.str());
        auto& dst = s.emg_muscles[std::string(key.str())];
        if (auto one = v.value<std::string>()) {
          dst.push_back(*one);
        } else if (const auto* arr = v.as_array()) {
          for (const auto& e : *arr) {
            auto name = e.value<std::string>();
            if (!name) R.fail(&e, "'" + kk + "' must list MTU names (strings)");
            dst.push_back(*name);
          }
        } else {
          R.fail(&v, "'" + kk + "' must be an MTU name or an array of them");
        }
        if (dst.empty()) R.fail(&v, "'" + kk + "' lists no MTU");
      }
    if (!s.emg_muscles.empty() && s.emg.empty()) R.fail(t.get("emg_muscles"), "'" + w + ".emg_muscles' given without '" + w + ".emg' files");
    for (const auto& f : {s.kinematics, s.markers, s.loads})
      if (!f.empty() && !exists(f)) R.fail(&node, "'" + w + "': file " + f + " does not exist");
    for (const auto& f : s.emg)
      if (!exists(f)) R.fail(t.get("emg"), "'" + w + ".emg': file " + f + " does not exist");
    st.trials.push_back(s);
    ++k;
  }
  std::set<std::string> names;
  for (const auto& t : st.trials)
    if (!names.insert(t.name).second) R.fail(tn, "two trials are named '" + t.name + "'");
  return st;
}

// ---- the run -------------------------------------------------------------------

namespace {

constexpr double kDeg = 180.0 / M_PI;

void make_output_folder(const std::string& dir, bool force) {
  struct stat s {};
  if (stat(dir.c_str(), &s) == 0) {
    if (!S_ISDIR(s.st_mode)) throw InputError("output " + dir + " exists and is not a folder");
    if (!force && exists(dir + "/summary.json"))
      throw InputError("output folder " + dir + " already holds a run (summary.json); use --force to replace it");
  } else {
    std::string part;
    for (const auto& p : text::split(dir, '/')) {
      part += (part.empty() && dir[0] != '/' ? "" : "/") + p;
      if (!p.empty()) mkdir(part.c_str(), 0755);
    }
    if (stat(dir.c_str(), &s) != 0) throw InputError("cannot create the output folder " + dir);
  }
  if (access(dir.c_str(), W_OK) != 0) throw InputError("output folder " + dir + " is not writable");
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s << std::setprecision(8) << v;
  return s.str();
}

trial::Table table(const std::string& name, const std::vector<std::string>& labels, const Eigen::VectorXd& t,
                   const Eigen::MatrixXd& data, bool degrees) {
  trial::Table T;
  T.name = name;
  T.labels = labels;
  T.time = t;
  T.data = data;
  T.in_degrees = degrees;
  return T;
}

struct Rmsd {
  std::vector<std::pair<std::string, double>> entries;  ///< key → value
  void add(const std::string& k, double v) { entries.emplace_back(k, v); }
};

double rms(const Eigen::VectorXd& d) { return std::sqrt(d.squaredNorm() / static_cast<double>(d.size())); }

}  // namespace

PreparedStudy prepare_study(const Study& study, StudyMode mode, const RunOptions& ro, const std::string& out) {
  std::ostream* log = ro.progress;
  PreparedStudy ps;
  if (mode == StudyMode::Validate && ro.parameters.empty())
    throw InputError("validate needs --parameters CALIBRATION/parameters.toml");
  if (mode == StudyMode::Track && study.trials.size() != 1)
    throw InputError(study.file + ": 'track' solves one trial; this study has " + std::to_string(study.trials.size()) +
                     " (use 'calibrate' for several)");

  // Model and muscles.
  ps.model = std::make_unique<model::Multibody>(model::read_osim(study.model));
  const model::Multibody& mb = *ps.model;
  const auto& spec = mb.spec();
  auto& muscles = ps.muscles;
  if (study.muscles) {
    std::vector<muscle::MtuPolynomial> polys;
    if (!study.polynomials.empty()) {
      polys = muscle::read_polynomials(study.polynomials);
    } else {
      if (log) *log << "fitting MTU polynomials of " << study.model << " ...\n";
      auto fit = fit_muscle_polynomials(mb);
      polys = fit.polynomials;
      muscle::write_polynomials(out + "/polynomials.txt", polys);
      text::write_file_atomic(out + "/polynomials_report.txt", fit.report);
    }
    if (polys.empty()) throw InputError(study.model + ": the model has no muscles; set model.muscles = false");
    bind_polynomials(polys, spec);
    muscles = std::make_unique<muscle::MuscleSet>(
        make_muscle_set(spec, std::move(polys), study.strength_scale, study.max_contraction_velocity, study.fiber_damping,
                        study.passive_zero_length));
  }

  // Trials.
  auto& tracked = ps.tracked;
  auto& trials = ps.trials;
  for (const auto& st : study.trials) {
    std::string kin = st.kinematics;
    if (!st.markers.empty()) {
      if (log) *log << "trial " << st.name << ": inverse kinematics of " << st.markers << " ...\n";
      IkToolOptions io;
      for (const auto& [c, v] : st.ik_locks) {
        const int ci = spec.find_coordinate(c);
        if (ci < 0) throw InputError(study.file + ": trial '" + st.name + "': ik_locks names coordinate '" + c +
                                     "', which " + study.model + " does not have");
        io.locks[c] = spec.coordinates[static_cast<size_t>(ci)].motion == model::MotionType::Translational ? v : v / kDeg;
      }
      const auto ik = run_inverse_kinematics(mb, trial::read_trc(st.markers), io);
      if (log && ik.frames_not_converged)
        *log << "trial " << st.name << ": inverse kinematics did not converge in " << ik.frames_not_converged << " of "
             << ik.motion.time.size() << " frames (still moving after the iteration limit; their last iterate is used)\n";
      kin = out + "/" + st.name + "_ik.mot";
      trial::write_storage(kin, ik.motion);
    }
    TrialOptions to;
    to.foot = st.foot;
    to.stance = st.stance;
    to.kinematics_cutoff = st.kinematics_cutoff;
    to.grf_cutoff = st.grf_cutoff;
    to.grf_time_offset = st.grf_time_offset;
    to.filter_order = st.filter_order;
    to.search_frames = st.search_frames;
    to.window_start = st.window_start;
    to.window_end = st.window_end;
    to.emg_files = st.emg;
    trials.push_back(make_trial(mb, kin, st.loads, to));
    tracked.push_back(make_tracked_trial(trials.back(), st.intervals, st.name));
    for (const auto& c : st.track_constant) {
      if (spec.find_coordinate(c) < 0) {
        const std::string hint = text::nearest(c, spec.coordinate_names());
        throw InputError(study.file + ": trial '" + st.name + "': track_constant names coordinate '" + c + "', which " +
                         study.model + " does not have" + (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
      }
      tracked.back().track_constant.push_back(c);
    }
    if (log)
      *log << "trial " << st.name << ": window " << trials.back().window.start << "–" << trials.back().window.end
           << " s, stance " << trials.back().stance.touchdown << "–" << trials.back().stance.takeoff << " s, "
           << st.intervals << " intervals\n";
    // EMG channel → MTUs: checked now, before any solve.
    const auto& emg = trials.back().emg;
    for (const auto& [ch, mtus] : st.emg_muscles) {
      if (std::find(emg.labels.begin(), emg.labels.end(), ch) == emg.labels.end())
        throw InputError(study.file + ": trial '" + st.name + "': emg_muscles names channel '" + ch +
                         "', which the EMG files do not have (they have: " + [&] {
                           std::string l;
                           for (const auto& c : emg.labels) l += (l.empty() ? "" : ", ") + c;
                           return l.empty() ? std::string("no channels") : l;
                         }() + ")");
      for (const auto& m : mtus)
        if (!muscles || std::find(muscles->names.begin(), muscles->names.end(), m) == muscles->names.end()) {
          const std::string hint = muscles ? text::nearest(m, muscles->names) : "";
          throw InputError(study.file + ": trial '" + st.name + "': emg_muscles." + ch + " names MTU '" + m + "', which " +
                           (muscles ? study.model + " does not have" : std::string("a study without muscles cannot use")) +
                           (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
        }
    }
    if (st.foot != study.trials.front().foot)
      throw InputError(study.file + ": all trials must have the same stance foot (the contact spheres are shared)");
  }

  // Contact and effects.
  auto layout = study.contact_layout.empty() ? contact::default_foot_layout(study.trials.front().foot)
                                             : contact::read_foot_layout(study.contact_layout);
  if (study.contact_transition_velocity > 0) layout.params.transition_velocity = study.contact_transition_velocity;
  if (study.contact_friction_smoothing > 0) layout.params.friction_smoothing = study.contact_friction_smoothing;
  // contact.stiffness / contact.dissipation replace what they name; the result must still hold value in [lower, upper].
  for (auto [key, over, target] : {std::tuple{"contact.stiffness", &study.contact_stiffness, &layout.stiffness},
                                   std::tuple{"contact.dissipation", &study.contact_dissipation, &layout.dissipation}}) {
    if (!std::isnan(over->value)) target->value = over->value;
    if (!std::isnan(over->lower)) target->lower = over->lower;
    if (!std::isnan(over->upper)) target->upper = over->upper;
    if (!(target->lower <= target->value && target->value <= target->upper))
      throw InputError(study.file + ": '" + key + "': the value " + std::to_string(target->value) + " is outside [" +
                       std::to_string(target->lower) + ", " + std::to_string(target->upper) + "] (with the contact layout's)");
  }
  if (study.contact_layout.empty()) {
    // The default layout assumes rearfoot and forefoot segments; a model without toes keeps the rearfoot spheres.
    auto& sp = layout.spheres;
    const auto before = sp.size();
    sp.erase(std::remove_if(sp.begin(), sp.end(), [&](const auto& s) { return spec.find_body(s.body) < 0; }), sp.end());
    if (sp.empty()) throw InputError(study.model + ": no body of the default contact layout (calcn/toes) exists; give contact.layout");
    if (log && sp.size() != before)
      *log << "warning: " << before - sp.size() << " default contact spheres dropped: their body is not in " << study.model << "\n";
  }
  // Calibrated sphere heights start where each sphere just touches the ground (3 mm in) at its
  // lowest point over the first trial's stance, within its bounds: the data put the foot where
  // the default layout's spheres would otherwise sit centimetres deep in the floor.
  const bool heights_free = mode != StudyMode::Validate &&
                            std::find(study.contact_calibrate.begin(), study.contact_calibrate.end(), "positions") !=
                                study.contact_calibrate.end();
  if (heights_free) {
    const auto& T0 = trials.front();
    for (auto& sp : layout.spheres) {
      const int body = spec.find_body(sp.body);
      for (int pass = 0; pass < 3; ++pass) {
        double lowest = 1e9;
        Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
        for (Eigen::Index k = 0; k < T0.time.size(); ++k) {
          if (T0.time[k] < T0.stance.touchdown || T0.time[k] > T0.stance.takeoff) continue;
          const Eigen::VectorXd q = T0.q.row(k).transpose();
          const double y = mb.calc_station_position(q, body, sp.location).y();
          if (y < lowest) {
            lowest = y;
            axis = mb.calc_body_poses(q)[static_cast<size_t>(body)].R.row(1).transpose();
          }
        }
        if (lowest > 1e8) break;
        const double shift = lowest - (layout.params.radius - 0.003);
        sp.location -= shift * axis / axis.squaredNorm();
        sp.location = sp.location.cwiseMax(sp.lower).cwiseMin(sp.upper);
      }
    }
    if (log) *log << "contact: calibrated sphere heights start where each sphere touches the ground during the stance\n";
  }
  effects::FootContact contact(spec, layout);
  std::vector<std::shared_ptr<effects::Effect>> effects;
  std::shared_ptr<effects::AerodynamicDrag> drag;
  std::shared_ptr<effects::MtpSpring> spring;
  if (study.drag) {
    effects::AerodynamicDrag::Options d;
    d.height = study.height;
    d.wind = study.drag_wind;
    d.drag_coefficient = study.drag_coefficient;
    drag = std::make_shared<effects::AerodynamicDrag>(mb, d);
    effects.push_back(drag);
  }
  if (study.mtp_spring) {
    std::vector<std::string> mtp;
    for (const char* c : {"mtp_angle_r", "mtp_angle_l"})
      if (spec.find_coordinate(c) >= 0) mtp.push_back(c);
    if (!mtp.empty()) {
      spring = std::make_shared<effects::MtpSpring>(spec, mtp, study.mtp_stiffness);
      effects.push_back(spring);
    }
  }
  if (mode == StudyMode::Validate) {
    toml::table pt;
    try {
      pt = toml::parse_file(ro.parameters);
    } catch (const toml::parse_error& e) {
      throw InputError(ro.parameters + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
    }
    {  // a calibration that did not converge marks its parameters file so (its first line)
      std::ifstream in(ro.parameters);
      std::string first;
      std::getline(in, first);
      if (log && first.find("NOT CONVERGED") != std::string::npos)
        *log << "warning: " << ro.parameters << " comes from a calibration that did not converge\n";
    }
    std::vector<effects::Effect*> all = {&contact};
    for (auto& e : effects) all.push_back(e.get());
    for (auto&& [ename, node] : pt) {
      effects::Effect* eff = nullptr;
      std::vector<std::string> en;
      for (auto* e : all) {
        en.push_back(e->name());
        if (e->name() == ename.str()) eff = e;
      }
      if (!eff)
        throw InputError(ro.parameters + ": effect '" + std::string(ename.str()) + "' is not in this study (it has: " +
                         [&] {
                           std::string s;
                           for (auto& n : en) s += (s.empty() ? "" : ", ") + n;
                           return s;
                         }() + ")");
      if (!node.is_table()) throw InputError(ro.parameters + ": '" + std::string(ename.str()) + "' must be a table");
      for (auto&& [pname, v] : *node.as_table()) {
        auto val = v.value<double>();
        if (!val) throw InputError(ro.parameters + ": '" + std::string(ename.str()) + "." + std::string(pname.str()) + "' must be a number");
        eff->set_value(std::string(pname.str()), *val);
      }
    }
  } else {
    std::vector<std::string> pnames;
    for (const auto& p : contact.parameters()) pnames.push_back(p.name);
    for (const auto& c : study.contact_calibrate) {
      if (c == "positions") {
        for (const auto& p : contact.parameters())
          if (p.name != "stiffness" && p.name != "dissipation") contact.set_calibrate(p.name, true);
      } else {
        contact.set_calibrate(c, true);  // names the nearest valid parameter when unknown
      }
    }
    if (drag && study.drag_calibrate) drag->set_calibrate("drag_coefficient", true);
    if (spring && study.mtp_calibrate) spring->set_calibrate("stiffness", true);
  }

  // The MTU polynomials hold inside the box they were fitted over (fit-polynomials' default
  // sampling ranges); the coordinates they use stay inside it.
  problem::TrackingOptions options = study.options;
  for (const auto& [c, f] : options.coordinate_weights)
    if (spec.find_coordinate(c) < 0) {
      const std::string hint = text::nearest(c, spec.coordinate_names());
      throw InputError(study.file + ": weights.coordinates names coordinate '" + c + "', which " + study.model + " does not have" +
                       (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
    }
  if (muscles) {
    const auto box = default_sampling_ranges(spec);
    for (const auto& p : muscles->paths)
      for (const auto& c : p.coordinates) options.coordinate_limits[c] = box.at(c);
  }
  ps.problem = std::make_unique<problem::TrackingProblem>(mb, muscles.get(), contact, effects, tracked, options);
  if (!study.warm_start.empty()) {
    int matched = 0;
    ps.problem->set_initial_guess(warm_start_guess(*ps.problem, study.warm_start, &matched));
    if (log) {
      *log << "warm start: " << matched << " of " << ps.problem->num_variables() << " variables from";
      for (const auto& f : study.warm_start) *log << " " << f;
      *log << "\n";
    }
  }
  return ps;
}

RunResult run_study(const Study& study, StudyMode mode, const RunOptions& ro) {
  const auto t_start = std::chrono::steady_clock::now();
  std::ostream* log = ro.progress;
  const std::string out = ro.output.empty() ? study.output : ro.output;
  make_output_folder(out, ro.force);
  text::write_file_atomic(out + "/study.toml", study.text);
  PreparedStudy ps = prepare_study(study, mode, ro, out);
  const auto& P = *ps.problem;
  const auto& spec = ps.model->spec();
  const auto& tracked = ps.tracked;
  const auto& muscles = ps.muscles;
  const auto scaled = nlp::ScaledNlp::from_bounds(P, P.row_scale());
  nlp::SolverOptions so = study.solver;
  so.ipopt["output_file"] = out + "/ipopt_log.txt";
  so.ipopt["file_print_level"] = std::to_string(std::max(0, so.print_level));
  so.print_level = 0;
  std::ostringstream progress_log;
  auto line = [&](const nlp::IterationInfo& it) {
    std::ostringstream s;
    s << std::setw(5) << it.iteration << "  " << std::scientific << std::setprecision(4) << std::setw(11)
      << it.objective << "  " << std::setw(9) << std::setprecision(2) << it.infeasibility << "  " << std::setw(9)
      << it.dual_infeasibility << "  " << std::fixed << std::setprecision(1) << std::setw(7) << it.elapsed_s << " s";
    return s.str();
  };
  const std::string header = " iter    objective     inf_pr     inf_du    elapsed";
  progress_log << header << "\n";
  bool stopped_early = false, interrupted = false;
  if (log) *log << "solving: " << P.num_variables() << " variables, " << P.num_constraints() << " constraints\n"
                << header << "\n";
  so.progress = [&](const nlp::IterationInfo& it) {
    const std::string l = line(it);
    progress_log << l << "\n";
    const bool keep = it.iteration % 10 == 0 || it.iteration < 5;
    if (log && ro.live) *log << "\r" << l << "\033[K" << (keep ? "\n" : "") << std::flush;
    else if (log && keep) *log << l << std::endl;
    if (ro.interrupt && ro.interrupt->load()) {
      interrupted = true;
      return false;
    }
    if (study.stop_at_infeasibility > 0 && !it.restoration && it.iteration > 0 &&
        it.infeasibility <= study.stop_at_infeasibility) {
      stopped_early = true;
      return false;
    }
    return true;
  };
  auto res = nlp::solve(scaled, so);
  if (interrupted) {
    res.status = "interrupted: the last iterate is written";
  } else if (stopped_early) {
    std::ostringstream s;
    s << "stopped at inf_pr <= " << study.stop_at_infeasibility << " (solver.stop_at_infeasibility)";
    res.status = s.str();
  }
  if (log && ro.live) *log << "\r\033[K" << std::flush;  // the last in-place line
  const Eigen::VectorXd x = scaled.to_inner(res.x);
  write_solution(out + "/solution.csv", P, x);
  progress_log << "status: " << res.status << "\n";
  // Where the result is infeasible: the largest scaled violation per constraint group (the
  // units Ipopt's inf_pr uses), and the row it sits at.
  const auto violations = constraint_violations(P, scaled, res.x);
  progress_log << "largest scaled constraint violation per group:\n";
  for (const auto& v : violations)
    progress_log << "  " << std::left << std::setw(24) << v.group << std::right << std::scientific << std::setprecision(3)
                 << v.violation << "  at " << v.at << "\n";
  // Where bounds hold the result: every series with variables on a bound (eq. 108).
  const auto on_bounds = active_bounds(P, scaled, res.x);
  progress_log << "variables on a bound (within 1e-4 of the half-range), by series:";
  if (on_bounds.empty()) progress_log << " none";
  progress_log << "\n";
  for (const auto& b : on_bounds) {
    progress_log << "  " << std::left << std::setw(44) << b.series << std::right << (b.upper ? " upper" : " lower");
    if (!b.nodes.empty()) {
      progress_log << " at " << b.nodes.size() << " node" << (b.nodes.size() > 1 ? "s:" : ":");
      for (const int n : b.nodes) progress_log << " " << n;
    }
    progress_log << "\n";
  }
  text::write_file_atomic(out + "/solver_log.txt", progress_log.str());

  // ---- results ----
  RunResult rr;
  rr.converged = res.converged;
  rr.status = res.status;
  rr.interrupted = interrupted;
  rr.iterations = res.iterations;
  rr.objective = res.objective;
  rr.output = out;
  const std::string mark = res.converged ? "" : " NOT CONVERGED";
  const double BW = P.body_weight();
  const auto names = spec.coordinate_names();
  std::vector<std::string> deg_labels;
  std::vector<bool> rot(names.size());
  for (size_t c = 0; c < names.size(); ++c) rot[c] = spec.coordinates[c].motion != model::MotionType::Translational;
  std::ostringstream json, table_txt;
  double worst_force = 0, worst_moment = 0;
  json << "{\n  \"converged\": " << (res.converged ? "true" : "false") << ",\n  \"status\": \"" << json_escape(res.status)
       << "\",\n  \"mode\": \"" << (mode == StudyMode::Track ? "track" : mode == StudyMode::Calibrate ? "calibrate" : "validate")
       << "\",\n  \"iterations\": " << res.iterations << ",\n  \"objective\": " << num(res.objective)
       << ",\n  \"variables\": " << P.num_variables() << ",\n  \"constraints\": " << P.num_constraints()
       << ",\n  \"body_weight_n\": " << num(BW) << ",\n  \"constraint_violation\": {";
  for (size_t k = 0; k < violations.size(); ++k)
    json << (k ? "," : "") << "\n    \"" << json_escape(violations[k].group) << "\": {\"scaled\": "
         << num(violations[k].violation) << ", \"at\": \"" << json_escape(violations[k].at) << "\"}";
  json << "\n  },\n  \"trials\": {";
  std::map<std::string, std::vector<double>> categories;
  for (int t = 0; t < static_cast<int>(tracked.size()); ++t) {
    const auto s = P.solution(x, t);
    const std::string base = out + "/" + s.name;
    // Kinematics (.mot, degrees) and the experimental data they track.
    Eigen::MatrixXd qd = s.q, qe = s.q_exp;
    for (size_t c = 0; c < names.size(); ++c)
      if (rot[c]) {
        qd.col(static_cast<Eigen::Index>(c)) *= kDeg;
        qe.col(static_cast<Eigen::Index>(c)) *= kDeg;
      }
    trial::write_storage(base + "_kinematics.mot", table("Coordinates (simulated)" + mark, names, s.time, qd, true));
    trial::write_storage(base + "_kinematics_experimental.mot", table("Coordinates (experimental, tracked)", names, s.time, qe, true));
    {  // The processed data at their own (motion-capture) sampling rate over the window.
      const Trial& T = ps.trials[static_cast<size_t>(t)];
      Eigen::MatrixXd qm = T.q;
      for (size_t c = 0; c < names.size(); ++c)
        if (rot[c]) qm.col(static_cast<Eigen::Index>(c)) *= kDeg;
      trial::write_storage(base + "_kinematics_measured.mot", table("Coordinates (processed data)", names, T.time, qm, true));
      trial::write_storage(base + "_moments_measured.sto", T.joint_moments);
      const std::string foot = study.trials[static_cast<size_t>(t)].foot;
      for (const auto& g : T.grf) {
        if (g.foot != foot) continue;
        std::vector<std::string> lab;
        for (const char* k : {"vx", "vy", "vz", "px", "py", "pz"}) lab.push_back("ground_force_" + foot + "_" + k);
        for (const char* k : {"x", "y", "z"}) lab.push_back("ground_torque_" + foot + "_" + k);
        Eigen::MatrixXd G(T.time.size(), 9);
        G << g.force, g.cop, g.moment;
        trial::write_storage(base + "_grf_measured.mot", table("GRF (processed data)", lab, T.time, G, false));
      }
      if (T.emg.data.cols() > 0) trial::write_storage(base + "_emg_measured.sto", T.emg);
    }
    // GRF (.mot, OpenSim names) with the centre of pressure from force and moment.
    const std::string f = study.trials[static_cast<size_t>(t)].foot;
    std::vector<std::string> gl;
    for (const char* k : {"vx", "vy", "vz", "px", "py", "pz"}) gl.push_back("ground_force_" + f + "_" + k);
    for (const char* k : {"x", "y", "z"}) gl.push_back("ground_torque_" + f + "_" + k);
    auto grf_table = [&](const Eigen::MatrixXd& F, const Eigen::MatrixXd& M) {
      const Eigen::Vector3d c0 = tracked[static_cast<size_t>(t)].moment_point;
      Eigen::MatrixXd G(F.rows(), 9);
      for (Eigen::Index i = 0; i < F.rows(); ++i) {
        const Eigen::Vector3d Fi = F.row(i).transpose(), Mi = M.row(i).transpose();
        Eigen::Vector3d p = c0, T = Eigen::Vector3d::Zero();
        if (Fi.y() > 20) {
          p.x() += Mi.z() / Fi.y();
          p.z() -= Mi.x() / Fi.y();
          T.y() = Mi.y() - ((p - c0).cross(Fi)).y();
        }
        G.row(i) << Fi.transpose(), p.transpose(), T.transpose();
      }
      return G;
    };
    trial::write_storage(base + "_grf.mot", table("GRF (simulated)" + mark, gl, s.time, grf_table(s.grf_force, s.grf_moment), false));
    trial::write_storage(base + "_grf_experimental.mot",
                         table("GRF (experimental, tracked)", gl, s.time, grf_table(s.grf_force_exp, s.grf_moment_exp), false));
    std::vector<std::string> ml;
    for (size_t c = 0; c < names.size(); ++c) ml.push_back(names[c] + (rot[c] ? "_moment" : "_force"));
    trial::write_storage(base + "_moments.sto", table("Joint moments (simulated)" + mark, ml, s.time, s.joint_moments, false));
    trial::write_storage(base + "_moments_experimental.sto",
                         table("Joint moments (inverse dynamics of the data)", ml, s.time, s.joint_moments_exp, false));
    if (muscles) {
      trial::write_storage(base + "_activations.sto", table("Activations" + mark, muscles->names, s.time, s.activation, false));
      trial::write_storage(base + "_tendon_forces.sto",
                           table("Normalised tendon forces" + mark, muscles->names, s.time, s.tendon_force, false));
    }
    // EMG envelopes on the solution's times, and each mapped channel against its MTUs' mean activation.
    std::ostringstream emg_json;
    const auto& emg = ps.trials[static_cast<size_t>(t)].emg;
    if (emg.data.cols() > 0 && emg.time.size() > 1) {
      Eigen::MatrixXd E(s.time.size(), emg.data.cols());
      for (Eigen::Index c = 0; c < emg.data.cols(); ++c) E.col(c) = interpolate_linear(emg.time, emg.data.col(c), s.time);
      trial::write_storage(base + "_emg.sto", table("EMG envelopes (normalised to their maxima)", emg.labels, s.time, E, false));
      const auto& map = study.trials[static_cast<size_t>(t)].emg_muscles;
      int written = 0;
      emg_json << ",\n      \"emg\": {";
      for (size_t c = 0; c < emg.labels.size(); ++c) {
        const std::string& ch = emg.labels[c];
        std::vector<std::string> mtus;
        if (auto it = map.find(ch); it != map.end()) mtus = it->second;
        else if (muscles && std::find(muscles->names.begin(), muscles->names.end(), ch) != muscles->names.end()) mtus = {ch};
        if (mtus.empty() || !muscles) continue;
        Eigen::VectorXd a = Eigen::VectorXd::Zero(s.time.size());
        for (const auto& m : mtus)
          a += s.activation.col(std::find(muscles->names.begin(), muscles->names.end(), m) - muscles->names.begin());
        a /= static_cast<double>(mtus.size());
        const Eigen::VectorXd e = E.col(static_cast<Eigen::Index>(c));
        const Eigen::VectorXd da = a.array() - a.mean(), de = e.array() - e.mean();
        const double den = da.norm() * de.norm();
        const double r = den > 0 ? da.dot(de) / den : std::numeric_limits<double>::quiet_NaN();
        emg_json << (written++ ? "," : "") << "\n        \"" << json_escape(ch) << "\": {\"muscles\": [";
        for (size_t k = 0; k < mtus.size(); ++k) emg_json << (k ? ", " : "") << "\"" << json_escape(mtus[k]) << "\"";
        emg_json << "], \"correlation\": " << num(r) << "}";
      }
      emg_json << (written ? "\n      }" : "}");
    }
    std::vector<std::string> al;
    for (const auto& c : P.reserve_coordinates()) al.push_back(c + "_reserve");
    for (const auto& c : P.torque_coordinates()) al.push_back(c + "_actuator");
    Eigen::MatrixXd A(s.time.size(), static_cast<Eigen::Index>(al.size()));
    A << s.reserves, s.torques;
    trial::write_storage(base + "_actuators.sto", table("Reserve and upper-limb actuators [N m]" + mark, al, s.time, A, false));
    // RMSD (the paper's Tables 1–3).
    Rmsd R;
    const Eigen::Index N = s.time.size() - 1;  // interval starts 0..N−1 for controls
    std::vector<double> pel_ang, pel_tr, ll_ang, trunk_ang, ul_ang, ll_mom;
    for (size_t c = 0; c < names.size(); ++c) {
      const auto ci = static_cast<Eigen::Index>(c);
      const bool untracked = std::find(s.untracked.begin(), s.untracked.end(), static_cast<int>(c)) != s.untracked.end();
      // An untracked coordinate (locked in IK, so not measured) has no tracking error: null, left out of the means.
      const double e = untracked ? std::numeric_limits<double>::quiet_NaN() : rms(qd.col(ci) - qe.col(ci)) * (rot[c] ? 1.0 : 100.0);
      R.add("q." + names[c] + (rot[c] ? "_deg" : "_cm"), e);
      if (untracked) continue;
      const std::string& n = names[c];
      const bool pelvis = n.rfind("pelvis_", 0) == 0, lumbar = n.rfind("lumbar", 0) == 0;
      const bool upper = n.find("arm") != std::string::npos || n.find("elbow") != std::string::npos ||
                         n.find("pro_sup") != std::string::npos || n.find("wrist") != std::string::npos;
      if (pelvis) (rot[c] ? pel_ang : pel_tr).push_back(e);
      else if (lumbar) trunk_ang.push_back(e);
      else if (upper) ul_ang.push_back(e);
      else ll_ang.push_back(e);
    }
    const char* ax[3] = {"x", "y", "z"};
    double grf_bw = 0, grf_pc = 0;
    int n_pc = 0;
    for (int a = 0; a < 3; ++a) {
      const Eigen::VectorXd d = (s.grf_force.col(a) - s.grf_force_exp.col(a)).head(N);
      // % of the component's largest |value|; undefined (null) for a component below 1 % of body weight.
      const double peak = s.grf_force_exp.col(a).head(N).cwiseAbs().maxCoeff();
      const double pc = peak > 0.01 * BW ? 100 * rms(d) / peak : std::numeric_limits<double>::quiet_NaN();
      R.add(std::string("grf.f") + ax[a] + "_bw", rms(d) / BW);
      R.add(std::string("grf.f") + ax[a] + "_percent", pc);
      grf_bw += rms(d) / BW / 3;
      if (std::isfinite(pc)) {
        grf_pc += pc;
        ++n_pc;
      }
    }
    grf_pc = n_pc ? grf_pc / n_pc : 0.0;
    for (int a = 0; a < 3; ++a)
      R.add(std::string("grf.m") + ax[a] + "_nm", rms((s.grf_moment.col(a) - s.grf_moment_exp.col(a)).head(N)));
    for (size_t c = 0; c < names.size(); ++c) {
      const std::string& n = names[c];
      if (n.rfind("pelvis_", 0) == 0 || n.find("mtp") != std::string::npos) continue;
      const auto ci = static_cast<Eigen::Index>(c);
      const double e = rms((s.joint_moments.col(ci) - s.joint_moments_exp.col(ci)).head(N));
      R.add("moment." + n + "_nm", e);
      const bool upper = n.find("arm") != std::string::npos || n.find("elbow") != std::string::npos ||
                         n.find("pro_sup") != std::string::npos || n.find("wrist") != std::string::npos;
      if (!upper && n.rfind("lumbar", 0) != 0) ll_mom.push_back(e);
    }
    auto mean = [](const std::vector<double>& v) {
      return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    };
    std::vector<std::pair<std::string, double>> cats = {
        {"pelvis_angles_deg", mean(pel_ang)},        {"pelvis_translations_cm", mean(pel_tr)},
        {"lower_limb_angles_deg", mean(ll_ang)},     {"trunk_angles_deg", mean(trunk_ang)},
        {"upper_limb_angles_deg", mean(ul_ang)},     {"grf_bw", grf_bw},
        {"grf_percent", grf_pc},                     {"lower_limb_moments_nm", mean(ll_mom)}};
    // Dynamic consistency: the largest pelvis residual.
    double wf = 0, wm = 0;
    for (Eigen::Index i = 0; i < N; ++i)
      for (Eigen::Index k = 0; k < s.pelvis_residuals.cols(); ++k) {
        const int c = spec.joints.front().coordinates[static_cast<size_t>(k)];
        (rot[static_cast<size_t>(c)] ? wm : wf) = std::max(rot[static_cast<size_t>(c)] ? wm : wf, std::abs(s.pelvis_residuals(i, k)));
      }
    worst_force = std::max(worst_force, wf);
    worst_moment = std::max(worst_moment, wm);
    const double vgrf = [&] {
      for (const auto& [k, v] : R.entries)
        if (k == "grf.fy_percent") return v;
      return 0.0;
    }();
    std::ostringstream csv;
    csv << "variable,rmsd\n";
    for (const auto& [k, v] : R.entries) csv << k << "," << num(v) << "\n";
    for (const auto& [k, v] : cats) csv << "category." << k << "," << num(v) << "\n";
    text::write_file_atomic(base + "_rmsd.csv", csv.str());
    json << (t ? "," : "") << "\n    \"" << json_escape(s.name) << "\": {\n      \"window_s\": [" << num(s.time[0]) << ", "
         << num(s.time[N]) << "],\n      \"touchdown_s\": " << num(tracked[static_cast<size_t>(t)].touchdown)
         << ",\n      \"takeoff_s\": " << num(tracked[static_cast<size_t>(t)].takeoff)
         << ",\n      \"max_pelvis_residual_force_n\": " << num(wf) << ",\n      \"max_pelvis_residual_moment_nm\": " << num(wm)
         << ",\n      \"rmsd\": {";
    for (size_t k = 0; k < R.entries.size(); ++k)
      json << (k ? "," : "") << "\n        \"" << R.entries[k].first << "\": " << num(R.entries[k].second);
    json << "\n      },\n      \"categories\": {";
    for (size_t k = 0; k < cats.size(); ++k) {
      json << (k ? "," : "") << "\n        \"" << cats[k].first << "\": " << num(cats[k].second);
      categories[cats[k].first].push_back(cats[k].second);
    }
    json << "\n      }" << emg_json.str() << "\n    }";
    table_txt << "trial " << s.name << ": pelvis angles " << std::fixed << std::setprecision(2) << cats[0].second
              << " deg, pelvis translations " << cats[1].second << " cm, lower-limb angles " << cats[2].second
              << " deg, GRF " << std::setprecision(3) << grf_bw << " BW (" << std::setprecision(1) << grf_pc
              << " %; vertical " << vgrf << " %), lower-limb moments " << std::setprecision(1) << cats[7].second
              << " N m, largest pelvis residual " << std::setprecision(4) << wf / BW << " BW\n";
  }
  const double height = study.height;
  rr.max_pelvis_residual_bw = std::max(worst_force / BW, worst_moment / (BW * height));
  json << "\n  },\n  \"max_pelvis_residual_bw\": " << num(rr.max_pelvis_residual_bw)
       << ",\n  \"max_pelvis_residual_force_bw\": " << num(worst_force / BW)
       << ",\n  \"max_pelvis_residual_moment_bw_height\": " << num(worst_moment / (BW * height)) << ",\n  \"rmsd\": {";
  // The RMSD table keyed by variable name: the first trial's entries, plus category means over trials.
  {
    std::ifstream first(out + "/" + tracked.front().name + "_rmsd.csv");
    std::string l;
    std::getline(first, l);
    bool comma = false;
    while (std::getline(first, l)) {
      const auto k = l.find(',');
      if (l.rfind("category.", 0) == 0) continue;
      json << (comma ? "," : "") << "\n    \"" << l.substr(0, k) << "\": " << l.substr(k + 1);
      comma = true;
    }
    for (const auto& [k, v] : categories)
      json << ",\n    \"" << k << "\": " << num(std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()));
  }
  json << "\n  },\n  \"parameters\": {";
  const auto pn = P.parameter_names();
  const Eigen::VectorXd pv = P.parameter_values(x);
  for (size_t k = 0; k < pn.size(); ++k) json << (k ? "," : "") << "\n    \"" << pn[k] << "\": " << num(pv[static_cast<Eigen::Index>(k)]);
  // Calibrated parameters, read back by `validate`: every parameter of every effect at its value.
  std::ostringstream params;
  params << "# sprintsim calibrated parameters" << (res.converged ? "" : " (NOT CONVERGED)") << "\n";
  const auto& c_sol = P.contact_with(x);
  std::vector<const effects::Effect*> all = {&c_sol};
  for (const auto& e : P.effects_with(x)) all.push_back(e.get());
  for (const auto* e : all) {
    params << "\n[" << e->name() << "]\n";
    for (const auto& p : e->parameters()) params << p.name << " = " << std::setprecision(17) << p.value << "  # " << p.unit << "\n";
  }
  text::write_file_atomic(out + "/parameters.toml", params.str());
  contact::write_foot_layout(out + "/contact_layout.xml", c_sol.layout());
  rr.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  json << "\n  },\n  \"solve_seconds\": " << num(res.elapsed_s) << ",\n  \"wall_seconds\": " << num(rr.wall_seconds) << "\n}\n";
  text::write_file_atomic(out + "/summary.json", json.str());
  std::ostringstream summary;
  summary << (res.converged ? "converged" : "NOT CONVERGED") << " (" << res.status << ") in " << res.iterations
          << " iterations, " << std::fixed << std::setprecision(1) << rr.wall_seconds << " s; objective "
          << std::scientific << std::setprecision(4) << res.objective << "\n"
          << table_txt.str() << "results: " << out << "\n";
  rr.summary_table = summary.str();
  return rr;
}

}  // namespace sprintsim::study
