// A synthetic sprint trial (docs/synthetic.md): the template of a sprint phase, tracked by the
// truth model, measured as a lab does, with the files that track it.
#include "sprintsim/synth/synth.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/output_guard.hpp"
#include "sprintsim/model/model.hpp"
#include "sprintsim/muscle/polynomial.hpp"
#include "sprintsim/preprocess/muscle_polynomials.hpp"
#include "sprintsim/study/study.hpp"
#include "sprintsim/trial/emg.hpp"
#include "sprintsim/trial/storage.hpp"
#include "synth_internal.hpp"

namespace fs = std::filesystem;

namespace sprintsim::synth {
namespace {

void check_options(const SynthOptions& o) {
  if (o.output.empty()) throw InputError("synth: no output folder given (--output DIR)");
  if (o.intervals < 3 * 2) throw InputError("synth: the truth mesh needs at least 6 intervals, found " + std::to_string(o.intervals));
  // The study key trial.intervals' range (study/schema.cpp): the truth study and the tracking
  // studies synth writes must be ones track reads.
  if (o.intervals > 2000) throw InputError("synth: --intervals " + std::to_string(o.intervals) + ", expected at most 2000");
  if (o.tracking_intervals < 1 || o.tracking_intervals > 2000)
    throw InputError("synth: --tracking-intervals " + std::to_string(o.tracking_intervals) + ", expected 1 to 2000");
  if (o.tracking_intervals * 3 > o.intervals)
    throw InputError("synth: the truth mesh (" + std::to_string(o.intervals) +
                     " intervals) must be at least 3 times the tracking mesh (" + std::to_string(o.tracking_intervals) + ")");
}

/// The output folder (absolute) with its truth/ folder, checked to be writable.
fs::path make_output_folder(const SynthOptions& o) {
  if (!fs::exists(o.model)) throw InputError("synth: model file " + o.model + " does not exist");
  const fs::path out = fs::absolute(o.output);
  if (fs::exists(out) && !fs::is_empty(out) && !o.force)
    throw InputError(out.string() + " exists and is not empty; give --force to replace its files");
  // Even with --force no input is replaced: the model and polynomials must lie outside.
  check_outside_folder(o.model, "model (--model)", out.string(), "synth");
  check_outside_folder(o.polynomials, "polynomial file (--polynomials)", out.string(), "synth");
  check_folder_writable(out.string(), "output folder (--output)");
  fs::create_directories(out / "truth");
  const fs::path probe = out / ".write_test";
  std::ofstream t(probe);
  if (!t) throw InputError(out.string() + " is not writable");
  t.close();
  fs::remove(probe);
  return out;
}

/// Seeded variation of the template within ±3 % (speed), ±4 % (times) and ±2° (trunk lean).
void vary_phase(SprintPhase& ph, SynthRandom& random) {
  auto& rng = random.engine;
  auto& uni = random.uni;
  ph.speed *= 1 + 0.03 * uni(rng);
  ph.contact_time *= 1 + 0.04 * uni(rng);
  ph.flight_time *= 1 + 0.04 * uni(rng);
  ph.trunk_lean_deg += 2 * uni(rng);
}

/// The template written to truth/template: kinematics, GRF and its ExternalLoads.
void write_template(const fs::path& out, const model::ModelSpec& spec, const TemplateSeries& tmpl, TruthInputs& in) {
  fs::create_directories(out / "truth" / "template");
  in.kinematics = (out / "truth" / "template" / "kinematics.mot").string();
  const std::string tgrf = (out / "truth" / "template" / "grf.mot").string();
  in.loads = (out / "truth" / "template" / "grf.xml").string();
  write_kinematics(in.kinematics, spec, tmpl.time, tmpl.q, "sprintsim synth template kinematics");
  write_grf(tgrf, in.loads, tmpl.grf_time, tmpl.grf, "sprintsim synth template GRF");
}

/// What the lab writes: kinematics, GRF and its ExternalLoads, EMG (with muscles).
void write_lab_files(const fs::path& out, const model::ModelSpec& spec, const LabRecord& kinematics, const LabRecord& grf,
                     const EmgRecord* emg, SynthResult& res) {
  const std::string name = "sprint";
  const std::string kin = (out / (name + "_kinematics.mot")).string(), grf_mot = (out / (name + "_grf.mot")).string(),
                    xml = (out / (name + "_grf.xml")).string();
  write_kinematics(kin, spec, kinematics.time, kinematics.data, "sprintsim synthetic sprint: kinematics (250 Hz, with measurement noise)");
  write_grf(grf_mot, xml, grf.time, grf.data, "sprintsim synthetic sprint: GRF (2000 Hz, force plate)");
  res.files = {kin, grf_mot, xml};
  if (emg) {
    const std::string file = (out / (name + "_emg.csv")).string();
    trial::write_emg_csv(file, emg->table);
    res.files.push_back(file);
  }
}

}  // namespace

SynthResult synth_trial(const SynthOptions& options, std::ostream* log) {
  SynthOptions o = options;
  check_options(o);
  {  // the --set overrides and a polynomial file are checked before anything is made or logged
    study::Study probe;
    probe.trials.resize(1);
    study::apply_overrides(probe, o.overrides);
    if (!fs::exists(o.model)) throw InputError("synth: model file " + o.model + " does not exist");
    if (!o.polynomials.empty())
      preprocess::check_polynomials_cover(muscle::read_polynomials(o.polynomials), model::read_osim(o.model), o.polynomials);
  }
  SprintPhase ph = sprint_phase(o.phase);
  const fs::path out = make_output_folder(o);
  SynthRandom random(o.seed);
  vary_phase(ph, random);

  // Truth model and contact layout.
  TruthInputs in;
  in.folder = out.string();
  in.model = (out / "truth" / "model.osim").string();
  const std::string note = write_truth_model(o.model, in.model, o.torso_mass_scale, o.torso_com_shift);
  if (!note.empty() && log) *log << "  note: " << note << "\n";
  const model::Multibody mb(model::read_osim(in.model));
  const auto& spec = mb.spec();
  if (spec.muscles.empty()) o.muscles = false;  // a muscle-free model: torque-driven truth, no EMG
  const double mass = total_mass(spec);
  const contact::FootLayout layout = make_truth_layout(spec, o, o.model, random);
  in.layout = (out / "truth" / "contact_layout.xml").string();
  contact::write_foot_layout(in.layout, layout);

  // Template.
  const StepTiming T = make_step_timing(ph, o, mass);
  in.margin = std::min(0.08, 0.9 * T.tf);  // truth window: stance ± margin
  const double duration = kTouchdown + T.tc + kTouchdown;
  if (log) *log << "synth " << ph.name << " (seed " << o.seed << "): speed " << std::fixed << std::setprecision(2)
                << ph.speed << " m/s, contact " << std::setprecision(3) << T.tc << " s, flight " << T.tf << " s\n";
  write_template(out, spec, make_template(mb, ph, T, layout, duration, o.mtp_stiffness, log), in);

  // The truth solve: the template tracked by the truth model, two stages (docs/synthetic.md §2).
  const TruthSolve truth = solve_truth(mb, o, in, log);
  SynthResult res;
  res.folder = out.string();
  res.converged = truth.stage2.converged;
  res.status = truth.stage2.status;

  // The lab: measure the truth solution; the metrics of the truth (before noise).
  const TruthSolution sol = read_truth_solution(mb, truth.solution_folder);
  const LabRecord kinematics = measure_kinematics(sol, o, random);
  const LabRecord grf = measure_grf(sol, layout, o, random);
  calc_truth_metrics(sol, kinematics, grf, ph, mass, o.grf_time_offset, res);
  TrialFacts facts;
  if (o.muscles) {
    const EmgRecord emg = measure_emg(sol, grf.time, random);
    facts.emg_muscles = emg.muscles_toml;
    write_lab_files(out, spec, kinematics, grf, &emg, res);
  } else {
    write_lab_files(out, spec, kinematics, grf, nullptr, res);
  }
  // Polynomials for the study files (the base model's MTU geometry is the truth's).
  if (o.muscles && fs::exists(truth.polynomials)) {
    facts.polynomials = (out / "polynomials.txt").string();
    fs::copy_file(truth.polynomials, facts.polynomials, fs::copy_options::overwrite_existing);
  }
  facts.folder = out.string();
  facts.base_model = o.model;
  facts.w0 = sol.w0, facts.w1 = sol.w1;
  facts.margin = in.margin;
  facts.mass = mass, facts.area = frontal_area(mass);
  write_study_files(o, facts, res);
  write_truth_file(o, ph, T, layout, facts, res);
  return res;
}

}  // namespace sprintsim::synth
