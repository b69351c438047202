#include "sprintsim/synth/demo_run.hpp"

#include <algorithm>
#include <filesystem>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/output_guard.hpp"
#include "sprintsim/model/model_info.hpp"
#include "sprintsim/preprocess/id_tool.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

namespace sprintsim::synth {

namespace fs = std::filesystem;

std::string find_bundled_model(const std::string& file) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec)
    for (const char* d : {"../data/models", "../../data/models", "../share/sprintsim/models"})
      candidates.push_back(exe.parent_path() / d / file);
  candidates.push_back(fs::path("data/models") / file);
  for (const auto& c : candidates)
    if (fs::exists(c, ec)) return c.lexically_normal().string();
  throw InputError("the bundled model data/models/" + file + " was not found; pass --model");
}

DemoResult run_demo(const DemoOptions& options) {
  const std::string& dir = options.output;
  const std::string model_path = options.model.empty() ? find_bundled_model("sprintsim_demo.osim") : options.model;
  std::error_code ec;
  if (fs::exists(dir, ec) && !options.force)
    throw InputError(dir + ": output folder exists; pass --force to replace its demo files or choose --output");
  check_outside_folder(model_path, "model (--model)", dir, "demo");
  check_folder_writable(dir, "output folder (--output)");
  if (!fs::exists(dir, ec) && !fs::create_directories(dir, ec))
    throw InputError(dir + ": cannot create the output folder" + (ec ? ": " + ec.message() : ""));
  DemoResult r;
  const auto spec = model::read_osim(model_path);
  r.model_summary = model::model_summary_text(spec);
  const model::Multibody mb(spec);
  r.trial = make_demo_trial(mb, dir);
  const auto ik = preprocess::run_inverse_kinematics(mb, trial::read_trc(r.trial.markers), {});
  r.ik_motion = dir + "/demo_ik.mot";
  r.ik_marker_errors = dir + "/demo_ik_marker_errors.sto";
  trial::write_storage(r.ik_motion, ik.motion);
  trial::write_storage(r.ik_marker_errors, ik.marker_errors);
  r.ik_frames = static_cast<int>(ik.motion.time.size());
  r.ik_frames_not_converged = ik.frames_not_converged;
  r.marker_error_rms_mean = ik.marker_errors.data.col(1).mean();
  const auto truth = trial::read_storage(r.trial.truth_mot);
  for (Eigen::Index c = 0; c < truth.data.cols(); ++c)
    r.truth_max_difference =
        std::max(r.truth_max_difference, (truth.data.col(c) - ik.motion.data.col(c)).cwiseAbs().maxCoeff());
  const auto loads = trial::read_external_loads(r.trial.grf_xml);
  const auto grf = trial::read_storage(loads.datafile);
  preprocess::IdToolOptions id;
  id.cutoff_hz = 12;
  // The motion as written (degrees, rounded as the file holds it), as a user's ID run would read it.
  const auto tau = preprocess::run_inverse_dynamics(mb, trial::read_storage(r.ik_motion), &loads, &grf, id);
  r.id_forces = dir + "/demo_id.sto";
  trial::write_storage(r.id_forces, tau);
  r.id_rows = static_cast<int>(tau.time.size());
  r.force_labels = tau.labels;
  for (Eigen::Index c = 0; c < tau.data.cols(); ++c) r.peak_forces.push_back(tau.data.col(c).cwiseAbs().maxCoeff());
  return r;
}

}  // namespace sprintsim::synth
