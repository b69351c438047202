#pragma once
/// The sprint phases of the seed paper a synthetic trial is made for: each phase's template
/// (speed, contact and flight time, acceleration, GRF swing, posture) and the published ranges
/// its trial must fall in (docs/synthetic.md §1, §5).
#include <string>

namespace sprintsim::synth {

/// A sprint phase's template and the published ranges it must fall in.
struct SprintPhase {
  std::string name;                 ///< "early-acceleration", "mid-acceleration", "max-velocity"
  double speed = 0;                 ///< [m/s] at touchdown
  double contact_time = 0, flight_time = 0;  ///< [s]
  double acceleration = 0;          ///< [m/s²] mean horizontal acceleration over the step
  double braking_bw = 0;            ///< amplitude of the braking/propulsion swing of the horizontal GRF [BW]
  double trunk_lean_deg = 0;        ///< forward lean of the trunk (pelvis tilt + lumbar extension)
  /// Phase-specific posture: the offset of the stance hip flexion keyframes and of the swing's,
  /// the knee angle at touchdown [deg].
  double hip_offset_deg = 0, swing_hip_offset_deg = 0, knee_touchdown_deg = 0;
  /// Published ranges (min, max): speed, contact, flight, peak vertical and peak
  /// horizontal (propulsive) GRF [BW]; sources in docs/synthetic.md.
  double range_speed[2]{}, range_contact[2]{}, range_flight[2]{}, range_vertical_bw[2]{}, range_propulsive_bw[2]{};
};

/// The three phases of the seed paper; InputError naming the phase and the choices otherwise.
SprintPhase sprint_phase(const std::string& name);

}  // namespace sprintsim::synth
