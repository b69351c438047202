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

/// truth/study.toml: the template tracked by the truth model, every effect at its truth value.
std::string truth_study_text(const SynthOptions& o, const TruthInputs& in, int truth_frames, std::pair<double, double> window) {
  std::ostringstream st;
  st << "# The truth solve of a synthetic trial (written by track_sprint synth).\n[model]\nfile = "
     << toml_string(in.model) << "\nmuscles = " << (o.muscles ? "true" : "false") << "\n";
  if (!o.polynomials.empty()) st << "polynomials = " << toml_string(fs::absolute(o.polynomials).string()) << "\n";
  st << "strength_scale = " << num(o.strength_scale) << "\nheight = 1.79\n\n[contact]\nlayout = " << toml_string(in.layout)
     << "\ntransition_velocity = " << num(o.transition_velocity) << "\ncalibrate = []\n\n[effects.drag]\nenabled = "
     << (o.drag ? "true" : "false") << "\nwind = " << num(o.wind) << "\ndrag_coefficient = " << num(o.drag_coefficient)
     << "\n\n[effects.mtp_spring]\nenabled = true\nstiffness = " << num(o.mtp_stiffness) << "\n\n[[trial]]\nname = \"truth\"\n"
     << "kinematics = " << toml_string(in.kinematics) << "\nloads = " << toml_string(in.loads) << "\nintervals = " << o.intervals
     << "\nsearch_frames = " << truth_frames << "\nstart = " << num(window.first) << "\nend = " << num(window.second)
     << "\nkinematics_cutoff = 0\ngrf_cutoff = 0\n\n"
     // The template's joint moments are the inverse dynamics of a motion and GRF that do not
     // agree with each other; the truth tracks the motion and the GRF only. The whole-body COM
     // tracked (docs/theory.md eq. 107b) and the GRF harder: tracking the limbs and the pelvis
     // alone, a truth moves its COM far flatter than the template's (docs/synthetic.md §2, §6).
     << "[weights]\njoint_moments = 0\ncom = " << num(o.truth_com_weight) << "\ngrf = " << num(o.truth_grf_weight)
     << "\n\n[solver]\nmax_iterations = 300\n"
     << "hessian = \"gauss-newton\"\nprint_level = 5\n";
  return st.str();
}

}  // namespace

TruthSolve solve_truth(const model::Multibody& mb, const SynthOptions& o, const TruthInputs& in, std::ostream* log) {
  const fs::path out = in.folder;
  const int truth_frames = static_cast<int>(std::lround(in.margin * kGrfRate));
  const std::string truth_study = (out / "truth" / "study.toml").string();
  trial::write_file_atomic(truth_study, truth_study_text(o, in, truth_frames, truth_window(mb, in, truth_frames)));
  // Stage 1: Gauss–Newton Hessian; stage 2 warm-started from it, differenced Hessian, monotone
  // barrier (docs/synthetic.md §2).
  TruthSolve r;
  study::RunOptions ro;
  ro.force = true;
  ro.progress = log;
  ro.output = (out / "truth" / "stage1").string();
  if (log) *log << "truth solve, stage 1 (Gauss-Newton Hessian, " << o.intervals << " intervals)\n";
  r.stage1 = study::run_study(study::read_study(truth_study, o.overrides), study::StudyMode::Track, ro);
  std::vector<std::string> ov;
  r.polynomials = o.polynomials.empty() ? ro.output + "/polynomials.txt" : fs::absolute(o.polynomials).string();
  ov.push_back("solver.hessian=\"differenced\"");
  ov.push_back("solver.warm_start=" + toml_string(ro.output));
  ov.push_back("solver.max_iterations=400");
  ov.push_back("solver.mu_strategy=\"monotone\"");
  ov.push_back("solver.ipopt={mu_init = 1e-4, bound_push = 1e-8, bound_frac = 1e-8}");
  if (o.muscles && fs::exists(r.polynomials)) ov.push_back("model.polynomials=" + toml_string(r.polynomials));
  ov.insert(ov.end(), o.overrides.begin(), o.overrides.end());  // the user's --set win
  ro.output = (out / "truth" / "stage2").string();
  if (log) *log << "truth solve, stage 2 (warm start, differenced Hessian)\n";
  r.stage2 = study::run_study(study::read_study(truth_study, ov), study::StudyMode::Track, ro);
  if (log) *log << "truth solve: stage 1 " << r.stage1.status << " (" << r.stage1.iterations << " iterations), stage 2 "
                << r.stage2.status << " (" << r.stage2.iterations << " iterations, " << std::setprecision(1)
                << r.stage2.wall_seconds << " s)\n";
  r.solution_folder = ro.output;
  return r;
}

}  // namespace sprintsim::synth
