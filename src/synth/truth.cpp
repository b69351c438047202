// The truth of a synthetic trial (docs/synthetic.md §2): the truth model (torso mass and COM),
// its contact layout, and the template tracked by it in two stages.
#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/trial/storage.hpp"
#include "synth_internal.hpp"

namespace fs = std::filesystem;

namespace sprintsim::synth {

std::string write_truth_model(const std::string& base, const std::string& out, double mass_scale, double com_shift) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(base.c_str()) != tinyxml2::XML_SUCCESS) throw InputError(base + ": cannot read the model");
  std::vector<tinyxml2::XMLElement*> stack{doc.RootElement()};
  bool done = false;
  while (!stack.empty()) {
    auto* e = stack.back();
    stack.pop_back();
    if (std::string(e->Name()) == "Body" && e->Attribute("name") && std::string(e->Attribute("name")) == "torso") {
      auto* m = e->FirstChildElement("mass");
      auto* c = e->FirstChildElement("mass_center");
      if (m && c) {
        m->SetText(num(std::stod(m->GetText()) * mass_scale).c_str());
        auto v = text::parse_doubles(c->GetText(), base, "torso mass_center", 3);
        c->SetText((num(v[0]) + " " + num(v[1] + com_shift) + " " + num(v[2])).c_str());
        done = true;
      }
    }
    for (auto* ch = e->FirstChildElement(); ch; ch = ch->NextSiblingElement()) stack.push_back(ch);
  }
  if (doc.SaveFile(out.c_str()) != tinyxml2::XML_SUCCESS) throw InputError(out + ": cannot write the truth model");
  return done ? "" : "the model has no body 'torso': its mass and COM are left as they are";
}

contact::FootLayout make_truth_layout(const model::ModelSpec& spec, const SynthOptions& o, const std::string& base_model,
                                      SynthRandom& random) {
  auto& rng = random.engine;
  auto& uni = random.uni;
  contact::FootLayout layout = contact::default_foot_layout("r");
  // As the study does: a model without a forefoot segment keeps the rearfoot spheres.
  layout.spheres.erase(std::remove_if(layout.spheres.begin(), layout.spheres.end(),
                                      [&](const contact::ContactSphereSpec& s) { return spec.find_body(s.body) < 0; }),
                       layout.spheres.end());
  if (layout.spheres.empty()) throw InputError(base_model + ": no body of the default contact layout (calcn_r/toes_r) exists");
  for (auto& s : layout.spheres) {
    for (int k : {0, 2}) {
      const double room = std::min(s.location[k] - s.lower[k], s.upper[k] - s.location[k]);
      s.location[k] += std::min(o.sphere_shift, 0.8 * room) * uni(rng);
    }
  }
  layout.stiffness.value = o.contact_stiffness;
  layout.dissipation.value = o.contact_dissipation;
  layout.params.transition_velocity = o.transition_velocity;
  // Smoothed friction (docs/theory.md eq. 37a): at the kink at v_slip = v_t the truth solve
  // cycles near its optimum (docs/synthetic.md §2, docs/benchmarks.md).
  layout.params.friction_smoothing = o.friction_smoothing;
  contact::check_foot_layout(layout);
  return layout;
}

