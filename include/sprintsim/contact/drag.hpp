#pragma once
/// Aerodynamic drag after Samozino et al. (2016): F = −½ ρ A_f C_d (v − w)|v − w|
/// along the running direction, with the frontal area from height and mass and
/// the air density from temperature and pressure (docs/theory.md eqs. 40–43).

namespace sprintsim::contact {

/// A_f = 0.266 · 0.2025 h^0.725 m^0.425 [m²] (h [m], m [kg]): Du Bois body
/// surface area times the frontal fraction 0.266.
double frontal_area(double height_m, double mass_kg);

/// ρ = 1.293 · (P / 760) · 273 / (273 + T) [kg/m³] (P [mmHg], T [°C]).
double air_density(double temperature_c, double pressure_mmhg);

/// Drag force along the running direction [N] and its derivatives.
struct DragValue {
  double force = 0;       ///< F [N] (negative: opposes forward running)
  double dforce_dspeed = 0;
  double d2force_dspeed2 = 0;
  double dforce_dwind = 0;
  double dforce_darea = 0;  ///< ∂F/∂A_f (for calibrating the area)
  double dforce_dcd = 0;
};

/// speed: forward speed of the application point [m/s]; wind: air speed in
/// the running direction [m/s] (a tail wind is positive).
DragValue calc_drag(double speed, double wind, double frontal_area_m2, double drag_coefficient, double air_density);

/// MTP rotational spring τ = −k (q − q₀) and its partials.
struct SpringValue {
  double tau = 0, dtau_dq = 0, dtau_dk = 0;
};
SpringValue calc_rotational_spring(double q, double stiffness, double rest_angle = 0.0);

}  // namespace sprintsim::contact
