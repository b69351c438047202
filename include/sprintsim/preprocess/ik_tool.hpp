#pragma once
/// The inverse kinematics tool: a .trc to coordinates (.mot, degrees) frame by
/// frame, as OpenSim's IK tool (every model marker found in the .trc, weight 1
/// unless a weights file says otherwise; locked coordinates honoured).
#include <map>
#include <string>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/trial/storage.hpp"
#include <ostream>

#include "sprintsim/trial/trc.hpp"

namespace sprintsim::preprocess {

struct IkToolOptions {
  std::map<std::string, double> locks;    ///< coordinate → value [rad or m]
  std::map<std::string, double> weights;  ///< marker → weight; absent = 1
  bool weights_exclusive = false;         ///< only the markers named in weights
  double start_time = -1e30, end_time = 1e30;
  /// One line when the inputs are checked and the frames start: "ik: K frames, M markers, N coordinates".
  std::ostream* progress = nullptr;
};

struct IkToolResult {
  trial::Table motion;         ///< coordinates, degrees for rotations
  trial::Table marker_errors;  ///< total_squared_error, marker_error_RMS, marker_error_max
  std::vector<std::string> markers_used;
  int frames_not_converged = 0;
};

/// Marker weights from a file: "NAME WEIGHT" per line ('#' comments), or an
/// OpenSim IK setup/task-set .xml (IKMarkerTask name, apply, weight).
std::map<std::string, double> read_marker_weights(const std::string& path, bool* exclusive);

IkToolResult run_inverse_kinematics(const model::Multibody& model, const trial::MarkerData& markers,
                                    const IkToolOptions& options);

}  // namespace sprintsim::preprocess