namespace {

/// The truth window: the stance ± truth_frames, as the trial builder finds it on the template,
/// moved inward onto the lab's 250 Hz samples, so that the lab's kinematics span it exactly and
/// the truth studies' mesh points fall on the truth solve's.
std::pair<double, double> truth_window(const model::Multibody& mb, const TruthInputs& in, int truth_frames) {
  preprocess::TrialOptions to;
  to.search_frames = truth_frames;
  to.kinematics_cutoff = 0;
  to.grf_cutoff = 0;
  const preprocess::Trial tw = preprocess::make_trial(mb, in.kinematics, in.loads, to);
  return {std::ceil(tw.window.start * kMocapRate - 1e-6) / kMocapRate, std::floor(tw.window.end * kMocapRate + 1e-6) / kMocapRate};
}

/// The truth study: the template tracked by the truth model, every effect at its truth value,
/// each number as truth.toml records it (10 significant digits, files.cpp num()).
study::Study truth_study(const SynthOptions& o, const TruthInputs& in, int truth_frames, std::pair<double, double> window) {
  auto recorded = [](double v) { return std::stod(num(v)); };
  study::Study st;
  st.file = (fs::path(in.folder) / "truth" / "study.toml").string();
  st.directory = (fs::path(in.folder) / "truth").string();
  st.output = st.directory + "/run";
  st.model = in.model;
  st.muscles = o.muscles;
  if (!o.polynomials.empty()) st.polynomials = fs::absolute(o.polynomials).string();
  st.strength_scale = recorded(o.strength_scale);
  st.height = 1.79;
  st.contact_layout = in.layout;
  st.contact_transition_velocity = recorded(o.transition_velocity);
  st.contact_calibrate = {};
  st.drag = o.drag;
  st.drag_wind = recorded(o.wind);
  st.drag_coefficient = recorded(o.drag_coefficient);
  st.mtp_spring = true;
  st.mtp_stiffness = recorded(o.mtp_stiffness);
  study::StudyTrial t;
  t.name = "truth";
  t.kinematics = in.kinematics;
  t.loads = in.loads;
  t.intervals = o.intervals;
  t.search_frames = truth_frames;
  t.window_start = recorded(window.first);
  t.window_end = recorded(window.second);
  t.kinematics_cutoff = 0;
  t.grf_cutoff = 0;
  st.trials = {t};
  // The template's joint moments are the inverse dynamics of a motion and GRF that do not
  // agree with each other; the truth tracks the motion and the GRF only. The whole-body COM
  // tracked (docs/theory.md eq. 107b) and the GRF harder: tracking the limbs and the pelvis
  // alone, a truth moves its COM far flatter than the template's (docs/synthetic.md §2, §6).
  st.options.weights.w[1] = 0;
  st.options.com_weight = recorded(o.truth_com_weight);
  st.options.grf_weight = recorded(o.truth_grf_weight);
  st.solver.max_iterations = 300;
  st.hessian = "gauss-newton";
  st.solver.print_level = 5;
  // The bundled trials were solved with MUMPS' AMD ordering; kept, so that they regenerate bit
  // for bit (scripts/make_trials.sh --check).
  st.solver.ipopt["mumps_pivot_order"] = "0";
  study::apply_overrides(st, {});  // the solver and problem settings that follow from the keys
  st.text = "# The truth solve of a synthetic trial (written by track_sprint synth).\n" + study::format_study(st);
  return st;
}

}  // namespace

TruthSolve solve_truth(const model::Multibody& mb, const SynthOptions& o, const TruthInputs& in, std::ostream* log) {
  const fs::path out = in.folder;
  const int truth_frames = static_cast<int>(std::lround(in.margin * kGrfRate));
  study::Study stage1 = truth_study(o, in, truth_frames, truth_window(mb, in, truth_frames));
  trial::write_file_atomic(stage1.file, stage1.text);  // for the record; the solve uses the value
  study::Study stage2 = stage1;
  study::apply_overrides(stage1, o.overrides);
  // Stage 1: Gauss–Newton Hessian; stage 2 warm-started from it, differenced Hessian, monotone
  // barrier (docs/synthetic.md §2).
  TruthSolve r;
  study::RunOptions ro;
  ro.force = true;
  ro.progress = log;
  ro.output = (out / "truth" / "stage1").string();
  if (log) *log << "truth solve, stage 1 (Gauss-Newton Hessian, " << o.intervals << " intervals)\n";
  r.stage1 = study::run_study(stage1, study::StudyMode::Track, ro);
  std::vector<std::string> ov;
  r.polynomials = o.polynomials.empty() ? ro.output + "/polynomials.txt" : fs::absolute(o.polynomials).string();
  ov.push_back("solver.hessian=\"differenced\"");
  ov.push_back("solver.warm_start=" + toml_string(ro.output));
  ov.push_back("solver.max_iterations=400");
  ov.push_back("solver.mu_strategy=\"monotone\"");
  ov.push_back("solver.ipopt={mu_init = 1e-4, bound_push = 1e-8, bound_frac = 1e-8, mumps_pivot_order = 0}");
  if (o.muscles && fs::exists(r.polynomials)) ov.push_back("model.polynomials=" + toml_string(r.polynomials));
  ov.insert(ov.end(), o.overrides.begin(), o.overrides.end());  // the user's --set win
  ro.output = (out / "truth" / "stage2").string();
  if (log) *log << "truth solve, stage 2 (warm start, differenced Hessian)\n";
  study::apply_overrides(stage2, ov);
  r.stage2 = study::run_study(stage2, study::StudyMode::Track, ro);
  if (log) *log << "truth solve: stage 1 " << r.stage1.status << " (" << r.stage1.iterations << " iterations), stage 2 "
                << r.stage2.status << " (" << r.stage2.iterations << " iterations, " << std::setprecision(1)
                << r.stage2.wall_seconds << " s)\n";
  r.solution_folder = ro.output;
  return r;
}

}  // namespace sprintsim::synth
