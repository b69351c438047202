#pragma once
/// The parts of the synthetic-trial generator (docs/synthetic.md) shared between the files of
/// src/synth/: the template (§1, docs/theory.md eqs. 120–122a), the truth model and solve (§2),
/// the lab (§3), the metrics (§3, §5) and the files written (§4). Private: not installed.
#include <Eigen/Core>

#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "sprintsim/analysis/solution_file.hpp"
#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/study/study.hpp"
#include "sprintsim/synth/synth.hpp"
#include "sprintsim/trial/storage.hpp"

namespace sprintsim::synth {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;  ///< [m/s²]
constexpr double kDeg = kPi / 180.0;
constexpr double kGrfRate = 2000.0, kMocapRate = 250.0, kTemplateRate = 500.0;  ///< [Hz]
constexpr double kTouchdown = 0.3;  ///< [s] file time of the right touchdown
constexpr double kStartX = 2.0;     ///< [m] pelvis_tx of the template at touchdown (less the limbs' COM shift)

/// The generator's seeded randomness: one engine, drawn from in a fixed order (docs/synthetic.md §6).
struct SynthRandom {
  explicit SynthRandom(std::uint64_t seed) : engine(seed) {}
  std::mt19937_64 engine;
  std::normal_distribution<double> normal{0.0, 1.0};
  std::uniform_real_distribution<double> uni{-1.0, 1.0};
};

// ---- files.cpp: text and the files written (docs/synthetic.md §4) ----------------------------

/// v with 10 significant digits.
std::string num(double v);
/// s as a TOML basic string (quotes and backslashes escaped).
std::string toml_string(const std::string& s);
/// A right-foot GRF record (OpenSim names) and the ExternalLoads file that applies it to calcn_r.
void write_grf(const std::string& mot, const std::string& xml, const Eigen::VectorXd& t, const Eigen::MatrixXd& g,
               const std::string& title);
/// Coordinates over time (rows), rotations written in degrees.
void write_kinematics(const std::string& path, const model::ModelSpec& spec, const Eigen::VectorXd& t,
                      const Eigen::MatrixXd& q, const std::string& title);

// ---- template_grf.cpp: timing, GRF and the COM path (docs/theory.md eqs. 120, 121) -------------

/// The template's stride timing and GRF (per unit mass) for one phase.
struct StepTiming {
  double tc, tf, ts, stride;  ///< contact, flight, step, stride [s]
  double v0;                  ///< horizontal speed at touchdown [m/s]
  double drag_per_mass;       ///< [m/s²] at v0 (template only)
  double propulsion;          ///< amplitude N/m of the net-impulse half sine [m/s²]
};
/// The model's mass [kg]: the sum of its bodies'.
double total_mass(const model::ModelSpec& spec);
/// Frontal area [m²] of a sprinter of 1.79 m and the given mass [kg] (Samozino et al. 2016).
double frontal_area(double mass);
StepTiming make_step_timing(const SprintPhase& ph, const SynthOptions& o, double mass);
/// Template GRF per unit body mass at time tau after touchdown (zero outside stance; eq. 120).
Eigen::Vector3d grf_per_mass(const SprintPhase& ph, const StepTiming& T, double tau);

/// The whole body's COM path that the template GRF, gravity and drag give (eq. 121).
struct ComPath {
  Eigen::VectorXd time;  ///< [s] 2000 Hz from 0
  Eigen::MatrixXd pos;   ///< [m] COM displacement from touchdown, rows = time
  int touchdown = 0;     ///< the sample of touchdown
};
ComPath integrate_com_path(const SprintPhase& ph, const StepTiming& T, double duration);

struct TemplateSeries {
  Eigen::VectorXd time;            ///< template samples [s]
  Eigen::MatrixXd q;               ///< rows = time, model coordinate order [rad, m]
  Eigen::VectorXd grf_time;        ///< 2000 Hz
  Eigen::MatrixXd grf;             ///< fx fy fz px py pz tx ty tz (right foot)
};
/// The template GRF on grf_time (fx fy fz px py pz tx ty tz); the centre of pressure from the
/// contact model's on the stance poses (`cop`, a foot with toes) or rolling from under the
/// midfoot to under the toes.
Eigen::MatrixXd make_template_grf(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                                  const ComPath& path, const TemplateSeries& poses, bool has_toes,
                                  const std::vector<std::pair<double, Eigen::Vector3d>>& cop);

// ---- template_pose.cpp: the keyframe poses ---------------------------------------------------

/// A periodic C¹ curve through keyframes (phase in [0, 1), value), Catmull–Rom.
class PeriodicCurve {
public:
  PeriodicCurve(std::vector<std::pair<double, double>> keys);
  double operator()(double phase) const;

private:
  std::vector<std::pair<double, double>> k_;
};

/// Joint-angle templates of one leg over the stride (phase 0 = touchdown), degrees.
struct LegTemplate {
  PeriodicCurve hip_flexion, hip_adduction, hip_rotation, knee, ankle, subtalar, mtp;
};
/// s: the stance's fraction of the stride; sweep: the stance hip's sweep (1 = ±25°).
LegTemplate leg_template(const SprintPhase& ph, double s, double sweep);
/// q of the template at time t (pelvis translations left at zero).
Eigen::VectorXd template_pose(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                              const LegTemplate& right, const LegTemplate& left, double t);
/// The height of the lowest point of the layout's spheres [m]; *lowest: that sphere's centre.
double sphere_bottom(const model::Multibody& mb, const Eigen::VectorXd& q, const contact::FootLayout& L,
                     Eigen::Vector3d* lowest = nullptr);
/// The stance hip sweep that keeps the stance foot's lowest point in place (bisection; logged).
double find_stance_sweep(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                         const contact::FootLayout& layout, std::ostream* log);

// ---- stance_foot.cpp: the stance leg's correction (docs/theory.md eqs. 122, 122a) --------------

/// A point of a body: where the stance foot is held.
struct Anchor {
  int body = -1;
  Eigen::Vector3d point;
};

/// The right leg and foot as the stance correction moves them.
struct StanceLeg {
  const model::Multibody& mb;
  const contact::FootLayout& layout;
  double mtp_stiffness;     ///< [N m/rad] the truth's MTP spring
  double hs;                ///< [s] template sample interval (the spheres' backward differences)
  int toes_body = -1, imtp = -1;
  bool has_toes = false;    ///< stands on its forefoot, the toes balanced by the MTP angle (eq. 122a)
  int hip = -1, knee = -1, ankle = -1;
  std::vector<int> dofs{};  ///< hip flexion, knee (and ankle) angle: the correction's unknowns
  double lo[3] = {-45 * kDeg, -110 * kDeg, -50 * kDeg}, hi[3] = {90 * kDeg, -3 * kDeg, 30 * kDeg};  ///< their limits [rad]
};
StanceLeg make_stance_leg(const model::Multibody& mb, const contact::FootLayout& layout, double mtp_stiffness, double hs);

/// The correction's state over one stance.
struct StanceState {
  Anchor first;               ///< the lowest holdable sphere at touchdown (with toes: the ball of the foot)
  Anchor held;                ///< the point that keeps its place on the floor
  double held_x = 0;          ///< [m] its place
  double last_ty = 0;         ///< [m] its height at the last solved sample
  bool released = false;      ///< the leg could not reach the held point any more
  double released_at = 0;     ///< [s] after touchdown
  /// The joint corrections at the last solved stance sample (t_corr) and their rate, faded out
  /// over t_fade after it.
  std::vector<int> fade_dofs;
  std::vector<double> corr, corr_rate;
  double t_corr = 0, t_fade = 0;
  double carried = 0;         ///< sum over the solved samples of the poses' vertical force / the template's
  int stance_samples = 0;
  std::vector<std::pair<double, Eigen::Vector3d>> cop;  ///< the contact model's centre of pressure per solved sample
};
/// The state at touchdown, the foot held by the anchor found on the touchdown pose q_td.
StanceState start_stance(const StanceLeg& leg, const Eigen::VectorXd& q_td, const StepTiming& T);

/// Where the whole body's COM must be at a sample, and the pelvis translations that move it there.
struct ComTarget {
  const model::Multibody& mb;
  int ix, iy, iz;
  Eigen::Vector3d com;
};
/// Moves the pelvis so that the COM of q is the target's; returns how far it moved [m].
double follow_com(const ComTarget& target, Eigen::VectorXd& q);

/// One stance sample: its time, target COM and GRF, the pose before and the uncorrected pose.
struct StanceSample {
  ComTarget com;
  Eigen::Vector3d force;       ///< [N] the template's GRF
  double t, tau, tc;           ///< [s] time, after touchdown, contact time
  Eigen::VectorXd qprev;       ///< the corrected pose of the sample before
  Eigen::VectorXd q_template;  ///< the keyframe pose (with the tilt offset) of this sample
};
/// The stance leg's correction of pose q (the pelvis on its COM path) at one stance sample.
void correct_stance_sample(const StanceLeg& leg, StanceState& st, const StanceSample& s, Eigen::VectorXd& q);
/// After take-off: the correction fades out over half a flight (C¹ cubic Hermite to zero).
void apply_fade(const StanceState& st, Eigen::VectorXd& q, double t);

// ---- template.cpp ------------------------------------------------------------------------------

/// The template of one right stance with the flights about it (docs/synthetic.md §1); logged.
TemplateSeries make_template(const model::Multibody& mb, const SprintPhase& ph, const StepTiming& T,
                             const contact::FootLayout& layout, double duration, double mtp_stiffness, std::ostream* log);

// ---- truth.cpp: the truth model and its solve (docs/synthetic.md §2) ---------------------------

/// The truth model: the base model's XML with the torso's mass and COM changed; a note when the
/// model has no torso ("" otherwise).
std::string write_truth_model(const std::string& base, const std::string& out, double mass_scale, double com_shift);
/// The default right-foot layout on the model's bodies, its spheres moved by the seed, with the
/// truth's contact parameters.
contact::FootLayout make_truth_layout(const model::ModelSpec& spec, const SynthOptions& o, const std::string& base_model,
                                      SynthRandom& random);

/// The truth solve's inputs: the files it tracks and its window margin.
struct TruthInputs {
  std::string folder;            ///< the trial's output folder (absolute)
  std::string model, layout;     ///< truth/model.osim, truth/contact_layout.xml
  std::string kinematics, loads; ///< the template's kinematics and ExternalLoads
  double margin = 0;             ///< [s] truth window: stance ± margin
};
struct TruthSolve {
  study::RunResult stage1, stage2;
  std::string solution_folder;   ///< stage 2's run folder
  std::string polynomials;       ///< the MTU polynomials the truth solved with
};
/// The template tracked by the truth model, in two stages (logged).
TruthSolve solve_truth(const model::Multibody& mb, const SynthOptions& o, const TruthInputs& in, std::ostream* log);

// ---- lab.cpp: the truth measured as a lab does (docs/synthetic.md §3) ---------------------------

/// Cubic Hermite interpolation of a series with its derivative (*d: the interpolant's derivative).
double hermite(const Eigen::VectorXd& t, const Eigen::VectorXd& y, const Eigen::VectorXd& dy, double x, double* d);

/// The truth solution read back: the series of a run folder's solution.csv over the truth window.
struct TruthSolution {
  const model::Multibody& mb;
  std::string file;                  ///< the solution.csv read
  analysis::SolutionSeries series;
  double w0 = 0, w1 = 0;             ///< [s] the truth window
};
TruthSolution read_truth_solution(const model::Multibody& mb, const std::string& run_folder);
/// The series of key; InputError naming the file and the key when it is missing.
const std::pair<Eigen::VectorXd, Eigen::VectorXd>& truth_series(const TruthSolution& s, const std::string& key);
/// q (Hermite with q̇) and v (linear) of the truth at time t.
void truth_state_at(const TruthSolution& s, double t, Eigen::VectorXd& q, Eigen::VectorXd& v);

/// Samples over time: as the lab records them and the truth before the lab's noise.
struct LabRecord {
  Eigen::VectorXd time;
  Eigen::MatrixXd data, truth;
};
/// Kinematics at 250 Hz over the truth window with the noise of an IK result.
LabRecord measure_kinematics(const TruthSolution& s, const SynthOptions& o, SynthRandom& random);
/// The truth contact model's GRF at 2000 Hz, delayed by the time offset; data: after the lab's
/// noise, low-pass and threshold (fx fy fz px py pz tx ty tz).
LabRecord measure_grf(const TruthSolution& s, const contact::FootLayout& layout, const SynthOptions& o, SynthRandom& random);

/// EMG-like signals from the truth's activations at the GRF samples, and the channels' MTUs as
/// a TOML inline table (the study files' emg_muscles).
struct EmgRecord {
  trial::Table table;
  std::string muscles_toml;
};
EmgRecord measure_emg(const TruthSolution& s, const Eigen::VectorXd& time, SynthRandom& random);

// ---- metrics.cpp ---------------------------------------------------------------------------------

/// The truth's metrics (before noise) into res, each checked against the phase's published range.
void calc_truth_metrics(const TruthSolution& s, const LabRecord& kinematics, const LabRecord& grf, const SprintPhase& ph,
                        double mass, double grf_time_offset, SynthResult& res);

// ---- files.cpp: the study files and the truth file -----------------------------------------------

/// What the study files and the truth file state besides the options.
struct TrialFacts {
  std::string folder;          ///< the output folder (absolute)
  std::string base_model;
  std::string polynomials;     ///< the copy in the folder ("" : none)
  std::string emg_muscles;     ///< EmgRecord::muscles_toml
  double w0 = 0, w1 = 0;       ///< [s] the truth window
  double margin = 0;           ///< [s] stance ± margin
  double mass = 0, area = 0;   ///< [kg], [m²]
};
/// study.toml, study_truth.toml and study_no_drag.toml (appended to res.files).
void write_study_files(const SynthOptions& o, const TrialFacts& facts, SynthResult& res);
/// truth.toml: every effect and its value, the template, the noise, the metrics.
void write_truth_file(const SynthOptions& o, const SprintPhase& ph, const StepTiming& T,
                      const contact::FootLayout& layout, const TrialFacts& facts, SynthResult& res);

}  // namespace sprintsim::synth
