#pragma once
/// Synthetic sprint trials with known effects (issue 7, docs/synthetic.md).
///
/// A parametric template of one right stance with the flight before and after
/// (speed, contact and flight time, GRF shape, trunk lean of a sprint phase) is
/// tracked by a *truth* model whose effects are set to stated values, on a mesh
/// finer than the tracking default; its dynamically consistent solution is then
/// measured as a lab would: kinematics at 250 Hz, GRF from the contact model at
/// 2000 Hz with a time offset, seeded noise, force-plate threshold and filtering,
/// EMG-like signals from the activations. Written: what a lab writes (.mot
/// kinematics, GRF .mot + ExternalLoads .xml, EMG CSV), a truth file with every
/// effect and its value, and study files that track the trial.
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "sprintsim/synth/metrics.hpp"
#include "sprintsim/synth/phase.hpp"

namespace sprintsim::synth {

struct SynthOptions {
  std::string phase = "max-velocity";
  std::string model;          ///< "" : the bundled sprinter (data/models/sprintsim_sprinter.osim)
  std::string polynomials;    ///< MTU polynomial file of the model ("" : fitted)
  std::string output;         ///< folder (required)
  std::uint64_t seed = 1;
  int intervals = 30;         ///< truth mesh intervals over the truth window
  int tracking_intervals = 10;  ///< the mesh of the study files written for the trial (intervals / 3 at most)
  bool muscles = true;
  bool force = false;
  std::vector<std::string> overrides;  ///< --set KEY=VALUE on the truth study
  /// The truth study's weights.com and weights.grf (multipliers of w₁, theory.md (107a), (107b)).
  double truth_com_weight = 5.0, truth_grf_weight = 3.0;
  // The truth model's effects (none on a default or a bound of the tracking study).
  bool drag = true;
  double drag_coefficient = 0.84, wind = 0.4;
  double mtp_stiffness = 58.0;
  double contact_stiffness = 2.5e6, contact_dissipation = 0.62, sphere_shift = 0.004;  ///< [N/m²], [s/m], [m] (max)
  double transition_velocity = 0.1;
  double friction_smoothing = 0.05;  ///< eps of the smooth min in the friction law (docs/theory.md eq. 37a)
  double torso_mass_scale = 1.03, torso_com_shift = 0.01;  ///< [-], [m] along the torso's y axis
  double strength_scale = 2.5;
  double grf_time_offset = 0.004;  ///< [s] GRF record lags the kinematics by this
  double lab_grf_cutoff = 120.0;   ///< [Hz] the lab's GRF low-pass (4th order, zero lag)
  /// `synth --effects FILE`: the file the effects came from ("" : the stated values above).
  std::string effects_file;
  // Lab measurement noise (standard deviations).
  double noise_angle_deg = 0.2, noise_translation = 0.0005, noise_force = 2.0;
};

struct SynthResult {
  std::string folder;
  bool converged = false;
  std::string status;
  /// Runs of truth GRF samples loaded to 20 N or more; contact time, take-off and flight time
  /// are those of the first (a trial of one stance has one).
  int contacts = 0;
  double speed = 0, contact_time = 0, flight_time = 0, step_length = 0;
  double peak_vertical_bw = 0, peak_braking_bw = 0, peak_propulsive_bw = 0;
  /// The truth's whole-body COM vertical rate at touchdown and take-off [m/s] (the template's is
  /// ∓ g t_f / 2): a truth whose COM moves flatter than the template's has a short flight.
  double com_rate_touchdown = 0, com_rate_takeoff = 0;
  std::vector<std::string> in_range_failures;  ///< metrics outside the phase's published range
  std::vector<std::string> files;
};

/// The effects at the values the generated study.toml tracks with (drag off, MTP 65 N m/rad,
/// the default contact layout, strength 2, no segment change, no GRF delay).
void tracking_defaults(SynthOptions& options);
/// `synth --effects FILE.toml`: tracking_defaults, then the file's [effects.*] values (the tables
/// of truth.toml; e.g. [effects.drag] drag_coefficient = 0.8). InputError naming the file, line
/// and key for anything else.
void read_effects_file(const std::string& file, SynthOptions& options);

/// Generates a trial into options.output. The truth solve's run folders are kept
/// under truth/. Throws InputError for bad options or an existing folder without force.
SynthResult synth_trial(const SynthOptions& options, std::ostream* progress = nullptr);

}  // namespace sprintsim::synth
