#pragma once
/// A study: one TOML file that describes a tracking run (model, trials and
/// windows, weights, bounds, effects fixed / off / calibrated, solver options,
/// output folder), its validation with errors naming the file, line, key and
/// the nearest valid key, and the run itself: build the trials, solve, write
/// the run folder (docs/study.md lists every key with its default).
#include <map>
#include <memory>
#include <ostream>
#include <atomic>
#include <limits>
#include <string>
#include <vector>

#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/problem/tracking_problem.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"

namespace sprintsim::study {

struct StudyTrial {
  std::string name;
  std::string kinematics;  ///< .mot of coordinates; or
  std::string markers;     ///< .trc: inverse kinematics runs first, over the whole file
  std::string loads;       ///< ExternalLoads .xml
  std::string foot = "r";
  int stance = 0;
  int intervals = 80;
  double kinematics_cutoff = 20, grf_cutoff = 20;
  double grf_time_offset = 0;  ///< [s] the GRF record's delay behind the kinematics
  int filter_order = 4;
  int search_frames = 50;
  double window_start = std::numeric_limits<double>::quiet_NaN();  ///< trial.start / trial.end [s]: explicit window
  double window_end = std::numeric_limits<double>::quiet_NaN();
  std::map<std::string, double> ik_locks;  ///< coordinate → value (degrees for rotations, m)
  std::vector<std::string> track_constant;  ///< coordinates tracked although the data hold them constant
  std::vector<std::string> emg;
  /// EMG channel → the MTUs its envelope is compared with (mean activation);
  /// a channel not listed is compared with the MTU of the same name, if any.
  std::map<std::string, std::vector<std::string>> emg_muscles;
};

/// One stage of a continuation ([[solver.stage]]): a solve started from the previous stage's
/// result, with these settings replacing the solver's. The last stage's result is the run's.
struct SolverStage {
  std::string hessian;              ///< "" : solver.hessian
  int max_iterations = -1;          ///< < 0: solver.max_iterations
  double stop_at_infeasibility = 0; ///< > 0: stop at the first iteration with inf_pr at most this
  std::string mu_strategy;          ///< "" : solver.mu_strategy
  std::map<std::string, std::string> ipopt;  ///< added to solver.ipopt
  /// >= 0 (set by the tool's continuation, not read from a study): stop when Ipopt's inertia
  /// correction δ_w is at least this in kDampedIterations regular iterations in a row; < 0: off.
  double stop_at_regularization = -1;
  static constexpr int kDampedIterations = 5;
};

struct Study {
  std::string file, directory;  ///< the study file and the folder relative paths start from
  std::string text;             ///< the file as read, with overrides appended as comments
  // [model]
  std::string model, polynomials;
  bool muscles = true;
  double strength_scale = 2.0, max_contraction_velocity = 12.0, height = 1.80;
  double fiber_damping = 0.01;        ///< β of eq. 69 (model.fiber_damping)
  double passive_zero_length = 1.0;   ///< l̃₀ of eq. 61a (model.passive_zero_length)
  /// model.mass_scale: segment group ("pelvis", "trunk", "thighs", "shanks", "feet") → factor on
  /// its bodies' masses and inertias; model.trunk_com_shift [m] along the torso's y axis.
  std::map<std::string, double> mass_scale;
  double trunk_com_shift = 0;
  // [contact]
  std::string contact_layout;
  std::vector<std::string> contact_calibrate = {"positions", "stiffness", "dissipation"};
  /// contact.stiffness / contact.dissipation: NaN members keep the layout's value or bound.
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  contact::BoundedValue contact_stiffness{kNaN, kNaN, kNaN}, contact_dissipation{kNaN, kNaN, kNaN};
  double contact_friction_smoothing = 0;   ///< > 0 replaces the layout's ε of eq. 37a (0: Simbody's exact min)
  double contact_transition_velocity = 0;  ///< > 0 replaces the layout's friction transition velocity [m/s]
  bool contact_prefit = true;  ///< fit the calibrated contact parameters to the measured GRF first (problem/contact_prefit.hpp)
  // [effects.*]
  bool drag = false;
  double drag_wind = 0, drag_coefficient = 0.9;
  bool drag_calibrate = false;
  bool mtp_spring = true;
  double mtp_stiffness = 65;
  bool mtp_calibrate = false;
  std::vector<StudyTrial> trials;
  problem::TrackingOptions options;
  nlp::SolverOptions solver = [] {
    nlp::SolverOptions o;
    o.print_level = 5;  ///< of the solver log in the run folder
    return o;
  }();
  /// solver.hessian: "differenced", "gauss-newton" (the problem's own Hessian, TrackingOptions::hessian)
  /// or "limited-memory" (Ipopt's quasi-Newton); read_study sets solver and options from it.
  std::string hessian = "differenced";
  /// solver.warm_start: solution.csv files (given as run folders or files); the first that has a
  /// variable gives its start value (one run per trial for a calibration).
  std::vector<std::string> warm_start;
  /// solver.stop_at_infeasibility: stop (not converged) at the first regular iteration after the
  /// start whose inf_pr is at most this; ≤ 0: off. For the first stage of a continuation.
  double stop_at_infeasibility = 0;
  /// solver.stage: the continuation's stages, in order; empty: solver.continuation decides.
  std::vector<SolverStage> stages;
  /// solver.continuation: "auto" (a cold-started study without stages on the differenced Hessian
  /// continues in the tool's stages when its Newton steps are damped, continuation_stages) or
  /// "none" (one solve with the solver's settings).
  std::string continuation = "auto";
  /// solver.damped_regularization: the δ_w at which the "auto" continuation counts a step as damped.
  double damped_regularization = 1e6;
  std::string output = "run";  ///< output.folder, relative to the study file's folder
};

/// The stages run_study starts with: the study's own, else one with the solver's settings. Under
/// solver.continuation "auto" (a cold start, the differenced Hessian, no stop_at_infeasibility)
/// that one stops when its steps are damped (SolverStage::stop_at_regularization, 1e6), and
/// continuation_stages follow (the one stage's stop_at_regularization >= 0 says so).
std::vector<SolverStage> solve_stages(const Study& study);
/// The tool's continuation after damped steps (docs/theory.md eq. 112a): the Gauss-Newton Hessian
/// until inf_pr <= 0.05 (at most 300 iterations), then the differenced Hessian from its result
/// with a small monotone barrier; the study's Ipopt options win.
std::vector<SolverStage> continuation_stages(const Study& study);

/// Reads and checks a study file. `overrides`: "key.path=value" (the value
/// in TOML syntax, e.g. solver.max_iterations=50, trial.0.intervals=20).
Study read_study(const std::string& path, const std::vector<std::string>& overrides = {});

/// Applies "key.path=value" overrides (as read_study's) to a study value: each is checked as
/// the same key in a file would be (the value in TOML syntax; trial.K.key for the K-th trial).
void apply_overrides(Study& study, const std::vector<std::string>& overrides);

/// The study as a study file: every key that holds a value, paths as the study holds them,
/// numbers so that they read back exactly (read_study(format_study(s)) reads s again).
std::string format_study(const Study& study);

/// One key of a study file: its dotted name ("trial.intervals" for every [[trial]]), its
/// default as a default-constructed Study holds it, and its meaning (study/schema.cpp).
struct StudyKey {
  std::string key, default_value, doc;
};
std::vector<StudyKey> study_keys();

/// Every key with its default and meaning: aligned text, or the Markdown table of docs/study.md.
std::string study_keys_help(bool markdown = false);

enum class StudyMode { Track, Calibrate, Validate };

struct RunOptions {
  std::string output;          ///< overrides the study's output folder
  bool force = false;          ///< replace an existing output folder's files
  std::string parameters;      ///< validate: the calibration's parameters.toml
  std::ostream* progress = nullptr;  ///< live progress (iteration, objective, infeasibility, time)
  /// Progress on a terminal: the current iteration's line is rewritten in place
  /// (carriage return) and kept every 10 iterations; otherwise one line per 10.
  bool live = false;
  /// When set and true (e.g. from a SIGINT handler), the solve stops at its next iteration and
  /// the run folder is written from the last iterate, marked not converged and interrupted.
  const std::atomic<bool>* interrupt = nullptr;
};

struct RunResult {
  bool converged = false;
  bool interrupted = false;  ///< stopped through RunOptions::interrupt
  std::string status, output;
  int iterations = 0;
  double wall_seconds = 0, objective = 0, max_pelvis_residual_bw = 0;
  std::string summary_table;  ///< the RMSD table as printed at the end
  /// The verdict (analysis/verdict.hpp): converged and every trial within the limits of its
  /// checks (vertical GRF, touchdown and take-off, lower-limb angles, contact bounds, activations).
  bool tracks_data = false;
  /// Ipopt's result on the scaled NLP (nlp::ScaledNlp::from_bounds of the problem): the iterate,
  /// the constraint and bound multipliers, for the sensitivities of the gap diagnosis.
  nlp::SolveResult solve;
  /// Each trial as the problem tracked it (window, mesh, events, the data on it).
  std::vector<problem::TrackedTrial> tracked;
};

/// Everything a study builds before the solve (model, muscles, processed trials, the NLP).
struct PreparedStudy {
  std::unique_ptr<model::Multibody> model;
  std::unique_ptr<muscle::MuscleSet> muscles;
  std::vector<preprocess::Trial> trials;
  std::vector<problem::TrackedTrial> tracked;
  std::unique_ptr<problem::TrackingProblem> problem;
};
/// `output`: where IK results and fitted polynomials go.
PreparedStudy prepare_study(const Study& study, StudyMode mode, const RunOptions& options, const std::string& output);

/// The study's own checks done at the edge, before anything is read or written: each trial's
/// name is one plain file-name part (it names the run folder's files), and every file the study
/// names is a regular file. InputError naming the key and the file. run_study calls it.
void check_study_inputs(const Study& study);

/// Runs a study and writes its run folder (docs/study.md, "Run folder").
RunResult run_study(const Study& study, StudyMode mode, const RunOptions& options);

}  // namespace sprintsim::study
