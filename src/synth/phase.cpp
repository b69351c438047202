// The sprint phases' templates and published ranges (docs/synthetic.md §1, §5).
#include "sprintsim/synth/phase.hpp"

#include "sprintsim/core/error.hpp"

namespace sprintsim::synth {

SprintPhase sprint_phase(const std::string& name) {
  SprintPhase p;
  p.name = name;
  auto range = [](double* r, double a, double b) { r[0] = a, r[1] = b; };
  if (name == "max-velocity") {
    p.speed = 9.5, p.contact_time = 0.100, p.flight_time = 0.120, p.acceleration = 0.0, p.braking_bw = 0.35;
    p.trunk_lean_deg = 8, p.hip_offset_deg = 0, p.swing_hip_offset_deg = 0, p.knee_touchdown_deg = -25;
    range(p.range_speed, 8.5, 11.5), range(p.range_contact, 0.08, 0.12), range(p.range_flight, 0.10, 0.15);
    range(p.range_vertical_bw, 2.8, 4.8), range(p.range_propulsive_bw, 0.1, 0.6);
  } else if (name == "mid-acceleration") {
    // a = 1.2 m/s²: (v_max − v)/τ of a mono-exponential velocity profile (τ ≈ 1.3 s, v_max ≈ 9.4 m/s);
    // higher values put the truths' propulsive peaks above the phase's range (docs/synthetic.md §1).
    p.speed = 7.8, p.contact_time = 0.125, p.flight_time = 0.105, p.acceleration = 1.2, p.braking_bw = 0.25;
    p.trunk_lean_deg = 20, p.hip_offset_deg = 16, p.swing_hip_offset_deg = 3, p.knee_touchdown_deg = -56;
    range(p.range_speed, 7.0, 9.0), range(p.range_contact, 0.10, 0.15), range(p.range_flight, 0.08, 0.13);
    range(p.range_vertical_bw, 2.3, 3.6), range(p.range_propulsive_bw, 0.2, 0.8);
  } else if (name == "early-acceleration") {
    p.speed = 5.8, p.contact_time = 0.150, p.flight_time = 0.075, p.acceleration = 2.8, p.braking_bw = 0.12;
    p.trunk_lean_deg = 40, p.hip_offset_deg = 32, p.swing_hip_offset_deg = 12, p.knee_touchdown_deg = -60;
    range(p.range_speed, 4.5, 7.0), range(p.range_contact, 0.13, 0.20), range(p.range_flight, 0.04, 0.10);
    range(p.range_vertical_bw, 1.8, 2.8), range(p.range_propulsive_bw, 0.4, 1.1);
  } else {
    throw InputError("unknown sprint phase '" + name +
                     "'; expected early-acceleration, mid-acceleration or max-velocity");
  }
  return p;
}

}  // namespace sprintsim::synth
