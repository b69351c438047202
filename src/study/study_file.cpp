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

}  // namespace sprintsim::study
