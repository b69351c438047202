#include "sprintsim/contact/drag.hpp"

#include <cmath>
#include <string>

#include "sprintsim/core/error.hpp"

namespace sprintsim::contact {

double frontal_area(double h, double m) {
  if (!(h > 0.5 && h < 2.5)) throw InputError("height " + std::to_string(h) + " m, expected 0.5..2.5 m");
  if (!(m > 10 && m < 250)) throw InputError("body mass " + std::to_string(m) + " kg, expected 10..250 kg");
  return 0.266 * 0.2025 * std::pow(h, 0.725) * std::pow(m, 0.425);  // (40)
}

double air_density(double T, double P) {
  if (!(T > -60 && T < 60)) throw InputError("air temperature " + std::to_string(T) + " °C, expected -60..60");
  if (!(P > 400 && P < 900)) throw InputError("air pressure " + std::to_string(P) + " mmHg, expected 400..900");
  return 1.293 * (P / 760.0) * 273.0 / (273.0 + T);  // (41)
}

DragValue calc_drag(double speed, double wind, double A, double Cd, double rho) {
  DragValue d;
  const double u = speed - wind;  // air speed relative to the runner
  const double k = 0.5 * rho * A * Cd;
  d.force = -k * u * std::abs(u);  // (42)
  d.dforce_dspeed = -2.0 * k * std::abs(u);
  d.d2force_dspeed2 = -2.0 * k * (u > 0 ? 1.0 : (u < 0 ? -1.0 : 0.0));
  d.dforce_dwind = -d.dforce_dspeed;
  d.dforce_darea = -0.5 * rho * Cd * u * std::abs(u);
  d.dforce_dcd = -0.5 * rho * A * u * std::abs(u);
  return d;
}

SpringValue calc_rotational_spring(double q, double k, double q0) {
  return {-k * (q - q0), -k, -(q - q0)};  // (43)
}

}  // namespace sprintsim::contact
