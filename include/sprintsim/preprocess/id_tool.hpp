#pragma once
/// The inverse dynamics tool: kinematics (.mot) plus GRF (ExternalLoads .xml
/// and its .mot) to generalized forces (.sto), with the kinematics low-pass
/// filtered and differentiated as OpenSim's ID tool does (docs/theory.md
/// section "Tools").
#include <string>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"

namespace sprintsim::preprocess {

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

/// One candidate GRF-to-kinematics time offset δ (the GRF record lags the
/// kinematics by δ: its times are moved back by δ, as `trial.grf_time_offset`
/// does) and the RMS of the pelvis (root joint) residuals of the inverse
/// dynamics over the frames the shifted GRF covers (docs/theory.md eq. 27a).
struct GrfOffsetScanRow {
  double offset = 0;       ///< δ [s]
  double force_rms = 0;    ///< RMS of |root force residual| [N]
  double moment_rms = 0;   ///< RMS of |root moment residual| [N m]
  int frames = 0;
};
struct GrfOffsetScan {
  std::vector<GrfOffsetScanRow> rows;
  int best = -1;           ///< the row of the smallest force RMS
  double body_weight = 0;  ///< [N], the model's total mass × |g|
};
/// The residual-based estimate of the GRF time offset: for δ from −max to max
/// in steps of `step` [s], the inverse dynamics of the (filtered) kinematics
/// with the GRF shifted by δ, over the frames in [start, end] (all when end ≤ start).
/// Throws when the model has no free root joint or no frame is covered.
GrfOffsetScan scan_grf_offset(const model::Multibody& model, const trial::Table& kinematics,
                              const trial::ExternalLoadsSpec& loads, const trial::Table& grf, const IdToolOptions& options,
                              double max_offset, double step, double start = 0, double end = 0);

}  // namespace sprintsim::preprocess
