#pragma once
/// Fitting MTU polynomials to a model's exact path geometry: the sampling,
/// the spanned-coordinate detection, the order search and the fit report
/// (docs/theory.md section 10).
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/muscle/polynomial.hpp"

namespace sprintsim::preprocess {

struct PolynomialFitOptions {
  int samples = 1500;             ///< training poses
  int validation_samples = 500;   ///< held-out poses
  int max_order = 8;
  double length_tolerance = 0.5e-3;      ///< RMS [m] the chosen order must meet on training poses
  double moment_arm_tolerance = 0.5e-3;  ///< RMS [m]
  double span_threshold = 1e-4;  ///< a coordinate is spanned when some |r| exceeds this [m]
  unsigned seed = 1;
  /// Sampling range per coordinate [rad or m]; others use the defaults of
  /// `default_sampling_ranges()` intersected with the model's ranges.
  std::map<std::string, std::pair<double, double>> ranges;
};

/// The default sampling box: a wide sprint-oriented range per coordinate
/// family (hip flexion −40..120°, knee −140..10°, ...), see theory.md.
std::map<std::string, std::pair<double, double>> default_sampling_ranges(const model::ModelSpec& spec);

struct PolynomialFitResult {
  std::vector<muscle::MtuPolynomial> polynomials;
  std::string report;  ///< one line per MTU: spanned coordinates, order, errors
};

/// Throws InputError unless samples and validation_samples are in [1, 1e6], max_order in [1, 16]
/// and the tolerances finite and > 0. `prefix` and `dash` spell the option names as the caller's
/// user knows them: ("fit-polynomials: --", true) gives "fit-polynomials: --max-order".
void check_polynomial_fit_options(const PolynomialFitOptions& options, const std::string& prefix = "",
                                  bool dash = false);

/// Fits every muscle's MTU polynomial (options checked by check_polynomial_fit_options).
PolynomialFitResult fit_muscle_polynomials(const model::Multibody& model, const PolynomialFitOptions& options = {});

/// Sets coordinate_index of each polynomial from the model (InputError naming
/// a coordinate the model lacks).
void bind_polynomials(std::vector<muscle::MtuPolynomial>& polys, const model::ModelSpec& spec);

/// InputError naming `file` unless the polynomials read from it hold exactly one per muscle of
/// the model, each on the model's coordinates (a muscle left out would silently leave the model).
void check_polynomials_cover(const std::vector<muscle::MtuPolynomial>& polys, const model::ModelSpec& spec,
                             const std::string& file);

}  // namespace sprintsim::preprocess

#include "sprintsim/muscle/muscle_set.hpp"

namespace sprintsim::preprocess {

/// A MuscleSet from a model and its fitted polynomials: De Groote parameters
/// from the model's muscles with Fᴹ₀ × strength_scale (the paper uses 2) and
/// vᴹmax = 12 lᴹ₀/s.
muscle::MuscleSet make_muscle_set(const model::ModelSpec& spec, std::vector<muscle::MtuPolynomial> polys,
                                  double strength_scale = 2.0, double max_contraction_velocity = 12.0,
                                  double fiber_damping = 0.01, double passive_zero_length = 1.0);

}  // namespace sprintsim::preprocess
