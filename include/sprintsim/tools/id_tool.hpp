#pragma once
/// The inverse dynamics tool: kinematics (.mot) plus GRF (ExternalLoads .xml
/// and its .mot) to generalized forces (.sto), with the kinematics low-pass
/// filtered and differentiated as OpenSim's ID tool does (docs/theory.md
/// section "Tools").
#include <string>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"

namespace sprintsim::tools {

struct IdToolOptions {
  /// Low-pass cut-off for the coordinates [Hz]; ≤ 0 means no filtering.
  double cutoff_hz = -1;
  /// OpenSim-compatible processing: pad each coordinate by half its length
  /// (mirror and invert), 3rd-order Butterworth forward and backward, then a
  /// quintic spline for velocities and accelerations.
  int filter_order = 3;
  int pad_fraction_denominator = 2;  ///< pad = n / this
};

/// Coordinates of a kinematics table in model order, converted to radians
/// where the table is in degrees (rotational coordinates only). Throws naming
/// the missing column.
Eigen::MatrixXd coordinates_from_table(const model::ModelSpec& model, const trial::Table& kinematics);

/// q, q̇, q̈ at the table's times (filtered and splined).
struct ProcessedKinematics {
  Eigen::VectorXd time;
  Eigen::MatrixXd q, v, a;  ///< rows = time, cols = coordinates
};
ProcessedKinematics process_kinematics(const model::ModelSpec& model, const trial::Table& kinematics,
                                       const IdToolOptions& options);

/// Generalized forces at every kinematics time; columns named as OpenSim's
/// ID tool names them ("<coordinate>_moment" or "<coordinate>_force").
trial::Table run_inverse_dynamics(const model::Multibody& model, const trial::Table& kinematics,
                                  const trial::ExternalLoadsSpec* loads, const trial::Table* grf,
                                  const IdToolOptions& options);

}  // namespace sprintsim::tools
