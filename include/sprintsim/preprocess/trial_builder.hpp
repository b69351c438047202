#pragma once
/// A Trial: everything the tracking problem needs from one measured trial,
/// processed as the seed paper processes it, with names, units and a record
/// of what was done (docs/theory.md section 8).
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/trial/emg.hpp"
#include "sprintsim/trial/events.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"

namespace sprintsim::preprocess {

struct TrialOptions {
  std::string foot = "r";          ///< the stance foot of the window
  int stance = 0;                  ///< which of that foot's complete stances inside the kinematics
  double kinematics_cutoff = 20;   ///< [Hz], ≤ 0: no filter
  double grf_cutoff = 20;          ///< [Hz], ≤ 0: no filter
  double grf_time_offset = 0;      ///< [s] the GRF record lags the kinematics by this: its times are moved back
  int filter_order = 4;            ///< zero-lag Butterworth (scipy filtfilt conventions)
  double threshold = 20;           ///< vertical GRF threshold [N]
  int search_frames = 50;          ///< GRF frames before touchdown and after take-off
  /// An explicit window [s] (both or neither; NaN: from the events and search_frames), snapped
  /// to the nearest motion-capture samples; it must hold the chosen stance.
  double window_start = std::numeric_limits<double>::quiet_NaN();
  double window_end = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> emg_files;  ///< CSVs; envelopes normalised to their common maxima
  trial::EmgOptions emg;
};

/// Per-foot GRF resampled at the window's times: force [N], centre of
/// pressure [m] and free moment [N m], ground frame.
struct GrfSeries {
  std::string foot, body;
  Eigen::MatrixXd force, cop, moment;  ///< rows = window times, 3 columns
};

struct Trial {
  std::string name;
  std::vector<std::string> coordinates;  ///< model order
  Eigen::VectorXd time;                  ///< motion-capture times in the window [s]
  Eigen::MatrixXd q, v, a;               ///< filtered, splined [rad, m, /s, /s²]
  std::vector<GrfSeries> grf;
  std::vector<trial::Stance> stances;    ///< every complete stance of every foot
  trial::Stance stance;                  ///< the chosen one
  trial::Window window;
  trial::Table emg;                      ///< normalised envelopes at `time` (empty without EMG)
  trial::Table joint_moments;            ///< ID on the processed data ("*_moment", "*_force")
  Eigen::MatrixXd pelvis_residuals;      ///< the six pelvis columns of the ID [N m, N]
  std::vector<std::string> record;       ///< the processing record, one line per step
};

/// Feet of an ExternalLoads file: "r"/"l" from the applied body's suffix, with
/// the vertical (y) force column of each.
struct FootChannels {
  std::string foot, body, vertical_column;
};
std::vector<FootChannels> foot_channels(const trial::ExternalLoadsSpec& loads);

/// All complete stances of all feet, in time order.
std::vector<trial::Stance> find_all_stances(const trial::ExternalLoadsSpec& loads, const trial::Table& grf,
                                            double threshold = 20.0);

Trial make_trial(const model::Multibody& model, const std::string& kinematics_mot, const std::string& loads_xml,
                 const TrialOptions& options = {});

/// The text (or one JSON object) printed by `track_sprint trial-info`.
std::string trial_info(const std::string& loads_xml, const std::string& kinematics_mot, const std::string& foot,
                       bool json, double threshold = 20.0, int search_frames = 50);

}  // namespace sprintsim::preprocess
