#include "sprintsim/study/study.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <tuple>
#include <toml++/toml.h>

#include "sprintsim/analysis/solution_file.hpp"
#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/coordinate_groups.hpp"
#include "sprintsim/model/model.hpp"
#include "sprintsim/muscle/polynomial.hpp"
#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "sprintsim/preprocess/tracked_trial.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/problem/contact_prefit.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

namespace sprintsim::study {


namespace {

constexpr double kDeg = 180.0 / M_PI;

/// The study's MTUs: polynomials read from model.polynomials or fitted now (and written to `out`).
std::unique_ptr<muscle::MuscleSet> make_muscles(const Study& study, const model::Multibody& mb, const std::string& out,
                                                std::ostream* log) {
  const auto& spec = mb.spec();
  std::vector<muscle::MtuPolynomial> polys;
  if (!study.polynomials.empty()) {
    polys = muscle::read_polynomials(study.polynomials);
  } else {
    if (log) *log << "fitting MTU polynomials of " << study.model << " ...\n";
    auto fit = preprocess::fit_muscle_polynomials(mb);
    polys = fit.polynomials;
    muscle::write_polynomials(out + "/polynomials.txt", polys);
    text::write_file_atomic(out + "/polynomials_report.txt", fit.report);
  }
  if (polys.empty()) throw InputError(study.model + ": the model has no muscles; set model.muscles = false");
  if (!study.polynomials.empty()) preprocess::check_polynomials_cover(polys, spec, study.polynomials);
  preprocess::bind_polynomials(polys, spec);
  if (log) {  // the conversion a lab's muscle model goes through, said once
    std::map<std::string, int> types;
    for (const auto& p : polys)
      for (const auto& m : spec.muscles)
        if (m.name == p.muscle) ++types[m.type];
    std::string from;
    for (const auto& [t, k] : types) from += (from.empty() ? "" : ", ") + std::to_string(k) + " " + t;
    const bool native = types.size() == 1 && types.begin()->first == "DeGrooteFregly2016Muscle";
    *log << "muscles: " << polys.size() << " MTUs, De Groote et al. 2016"
         << (native ? std::string(" (the model's own)") : " converted from the model's " + from +
                                                              ": maximal isometric force, optimal fibre length, tendon "
                                                              "slack length and pennation kept; activation dynamics, "
                                                              "force-length-velocity curves and tendon De Groote's")
         << "; maximal isometric force x " << text::format_number(study.strength_scale)
         << ", maximal contraction velocity " << text::format_number(study.max_contraction_velocity)
         << " optimal fibre lengths/s\n";
  }
  return std::make_unique<muscle::MuscleSet>(
      preprocess::make_muscle_set(spec, std::move(polys), study.strength_scale, study.max_contraction_velocity, study.fiber_damping,
                      study.passive_zero_length));
}

/// One trial: IK first when it gives markers, then processed as the paper does, then checked
/// against the model (track_constant) and the muscles (emg_muscles) before any solve.
void add_trial(const Study& study, const StudyTrial& st, const model::Multibody& mb, const std::string& out,
               std::ostream* log, PreparedStudy& ps) {
  const auto& spec = mb.spec();
  const auto& muscles = ps.muscles;
  std::string kin = st.kinematics;
  if (!st.markers.empty()) {
    if (log) *log << "trial " << st.name << ": inverse kinematics of " << st.markers << " ...\n";
    preprocess::IkToolOptions io;
    for (const auto& [c, v] : st.ik_locks) {
      const int ci = spec.find_coordinate(c);  // checked by check_against_model
      io.locks[c] = spec.coordinates[static_cast<size_t>(ci)].motion == model::MotionType::Translational ? v : v / kDeg;
    }
    const auto ik = preprocess::run_inverse_kinematics(mb, trial::read_trc(st.markers), io);
    if (log && ik.frames_not_converged)
      *log << "trial " << st.name << ": inverse kinematics did not converge in " << ik.frames_not_converged << " of "
           << ik.motion.time.size() << " frames (still moving after the iteration limit; their last iterate is used)\n";
    kin = out + "/" + st.name + "_ik.mot";
    trial::write_storage(kin, ik.motion);
  }
  preprocess::TrialOptions to;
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
  ps.trials.push_back(preprocess::make_trial(mb, kin, st.loads, to));
  ps.tracked.push_back(preprocess::make_tracked_trial(ps.trials.back(), st.intervals, st.name));
  for (const auto& c : st.track_constant) {
    if (spec.find_coordinate(c) < 0) {
      const std::string hint = text::nearest(c, spec.coordinate_names());
      throw InputError(study.file + ": trial '" + st.name + "': track_constant names coordinate '" + c + "', which " +
                       study.model + " does not have" + (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
    }
    ps.tracked.back().track_constant.push_back(c);
  }
  if (log)
    *log << "trial " << st.name << ": window " << ps.trials.back().window.start << "–" << ps.trials.back().window.end
         << " s, stance " << ps.trials.back().stance.touchdown << "–" << ps.trials.back().stance.takeoff << " s, "
         << st.intervals << " intervals\n";
  // EMG channel → MTUs: checked now, before any solve.
  const auto& emg = ps.trials.back().emg;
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
}

/// The contact layout: the study's file or the default, with the study's overrides; calibrated
/// sphere heights start where each sphere just touches the ground (3 mm in) at its lowest point
/// over the first trial's stance, within its bounds (the data put the foot where the default
/// layout's spheres would otherwise sit centimetres deep in the floor).
contact::FootLayout make_contact_layout(const Study& study, StudyMode mode, const model::Multibody& mb,
                                        const preprocess::Trial& first, std::ostream* log) {
  const auto& spec = mb.spec();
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
  const bool heights_free = mode != StudyMode::Validate &&
                            std::find(study.contact_calibrate.begin(), study.contact_calibrate.end(), "positions") !=
                                study.contact_calibrate.end();
  if (heights_free) {
    const auto& T0 = first;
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
  return layout;
}

/// validate: every parameter of the calibration's parameters.toml set on its effect.
void apply_parameter_table(const std::string& file, const toml::table& pt, const std::vector<effects::Effect*>& all);

void apply_parameters(const std::string& file, const std::vector<effects::Effect*>& all, std::ostream* log) {
  const std::string content = text::read_file(file, "calibration's parameters file");
  toml::table pt;
  try {
    pt = toml::parse(content, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  // A calibration that did not converge marks its parameters file so (its first line).
  if (log && content.substr(0, content.find('\n')).find("NOT CONVERGED") != std::string::npos)
    *log << "warning: " << file << " comes from a calibration that did not converge\n";
  apply_parameter_table(file, pt, all);
}

/// The calibration's parameters file of `validate`, checked before any trial is prepared: its
/// TOML, its effects (those the study has) and every value a finite number; the names and
/// ranges of the parameters are checked when they are applied (apply_parameters).
void check_parameters_file(const std::string& file, const Study& study) {
  const std::string content = text::read_file(file, "calibration's parameters file");
  toml::table pt;
  try {
    pt = toml::parse(content, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  std::vector<std::string> names = {"foot_contact"};  // effects::FootContact::name(), and the others below
  if (study.drag) names.push_back("aerodynamic_drag");
  if (study.mtp_spring) names.push_back("mtp_spring");
  for (auto&& [ename, node] : pt) {
    const std::string en(ename.str());
    const int line = static_cast<int>(node.source().begin.line);
    if (std::find(names.begin(), names.end(), en) == names.end()) {
      std::string has;
      for (const auto& n : names) has += (has.empty() ? "" : ", ") + n;
      throw InputError(file + ":" + std::to_string(line) + ": effect " + text::quote_token(en) +
                       " is not in this study (it has: " + has + ")");
    }
    if (!node.is_table()) throw InputError(file + ":" + std::to_string(line) + ": '" + en + "' must be a table");
    for (auto&& [pname, v] : *node.as_table()) {
      const auto val = v.value<double>();
      const std::string at = file + ":" + std::to_string(v.source().begin.line) + ": '" + en + "." + std::string(pname.str()) + "'";
      if (!val) throw InputError(at + " must be a number");
      if (!std::isfinite(*val) || std::abs(*val) > text::kMaxMagnitude)
        throw InputError(at + " = " + text::format_number(*val) + ", expected a finite number of magnitude at most 1e9");
    }
  }
}

void apply_parameter_table(const std::string& file, const toml::table& pt, const std::vector<effects::Effect*>& all) {
  for (auto&& [ename, node] : pt) {
    effects::Effect* eff = nullptr;
    std::vector<std::string> en;
    for (auto* e : all) {
      en.push_back(e->name());
      if (e->name() == ename.str()) eff = e;
    }
    if (!eff)
      throw InputError(file + ": effect '" + std::string(ename.str()) + "' is not in this study (it has: " +
                       [&] {
                         std::string s;
                         for (auto& n : en) s += (s.empty() ? "" : ", ") + n;
                         return s;
                       }() + ")");
    if (!node.is_table()) throw InputError(file + ": '" + std::string(ename.str()) + "' must be a table");
    for (auto&& [pname, v] : *node.as_table()) {
      auto val = v.value<double>();
      if (!val) throw InputError(file + ": '" + std::string(ename.str()) + "." + std::string(pname.str()) + "' must be a number");
      try {
        eff->set_value(std::string(pname.str()), *val);
      } catch (const InputError& e) {
        throw InputError(file + ":" + std::to_string(v.source().begin.line) + ": " + e.what());
      }
    }
  }
}

}  // namespace

/// What the study names in the model and the contact layout, checked before any trial is
/// prepared, so that a misspelt key fails at once with one line and no preprocessing output.
void check_against_model(const Study& study, StudyMode mode, const model::Multibody& mb) {
  const auto& spec = mb.spec();
  auto unknown_coordinate = [&](const std::string& where, const std::string& c) {
    const std::string hint = text::nearest(c, spec.coordinate_names());
    throw InputError(study.file + ": " + where + " names coordinate " + text::quote_token(c) + ", which " + study.model +
                     " does not have" + (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
  };
  for (const auto& [c, f] : study.options.coordinate_weights)
    if (spec.find_coordinate(c) < 0) unknown_coordinate("weights.coordinates", c);
  for (const auto& st : study.trials) {
    if (!st.ik_locks.empty() && st.markers.empty())
      throw InputError(study.file + ": trial '" + st.name + "': ik_locks holds coordinates in the inverse kinematics of "
                       "a marker file, and this trial reads its kinematics from " + st.kinematics + " (give markers or "
                       "remove ik_locks)");
    for (const auto& [c, v] : st.ik_locks)
      if (spec.find_coordinate(c) < 0) unknown_coordinate("trial '" + st.name + "': ik_locks", c);
  }
  auto ipopt = [&](const std::string& key, const std::map<std::string, std::string>& options) {
    try {
      nlp::check_ipopt_options(options);
    } catch (const InputError& e) {
      throw InputError(study.file + ": " + key + ": " + e.what());
    }
  };
  ipopt("solver.ipopt", study.solver.ipopt);
  // The warm start's format errors, and whether it holds anything of this study, before any trial.
  bool any_known = false;
  for (const auto& f : study.warm_start) {
    const auto sol = analysis::read_solution_csv(f);
    for (const auto& [series, values] : sol.series) {
      static const char* const kGroups[] = {"q[", "v[", "vdot[", "tendon_force[", "activation[", "tendon_force_rate[",
                                            "activation_rate[", "reserve[", "torque[", "grf["};  // TrackingProblem's layout
      if (std::none_of(std::begin(kGroups), std::end(kGroups), [&](const char* g) { return text::starts_with(series, g); }))
        continue;
      for (const auto& st : study.trials)
        if (series.size() > st.name.size() && series.compare(series.size() - st.name.size() - 1, std::string::npos, "@" + st.name) == 0)
          any_known = true;
    }
    if (!sol.fixed.empty()) any_known = true;  // parameters, matched by name when the problem exists
  }
  if (!study.warm_start.empty() && !any_known)
    throw InputError(study.warm_start.front() + ": no series of this study's trials (" + [&] {
      std::string names;
      for (const auto& st : study.trials) names += (names.empty() ? "" : ", ") + text::quote_token(st.name);
      return names;
    }() + ") is in the warm-start solution, expected a solution.csv of a run of the same trials");
  for (size_t k = 0; k < study.stages.size(); ++k) {
    auto merged = study.solver.ipopt;
    for (const auto& [name, value] : study.stages[k].ipopt) merged[name] = value;
    ipopt("solver.stage[" + std::to_string(k) + "].ipopt", merged);
  }
  if (mode == StudyMode::Validate) return;
  // contact.calibrate against the layout's parameters (the layout file read once here for its errors).
  auto layout = study.contact_layout.empty() ? contact::default_foot_layout(study.trials.front().foot)
                                             : contact::read_foot_layout(study.contact_layout);
  if (study.contact_layout.empty()) {
    auto& sp = layout.spheres;
    sp.erase(std::remove_if(sp.begin(), sp.end(), [&](const auto& s) { return spec.find_body(s.body) < 0; }), sp.end());
    if (sp.empty()) return;  // make_contact_layout says so
  }
  effects::FootContact contact(spec, layout);
  for (const auto& c : study.contact_calibrate) {
    if (c == "positions") continue;
    try {
      contact.set_calibrate(c, true);
    } catch (const InputError& e) {
      throw InputError(study.file + ": contact.calibrate: " + e.what());
    }
  }
}

/// The model with model.mass_scale and model.trunk_com_shift applied (segment groups from the
/// tree, model/coordinate_groups.hpp): mass and inertia scale together, the COM shifts in the
/// torso's frame.
static std::unique_ptr<model::Multibody> scaled_segments(const Study& study, const model::Multibody& mb) {
  const auto groups = model::find_coordinate_groups(mb);
  model::ModelSpec spec = mb.spec();
  static const char* kGroups[] = {"pelvis", "trunk", "thighs", "shanks", "feet"};
  for (const auto& [g, f] : study.mass_scale)
    if (std::none_of(std::begin(kGroups), std::end(kGroups), [&](const char* k) { return g == k; }))
      throw InputError(study.file + ": model.mass_scale names group " + text::quote_token(g) +
                       ", expected pelvis, trunk, thighs, shanks or feet");
  for (size_t b = 0; b < spec.bodies.size() && b < groups.segment.size(); ++b) {
    const auto it = study.mass_scale.find(model::segment_group_name(groups.segment[b]));
    if (it == study.mass_scale.end()) continue;
    spec.bodies[b].mass *= it->second;
    spec.bodies[b].inertia *= it->second;
  }
  if (study.trunk_com_shift != 0) {
    if (groups.trunk_body < 0) throw InputError(study.file + ": model.trunk_com_shift: " + study.model + " has no trunk branch");
    spec.bodies[static_cast<size_t>(groups.trunk_body)].com.y() += study.trunk_com_shift;
  }
  return std::make_unique<model::Multibody>(std::move(spec));
}

PreparedStudy prepare_study(const Study& study, StudyMode mode, const RunOptions& ro, const std::string& out) {
  std::ostream* log = ro.progress;
  PreparedStudy ps;
  if (mode == StudyMode::Validate && ro.parameters.empty())
    throw InputError("validate needs --parameters CALIBRATION/parameters.toml");
  if (mode == StudyMode::Track && study.trials.size() != 1)
    throw InputError(study.file + ": 'track' solves one trial; this study has " + std::to_string(study.trials.size()) +
                     " (use 'calibrate' for several)");
  ps.model = std::make_unique<model::Multibody>(model::read_osim(study.model));
  if (!study.mass_scale.empty() || study.trunk_com_shift != 0) ps.model = scaled_segments(study, *ps.model);
  const model::Multibody& mb = *ps.model;
  const auto& spec = mb.spec();
  check_against_model(study, mode, mb);
  if (mode == StudyMode::Validate) check_parameters_file(ro.parameters, study);
  if (study.muscles) ps.muscles = make_muscles(study, mb, out, log);
  for (const auto& st : study.trials) {
    if (st.foot != study.trials.front().foot)
      throw InputError(study.file + ": all trials must have the same stance foot (the contact spheres are shared)");
    add_trial(study, st, mb, out, log, ps);
  }
  effects::FootContact contact(spec, make_contact_layout(study, mode, mb, ps.trials.front(), log));
  std::vector<std::shared_ptr<effects::Effect>> effects;
  std::shared_ptr<effects::AerodynamicDrag> drag;
  std::shared_ptr<effects::MtpSpring> spring;
  if (study.drag) {
    effects::AerodynamicDrag::Options d;
    d.height = study.height;
    d.wind = study.drag_wind;
    d.drag_coefficient = study.drag_coefficient;
    try {
      drag = std::make_shared<effects::AerodynamicDrag>(mb, d);
    } catch (const InputError& e) {
      throw InputError(study.file + ": effects.drag: " + e.what());
    }
    effects.push_back(drag);
  }
  if (study.mtp_spring) {  // the MTP joints found from the model's tree (model/coordinate_groups.hpp)
    const auto groups = model::find_coordinate_groups(mb);
    std::vector<std::string> mtp;
    for (size_t c = 0; c < spec.coordinates.size(); ++c)
      if (groups.mtp[c]) mtp.push_back(spec.coordinates[c].name);
    if (!mtp.empty()) {
      spring = std::make_shared<effects::MtpSpring>(spec, mtp, study.mtp_stiffness);
      effects.push_back(spring);
    }
  }
  if (mode == StudyMode::Validate) {
    std::vector<effects::Effect*> all = {&contact};
    for (auto& e : effects) all.push_back(e.get());
    apply_parameters(ro.parameters, all, log);
  } else {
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
  problem::TrackingOptions options = study.options;  // its coordinate names checked by check_against_model
  if (ps.muscles) {
    const auto box = preprocess::default_sampling_ranges(spec);
    for (const auto& p : ps.muscles->paths)
      for (const auto& c : p.coordinates) options.coordinate_limits[c] = box.at(c);
  }
  if (mode != StudyMode::Validate && study.contact_prefit) {
    const auto fit = problem::prefit_contact(mb, contact, ps.tracked);
    if (log) *log << problem::describe(fit);
  }
  ps.problem = std::make_unique<problem::TrackingProblem>(mb, ps.muscles.get(), contact, effects, ps.tracked, options);
  if (!study.warm_start.empty()) {
    int matched = 0;
    ps.problem->set_initial_guess(analysis::warm_start_guess(*ps.problem, study.warm_start, &matched));
    if (log) {
      *log << "warm start: " << matched << " of " << ps.problem->num_variables() << " variables from";
      for (const auto& f : study.warm_start) *log << " " << f;
      *log << "\n";
    }
  }
  return ps;
}

}  // namespace sprintsim::study
