// The study file's schema: one table of every key, which drives the reader (study_file.cpp),
// `track_sprint study-keys` and docs/study.md. Each key's default is what a default-constructed
// Study (or StudyTrial) holds; its checks are stated once, here.
#include "schema.hpp"

#include <filesystem>
#include <iomanip>
#include <sstream>

namespace sprintsim::study {

namespace {

using text::format_number;

/// A TOML basic string.
std::string quote(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

/// An inline table of Ipopt options, name = string or number, kept as text (numbers exactly).
void read_ipopt_options(const Reader& R, const toml::node& n, const std::string& where, std::map<std::string, std::string>& out) {
  if (!n.is_table()) R.fail(&n, "'" + where + "' must be a table, found " + Reader::type_name(n));
  for (auto&& [key, v] : *n.as_table()) {
    const std::string k = where + "." + std::string(key.str());
    std::ostringstream val;
    if (v.is_string()) val << *v.value<std::string>();
    else if (v.is_integer()) val << *v.value<int64_t>();
    else if (v.is_floating_point()) val << std::setprecision(17) << R.as_number(v, k);
    else R.fail(&v, "'" + k + "' must be a string or a number");
    out[std::string(key.str())] = val.str();
  }
}

/// name = "value" pairs as an inline table (Ipopt options keep their text).
std::string string_table(const std::map<std::string, std::string>& m) {
  std::string o;
  for (const auto& [k, v] : m) o += (o.empty() ? "{ " : ", ") + k + " = " + quote(v);
  return o.empty() ? std::string("{}") : o + " }";
}

std::string list(const std::vector<std::string>& v) {
  std::string o = "[";
  for (size_t k = 0; k < v.size(); ++k) o += (k ? ", " : "") + quote(v[k]);
  return o + "]";
}

/// A check on a number: in [lo, hi] (open ends where said), or a message of its own.
struct Range {
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false, hi_open = false;
  const char* message = nullptr;  ///< replaces "must be in ..." when set

  bool holds(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string expected() const {
    if (message) return message;
    if (std::isinf(hi)) return std::string("must be ") + (lo_open ? "> " : ">= ") + format_number(lo);
    if (std::isinf(lo)) return std::string("must be ") + (hi_open ? "< " : "<= ") + format_number(hi);
    return std::string("must be in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + (hi_open ? ")" : "]");
  }
};
const Range kAny{};
const Range kNonNegative{0};
const Range kPositive{0, INFINITY, true};

template <class T>
using Ref = std::function<T&(Study&, StudyTrial&)>;

/// Every number of a study within the magnitude the input files are held to (text::kMaxMagnitude):
/// no physical setting of the method is larger, and larger ones overflow the objective.
static_assert(text::kMaxMagnitude == 1e9, "the message below quotes the limit");
void check_magnitude(const Reader& R, const toml::node& n, const std::string& where, double v) {
  if (std::abs(v) > text::kMaxMagnitude)
    R.fail(&n, "'" + where + "' = " + format_number(v) + ", expected a number of magnitude at most 1e9");
}

Field number(const char* key, Ref<double> ref, Range range, const char* doc, const char* note = nullptr) {
  return {key, doc,
          [ref, range](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            const double v = R.as_number(n, where);
            if (!range.holds(v)) R.fail(&n, "'" + where + "' " + range.expected() + ", found " + format_number(v));
            check_magnitude(R, n, where, v);
            ref(s, t) = v;
          },
          [ref](Study& s, StudyTrial& t) { return format_number(ref(s, t)); }, note};
}

Field integer(const char* key, Ref<int> ref, Range range, const char* doc) {
  return {key, doc,
          [ref, range](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            const int v = R.as_integer(n, where);
            if (!range.holds(v)) R.fail(&n, "'" + where + "' " + range.expected() + ", found " + std::to_string(v));
            ref(s, t) = v;
          },
          [ref](Study& s, StudyTrial& t) { return std::to_string(ref(s, t)); }, nullptr};
}

Field boolean(const char* key, Ref<bool> ref, const char* doc) {
  return {key, doc,
          [ref](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            ref(s, t) = R.as_boolean(n, where);
          },
          [ref](Study& s, StudyTrial& t) { return std::string(ref(s, t) ? "true" : "false"); }, nullptr};
}

/// A string; `choices` (when given) are the only values allowed.
Field string(const char* key, Ref<std::string> ref, std::vector<std::string> choices, const char* doc,
             const char* note = nullptr) {
  return {key, doc,
          [ref, choices](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            const std::string v = R.as_string(n, where);
            if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
              std::string c;
              for (size_t k = 0; k < choices.size(); ++k)
                c += (k ? (k + 1 == choices.size() ? " or " : ", ") : "") + quote(choices[k]);
              R.fail(&n, "'" + where + "' = " + quote(v) + ": expected " + c);
            }
            ref(s, t) = v;
          },
          [ref](Study& s, StudyTrial& t) { return quote(ref(s, t)); }, note};
}

/// A file path, relative to the study file's folder.
Field path(const char* key, Ref<std::string> ref, const char* doc, const char* note = nullptr) {
  return {key, doc,
          [ref](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            ref(s, t) = resolve_path(s.directory, R.as_string(n, where));
          },
          [ref](Study& s, StudyTrial& t) { return quote(ref(s, t)); }, note};
}

Field strings(const char* key, Ref<std::vector<std::string>> ref, const char* doc, bool paths = false) {
  return {key, doc,
          [ref, paths](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            auto v = R.as_strings(n, where);
            if (paths)
              for (auto& f : v) f = resolve_path(s.directory, f);
            ref(s, t) = v;
          },
          [ref](Study& s, StudyTrial& t) { return list(ref(s, t)); }, nullptr};
}

/// An inline table name = number (e.g. weights.coordinates, trial.ik_locks).
Field number_table(const char* key, Ref<std::map<std::string, double>> ref, Range range, const char* doc) {
  return {key, doc,
          [ref, range](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            if (!n.is_table()) R.fail(&n, "'" + where + "' must be a table, found " + Reader::type_name(n));
            for (auto&& [k, v] : *n.as_table()) {
              const std::string kk = where + "." + std::string(k.str());
              const double x = R.as_number(v, kk);
              if (!range.holds(x)) R.fail(&v, "'" + kk + "' " + range.expected() + ", found " + format_number(x));
              check_magnitude(R, v, kk, x);
              ref(s, t)[std::string(k.str())] = x;
            }
          },
          [ref](Study& s, StudyTrial& t) {
            std::string o;
            for (const auto& [k, v] : ref(s, t)) o += (o.empty() ? "{ " : ", ") + k + " = " + format_number(v);
            return o.empty() ? std::string("{}") : o + " }";
          },
          nullptr};
}

/// { value, lower, upper } of a contact parameter: each >= 0, lower <= upper, value inside.
Field bounded(const char* key, Ref<contact::BoundedValue> ref, const char* doc, const char* note) {
  return {key, doc,
          [ref](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial& t) {
            if (!n.is_table()) R.fail(&n, "'" + where + "' must be a table, found " + Reader::type_name(n));
            const auto& b = *n.as_table();
            R.check_keys(b, where, {"value", "lower", "upper"});
            contact::BoundedValue& o = ref(s, t);
            double* member[3] = {&o.value, &o.lower, &o.upper};
            const char* names[3] = {"value", "lower", "upper"};
            for (int k = 0; k < 3; ++k)
              if (const toml::node* e = b.get(names[k])) {
                const std::string kk = where + "." + names[k];
                *member[k] = R.as_number(*e, kk);
                if (!(*member[k] >= 0)) R.fail(e, "'" + kk + "' must be >= 0, found " + format_number(*member[k]));
                check_magnitude(R, *e, kk, *member[k]);
              }
            const double lo = std::isnan(o.lower) ? -INFINITY : o.lower, hi = std::isnan(o.upper) ? INFINITY : o.upper;
            if (lo > hi)
              R.fail(b.get("lower"), "'" + where + ".lower' (" + std::to_string(lo) + ") is above its upper bound (" + std::to_string(hi) + ")");
            if (!std::isnan(o.value) && (o.value < lo || o.value > hi))
              R.fail(b.get("value"), "'" + where + ".value' (" + std::to_string(o.value) + ") is outside [" + std::to_string(lo) +
                                         ", " + std::to_string(hi) + "]");
          },
          [ref](Study& s, StudyTrial& t) {
            const contact::BoundedValue& b = ref(s, t);
            std::string o;
            for (const auto& [name, v] : {std::pair{"value", b.value}, std::pair{"lower", b.lower}, std::pair{"upper", b.upper}})
              if (!std::isnan(v)) o += (o.empty() ? "{ " : ", ") + std::string(name) + " = " + format_number(v);
            return o.empty() ? std::string("{}") : o + " }";
          },
          note};
}

}  // namespace

std::string resolve_path(const std::string& dir, const std::string& p) {
  if (p.empty() || p[0] == '/') return p;
  return std::filesystem::path(dir + "/" + p).lexically_normal().string();
}

/// [model]: the OpenSim model and the muscle model
static std::vector<Field> model_fields() {
  using S = Study&;
  using T = StudyTrial&;
  return {
    path("model.file", [](S s, T) -> std::string& { return s.model; }, "OpenSim model (.osim, 3.x or 4.x)", "(required)"),
    path("model.polynomials", [](S s, T) -> std::string& { return s.polynomials; },
         "MTU polynomial file from `track_sprint fit-polynomials`", "(fit now)"),
    boolean("model.muscles", [](S s, T) -> bool& { return s.muscles; }, "false: every non-pelvis coordinate torque-driven (no MTUs)"),
    number("model.strength_scale", [](S s, T) -> double& { return s.strength_scale; }, kPositive,
           "factor on every maximal isometric force (the paper's 2)"),
    number("model.max_contraction_velocity", [](S s, T) -> double& { return s.max_contraction_velocity; }, kPositive,
           "[optimal fibre lengths/s]"),
    number("model.passive_zero_length", [](S s, T) -> double& { return s.passive_zero_length; }, Range{0, 1},
           "normalised fibre length where the passive force-length curve is zero (eq. 61a), in [0, 1]: 1 is De Groote "
           "2016's curve (slightly negative below 1, as the paper's), 0.2 keeps it >= 0 above 0.2"),
    number("model.fiber_damping", [](S s, T) -> double& { return s.fiber_damping; }, kNonNegative,
           "β of the Hill equilibrium (eq. 69; Falisse et al. 2019): the fibre's damping force β ṽ, >= 0"),
    number("model.height", [](S s, T) -> double& { return s.height; }, Range{0.5, 3.0},
           "[m] athlete height: drag frontal area, moment-row scaling"),
    number_table("model.mass_scale", [](S s, T) -> std::map<std::string, double>& { return s.mass_scale; },
                 Range{0.1, 10.0}, "inline table segment group = factor on its bodies' masses and inertias; groups "
                 "from the model's tree: pelvis, trunk (torso, head, arms), thighs, shanks, feet"),
    number("model.trunk_com_shift", [](S s, T) -> double& { return s.trunk_com_shift; }, Range{-0.2, 0.2},
           "[m] shift of the trunk's first body's (the torso's) centre of mass along its y axis"),
  };
}

/// [contact]: the foot-ground contact
static std::vector<Field> contact_fields() {
  using S = Study&;
  using T = StudyTrial&;
  return {
    path("contact.layout", [](S s, T) -> std::string& { return s.contact_layout; },
         "contact sphere layout .xml (track_sprint writes one per run)", "(default)"),
    number("contact.transition_velocity", [](S s, T) -> double& { return s.contact_transition_velocity; }, kNonNegative,
           "[m/s] friction transition velocity of every sphere; larger is smoother (continuation), the paper's 0.001",
           "(the layout's: 0.001)"),
    number("contact.friction_smoothing", [](S s, T) -> double& { return s.contact_friction_smoothing; }, Range{0, 1},
           "[-] eps of a smooth min(v_slip / v_t, 1) in the friction law (docs/theory.md eq. 37a); 0 (Simbody's exact "
           "min, whose kink at v_slip = v_t can make Newton steps cycle) or the layout's <friction_smoothing>",
           "(the layout's: 0)"),
    boolean("contact.prefit", [](S s, T) -> bool& { return s.contact_prefit; },
            "fit the calibrated contact parameters to the measured GRF at the measured kinematics before the solve "
            "(docs/theory.md \"The contact pre-fit\"); false: start from the layout's values"),
    strings("contact.calibrate", [](S s, T) -> std::vector<std::string>& { return s.contact_calibrate; },
            "contact parameters free in track/calibrate: groups or names like \"s1_x\"; [] fixes all"),
    bounded("contact.stiffness", [](S s, T) -> contact::BoundedValue& { return s.contact_stiffness; },
            "[N/m^2] { value = V, lower = L, upper = U } (any of the three) replaces the layout's initial value and "
            "bounds of the shared stiffness",
            "(the layout's: 1e6 in [1e5, 1e7])"),
    bounded("contact.dissipation", [](S s, T) -> contact::BoundedValue& { return s.contact_dissipation; },
            "[s/m] { value, lower, upper } as contact.stiffness, for the shared Hunt-Crossley dissipation",
            "(the layout's: 0.5 in [0.01, 2])"),
  };
}

/// [effects.*]: drag and the MTP spring
static std::vector<Field> effects_fields() {
  using S = Study&;
  using T = StudyTrial&;
  return {
    boolean("effects.drag.enabled", [](S s, T) -> bool& { return s.drag; }, "aerodynamic drag (Samozino et al. 2016) at the pelvis"),
    number("effects.drag.wind", [](S s, T) -> double& { return s.drag_wind; }, kAny, "[m/s] tail wind positive"),
    number("effects.drag.drag_coefficient", [](S s, T) -> double& { return s.drag_coefficient; }, kNonNegative, "[-]"),
    boolean("effects.drag.calibrate", [](S s, T) -> bool& { return s.drag_calibrate; }, "calibrate the drag coefficient"),
    boolean("effects.mtp_spring.enabled", [](S s, T) -> bool& { return s.mtp_spring; },
            "linear MTP springs (the paper's 65 N m/rad) on the MTP joints of the model's tree"),
    number("effects.mtp_spring.stiffness", [](S s, T) -> double& { return s.mtp_stiffness; }, kNonNegative, "[N m/rad]"),
    boolean("effects.mtp_spring.calibrate", [](S s, T) -> bool& { return s.mtp_calibrate; }, "calibrate the stiffness"),
  };
}

/// [[trial]]: each trial, its files and processing
static std::vector<Field> trial_fields() {
  using S = Study&;
  using T = StudyTrial&;
  return {
    string("trial.name", [](S, T t) -> std::string& { return t.name; }, {}, "name used in files and tables (array of [[trial]] tables)",
           "(trial<k>)"),
    path("trial.kinematics", [](S, T t) -> std::string& { return t.kinematics; }, "coordinates .mot (IK result); or"),
    path("trial.markers", [](S, T t) -> std::string& { return t.markers; },
         "markers .trc: inverse kinematics is run first (over the whole file)"),
    path("trial.loads", [](S, T t) -> std::string& { return t.loads; }, "ExternalLoads .xml naming the GRF .mot", "(required)"),
    string("trial.foot", [](S, T t) -> std::string& { return t.foot; }, {"r", "l"}, "stance foot (contact spheres go on it)"),
    integer("trial.stance", [](S, T t) -> int& { return t.stance; }, kNonNegative,
            "which complete stance of that foot inside the kinematics"),
    integer("trial.intervals", [](S, T t) -> int& { return t.intervals; }, Range{1, 2000},
            "mesh intervals over the window (the paper's 80)"),
    number("trial.kinematics_cutoff", [](S, T t) -> double& { return t.kinematics_cutoff; }, kAny,
           "[Hz] zero-lag Butterworth; <= 0: none"),
    number("trial.grf_cutoff", [](S, T t) -> double& { return t.grf_cutoff; }, kAny, "[Hz]"),
    number("trial.grf_time_offset", [](S, T t) -> double& { return t.grf_time_offset; },
           Range{-0.1, 0.1, true, true, "must be a delay in seconds below 0.1 in magnitude"},
           "[s] delay of the GRF record behind the kinematics; its times are moved back by it before processing"),
    integer("trial.filter_order", [](S, T t) -> int& { return t.filter_order; }, Range{1, 20}, "Butterworth order"),
    integer("trial.search_frames", [](S, T t) -> int& { return t.search_frames; }, kNonNegative,
            "GRF frames before touchdown and after take-off in the window"),
    number("trial.start", [](S, T t) -> double& { return t.window_start; }, kAny,
           "[s] explicit window start (with trial.end; snapped to motion-capture samples; must hold the stance)",
           "(from the events)"),
    number("trial.end", [](S, T t) -> double& { return t.window_end; }, kAny, "[s] explicit window end", "(from the events)"),
    number_table("trial.ik_locks", [](S, T t) -> std::map<std::string, double>& { return t.ik_locks; }, kAny,
                 "inline table coordinate = value (degrees or m) held during IK"),
    strings("trial.track_constant", [](S, T t) -> std::vector<std::string>& { return t.track_constant; },
            "coordinates tracked although the data hold them constant (by default such a coordinate counts as locked "
            "in IK: free and untracked)"),
    strings("trial.emg", [](S, T t) -> std::vector<std::string>& { return t.emg; },
            "EMG CSV files (envelopes compared with activations)", true),
    Field{"trial.emg_muscles",
          "inline table channel = [\"mtu\", ...]: MTUs whose mean activation an EMG channel is compared with (default: "
          "the MTU named like the channel)",
          [](const Reader& R, const toml::node& n, const std::string& where, Study&, StudyTrial& t) {
            if (!n.is_table()) R.fail(&n, "'" + where + "' must be a table, found " + Reader::type_name(n));
            for (auto&& [key, v] : *n.as_table()) {
              const std::string kk = where + "." + std::string(key.str());
              auto& dst = t.emg_muscles[std::string(key.str())];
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
          },
          [](Study&, StudyTrial& t) {
            std::string o;
            for (const auto& [ch, mtus] : t.emg_muscles) o += (o.empty() ? "{ " : ", ") + ch + " = " + list(mtus);
            return o.empty() ? std::string("{}") : o + " }";
          },
          nullptr},
  };
}

/// [weights]: the objective (the paper's w1..w5 and the added terms)
static std::vector<Field> weights_fields() {
  using S = Study&;
  using T = StudyTrial&;
  return {
    number("weights.kinematics_grf", [](S s, T) -> double& { return s.options.weights.w[0]; }, kNonNegative,
           "w1: tracking of coordinates and GRF"),
    number("weights.grf", [](S s, T) -> double& { return s.options.grf_weight; }, kNonNegative, "multiplier of w1 on the six GRF terms"),
    number("weights.com", [](S s, T) -> double& { return s.options.com_weight; }, kNonNegative,
           "multiplier of w1 on tracking the whole-body centre of mass (the COM of the data's q; 0: off)"),
    number("weights.grf_floor", [](S s, T) -> double& { return s.options.grf_floor_weight; }, kNonNegative,
           "multiplier of w1 on the one-sided penalty of a vertical GRF below grf_floor_fraction of the tracked one (0: off)"),
    number("weights.grf_floor_fraction", [](S s, T) -> double& { return s.options.grf_floor_fraction; }, Range{0, 1},
           "the stance floor's fraction of the tracked vertical GRF, in [0, 1]"),
    number("weights.grf_step", [](S s, T) -> double& { return s.options.grf_step_weight; }, kNonNegative,
           "multiplier of w1 on the squared step of each GRF component between neighbouring mesh points (0: off)"),
    number_table("weights.coordinates", [](S s, T) -> std::map<std::string, double>& { return s.options.coordinate_weights; },
                 kNonNegative, "inline table coordinate = multiplier of w1 on its kinematics term (1 where not named; 0: untracked)"),
    number("weights.joint_moments", [](S s, T) -> double& { return s.options.weights.w[1]; }, kNonNegative,
           "w2: tracking of joint moments"),
    number("weights.effort", [](S s, T) -> double& { return s.options.weights.w[2]; }, kNonNegative,
           "w3: squared activations weighted by maximal isometric force"),
    number("weights.reserves", [](S s, T) -> double& { return s.options.weights.w[3]; }, kNonNegative, "w4: squared reserves / bound"),
    number("weights.controls", [](S s, T) -> double& { return s.options.weights.w[4]; }, kNonNegative,
           "w5: implicit-dynamics controls"),
  };
}

/// [bounds]
static std::vector<Field> bounds_fields() {
  using S = Study&;
  using T = StudyTrial&;
  return {
    number("bounds.reserve", [](S s, T) -> double& { return s.options.reserve_bound; }, Range{0, 1e4, true}, "[N m] lower-limb and trunk reserves"),
    number("bounds.pelvis_wrench", [](S s, T) -> double& { return s.options.pelvis_wrench; }, Range{0, 2},
           "the free-wrench probe: the pelvis residuals freed within +-this x body weight (moments: x height), penalised "
           "as reserves; 0: zero residuals (docs/theory.md eq. 108a)"),
    number("bounds.mtp_reserve", [](S s, T) -> double& { return s.options.mtp_reserve_bound; }, Range{0, 1e4, true}, "[N m] MTP reserves"),
    number("bounds.margin", [](S s, T) -> double& { return s.options.bound_margin; }, Range{0, 10},
           "skeletal bounds: fraction of the experimental range beyond min and max"),
    number("bounds.tendon_force_rate", [](S s, T) -> double& { return s.options.tendon_force_rate_bound; }, Range{0, 1e4, true},
           "[1/s] |dF/dt| of normalised tendon force"),
    number("bounds.activation", [](S s, T) -> double& { return s.options.activation_lower; }, Range{0, 1, true, true},
           "lower bound of every activation, in (0, 1) (Falisse et al. 2019: 0.05)"),
    number("bounds.grf_bw", [](S s, T) -> double& { return s.options.grf_bound_bw; }, Range{0.01, 100},
           "[body weights] per sphere and component"),
  };
}

/// [solver] and [output]
static std::vector<Field> solver_fields() {
  using S = Study&;
  using T = StudyTrial&;
  return {
    string("solver.initial_guess", [](S s, T) -> std::string& { return s.options.initial_guess; }, {"paper", "consistent", "static-optimization"},
           "\"paper\" (u_GRF 0, F and a 0.1), \"consistent\" (contact model's GRF, isometric F) or "
           "\"static-optimization\" (consistent, a and F from a static optimisation of the data's joint moments)"),
    number("solver.tolerance", [](S s, T) -> double& { return s.solver.tolerance; }, kPositive, "Ipopt tol (the paper's)"),
    integer("solver.max_iterations", [](S s, T) -> int& { return s.solver.max_iterations; }, kNonNegative, "Ipopt max_iter; also the cap of every [[solver.stage]]'s own max_iterations"),
    string("solver.hessian", [](S s, T) -> std::string& { return s.hessian; }, {"differenced", "gauss-newton", "limited-memory"},
           "\"differenced\" (forward differences of exact gradients), \"gauss-newton\" (objective only, no constraint "
           "curvature) or \"limited-memory\""),
    Field{"solver.warm_start",
          "start from a previous run: its folder or solution.csv (values interpolated in time onto this mesh; parameters "
          "by name); or an array of them (e.g. one run per trial for a calibration; the first that has a variable gives it)",
          [](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial&) {
            std::vector<std::string> starts = n.is_array() ? R.as_strings(n, where) : std::vector<std::string>{R.as_string(n, where)};
            s.warm_start.clear();
            for (auto& f : starts) {
              if (f.empty()) continue;
              f = resolve_path(s.directory, f);
              if (file_exists(f + "/solution.csv")) f += "/solution.csv";
              else if (!file_exists(f)) R.fail(&n, "'" + where + "': " + f + " does not exist (expected a run folder or its solution.csv)");
              s.warm_start.push_back(f);
            }
          },
          [](Study& s, StudyTrial&) { return list(s.warm_start); }, nullptr},
    string("solver.mu_strategy", [](S s, T) -> std::string& { return s.solver.mu_strategy; }, {"adaptive", "monotone"},
           "Ipopt mu_strategy"),
    string("solver.continuation", [](S s, T) -> std::string& { return s.continuation; }, {"auto", "none"},
           "\"auto\": a cold-started study without [[solver.stage]] on the differenced Hessian whose steps are damped "
           "(solver.damped_regularization) continues in two stages the tool chooses (Gauss-Newton to inf_pr <= "
           "0.05, then the differenced Hessian; the log names them); \"none\": one solve"),
    number("solver.damped_regularization", [](S s, T) -> double& { return s.damped_regularization; }, kNonNegative,
           "solver.continuation \"auto\": Ipopt's inertia correction (lg(rg) in its log) at which 5 iterations in a "
           "row count as damped steps (0: every iteration counts)"),
    number("solver.stop_at_infeasibility", [](S s, T) -> double& { return s.stop_at_infeasibility; }, kAny,
           "stop (not converged) at the first iteration after the start with inf_pr at most this; <= 0: off (a "
           "continuation's first stage)"),
    integer("solver.print_level", [](S s, T) -> int& { return s.solver.print_level; }, Range{0, 12},
            "Ipopt print level of the solver log in the run folder"),
    Field{"solver.ipopt", "any other Ipopt option: name = value",
          [](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial&) {
            read_ipopt_options(R, n, where, s.solver.ipopt);
          },
          [](Study& s, StudyTrial&) { return string_table(s.solver.ipopt); }, nullptr},
    Field{"solver.stage",
          "[[solver.stage]] tables: a continuation inside the study, each stage started from the previous one's result "
          "with its own hessian, max_iterations, stop_at_infeasibility, mu_strategy and ipopt = { ... } (the others "
          "as solver.*); [] : one solve",
          [](const Reader& R, const toml::node& n, const std::string& where, Study& s, StudyTrial&) {
            if (!n.is_array_of_tables()) R.fail(&n, "'" + where + "' must be an array of tables ([[solver.stage]])");
            s.stages.clear();
            int k = 0;
            for (const auto& e : *n.as_array()) {
              const auto& t = *e.as_table();
              const std::string w = where + "[" + std::to_string(k++) + "]";
              R.check_keys(t, w, {"hessian", "max_iterations", "stop_at_infeasibility", "mu_strategy", "ipopt"});
              SolverStage st;
              if (const auto* h = t.get("hessian")) {
                st.hessian = R.as_string(*h, w + ".hessian");
                if (st.hessian != "differenced" && st.hessian != "gauss-newton")
                  R.fail(h, "'" + w + ".hessian' = \"" + st.hessian + "\": expected \"differenced\" or \"gauss-newton\"");
              }
              if (const auto* m = t.get("max_iterations")) {
                st.max_iterations = R.as_integer(*m, w + ".max_iterations");
                if (st.max_iterations < 0) R.fail(m, "'" + w + ".max_iterations' must be >= 0, found " + std::to_string(st.max_iterations));
              }
              if (const auto* m = t.get("stop_at_infeasibility")) {
                st.stop_at_infeasibility = R.as_number(*m, w + ".stop_at_infeasibility");
                if (!(st.stop_at_infeasibility >= 0))
                  R.fail(m, "'" + w + ".stop_at_infeasibility' must be >= 0, found " + format_number(st.stop_at_infeasibility));
                check_magnitude(R, *m, w + ".stop_at_infeasibility", st.stop_at_infeasibility);
              }
              if (const auto* m = t.get("mu_strategy")) {
                st.mu_strategy = R.as_string(*m, w + ".mu_strategy");
                if (st.mu_strategy != "adaptive" && st.mu_strategy != "monotone")
                  R.fail(m, "'" + w + ".mu_strategy' = \"" + st.mu_strategy + "\": expected \"adaptive\" or \"monotone\"");
              }
              if (const auto* ip = t.get("ipopt")) read_ipopt_options(R, *ip, w + ".ipopt", st.ipopt);
              s.stages.push_back(st);
            }
          },
          [](Study& s, StudyTrial&) {
            std::string o;
            for (const auto& st : s.stages) {
              std::string e;
              auto add = [&](const std::string& k, const std::string& v) { e += (e.empty() ? "{ " : ", ") + k + " = " + v; };
              if (!st.hessian.empty()) add("hessian", quote(st.hessian));
              if (st.max_iterations >= 0) add("max_iterations", std::to_string(st.max_iterations));
              if (st.stop_at_infeasibility > 0) add("stop_at_infeasibility", format_number(st.stop_at_infeasibility));
              if (!st.mu_strategy.empty()) add("mu_strategy", quote(st.mu_strategy));
              if (!st.ipopt.empty()) add("ipopt", string_table(st.ipopt));
              o += (o.empty() ? "[" : ", ") + (e.empty() ? std::string("{}") : e + " }");
            }
            return o.empty() ? std::string("[]") : o + "]";
          },
          nullptr},
    path("output.folder", [](S s, T) -> std::string& { return s.output; },
         "run folder (relative to the study file); --output overrides"),
  };
}

const std::vector<Field>& fields() {
  static const std::vector<Field> table = [] {
    std::vector<Field> all;
    for (const auto& part : {model_fields(), contact_fields(), effects_fields(), trial_fields(), weights_fields(),
                             bounds_fields(), solver_fields()})
      all.insert(all.end(), part.begin(), part.end());
    return all;
  }();
  return table;
}

bool file_exists(const std::string& p) {
  struct stat s {};
  return stat(p.c_str(), &s) == 0;
}

std::vector<StudyKey> study_keys() {
  std::vector<StudyKey> out;
  for (const auto& f : fields()) {
    Study s;
    StudyTrial t;
    std::string def = f.show(s, t);
    if (f.note) def = def == "\"\"" || def == "nan" || def == "{}" ? f.note : def + " " + f.note;
    out.push_back({f.key, def, f.doc});
  }
  return out;
}

std::string study_keys_help(bool markdown) {
  std::ostringstream s;
  if (markdown) s << "| key | default | meaning |\n|---|---|---|\n";
  for (const auto& k : study_keys()) {
    if (markdown)
      s << "| `" << k.key << "` | `" << k.default_value << "` | " << k.doc << " |\n";
    else
      s << "  " << std::left << std::setw(34) << k.key << std::setw(24) << k.default_value << " " << k.doc << "\n";
  }
  return s.str();
}

}  // namespace sprintsim::study
