#pragma once
/// The quick-start job (`track_sprint demo`): the bundled model's summary, the demo trial made
/// from its known motion (synth/demo_trial.hpp), inverse kinematics on the trial's markers
/// compared with that motion, and inverse dynamics with the trial's GRF.
#include <string>
#include <vector>

#include "sprintsim/synth/demo_trial.hpp"

namespace sprintsim::synth {

/// A model file shipped in data/models/ (e.g. "sprintsim_demo.osim"), looked for beside the
/// running executable's build or install tree (../data/models, ../../data/models,
/// ../share/sprintsim/models) and then in ./data/models. InputError "the bundled model
/// data/models/FILE was not found; pass --model" when none has it.
std::string find_bundled_model(const std::string& file);

struct DemoOptions {
  std::string output = "demo_output";  ///< folder, created; an existing one needs `force`
  std::string model;                   ///< "" : the bundled sprintsim_demo.osim
  bool force = false;
};

struct DemoResult {
  std::string model_summary;  ///< model::model_summary_text of the model
  DemoTrialFiles trial;
  std::string ik_motion, ik_marker_errors, id_forces;  ///< the files written
  int ik_frames = 0, ik_frames_not_converged = 0;
  double marker_error_rms_mean = 0;  ///< mean over the frames of the marker RMS error [m]
  double truth_max_difference = 0;   ///< largest |IK − known motion| over coordinates and frames [deg or m]
  int id_rows = 0;
  std::vector<std::string> force_labels;  ///< the generalized forces, as the ID tool names them
  std::vector<double> peak_forces;        ///< max |τ| of each over the trial [N m or N]
};

/// Runs the demo into options.output: demo_markers.trc, demo_grf.mot/.xml, demo_truth.mot,
/// demo_ik.mot (+ _marker_errors.sto) and demo_id.sto (coordinates low-pass filtered at 12 Hz).
/// InputError when the folder exists without `force`, cannot be created, or the model is bad.
DemoResult run_demo(const DemoOptions& options);

}  // namespace sprintsim::synth
