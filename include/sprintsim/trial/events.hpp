#pragma once
/// Touchdown and take-off from a vertical GRF threshold, and the analysis
/// window of the seed paper: a stance plus the flight before and after, found
/// by going 50 GRF frames back from touchdown and forward from take-off and
/// snapping to the nearest motion-capture sample (docs/theory.md eq. 47).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "sprintsim/trial/storage.hpp"

namespace sprintsim::trial {

struct Stance {
  std::string foot;                 ///< "r" or "l"
  /// [s]: the first GRF sample at or above the threshold, and the first one
  /// below it again (so takeoff − touchdown is the number of loaded samples / rate)
  double touchdown = 0, takeoff = 0;
  Eigen::Index first = 0, last = 0;   ///< their GRF rows
};

/// Every complete stance (threshold crossed upwards and downwards inside the
/// record) in the given vertical-force column. Throws when the threshold is
/// never crossed.
std::vector<Stance> find_stances(const Table& grf, const std::string& vertical_column, const std::string& foot,
                                 double threshold = 20.0);

struct Window {
  double start = 0, end = 0;  ///< [s], on motion-capture sample times
  int search_frames = 50;
};

/// The window around `stance`. Throws (naming the file) when it runs off the
/// GRF record or off the motion-capture times.
Window analysis_window(const Stance& stance, const Table& grf, const Eigen::VectorXd& mocap_times,
                       int search_frames = 50, const std::string& mocap_file = "");

}  // namespace sprintsim::trial
