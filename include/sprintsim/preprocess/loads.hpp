#pragma once
/// ExternalLoads resolved against a model and a GRF table: the per-time loads
/// the inverse dynamics applies.
#include <vector>

#include "sprintsim/model/model.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"

namespace sprintsim::preprocess {

using trial::ExternalLoadsSpec;
using trial::Table;

/// Column indices of one force resolved against the data table.
struct ResolvedForce {
  int body = 0;
  int force[3], point[3], torque[3];  ///< torque −1 when absent
};

/// Checks every body against the model and every column against the table.
std::vector<ResolvedForce> resolve_external_loads(const ExternalLoadsSpec& spec, const model::ModelSpec& model,
                                                  const Table& data);

/// Loads at time t, linearly interpolated between samples (exact at them).
std::vector<model::ExternalLoad> loads_at(const std::vector<ResolvedForce>& forces, const Table& data, double t);

}  // namespace sprintsim::preprocess
