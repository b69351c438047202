#pragma once
/// The run folder of a solve (docs/study.md, "Run folder"): per trial the simulated and tracked
/// series and the processed data at their own rate (.mot/.sto, readable by OpenSim), the RMSD
/// table (<trial>_rmsd.csv), EMG against activations; for the run summary.json,
/// parameters.toml (read back by `validate`) and contact_layout.xml. Results are computed
/// once, in memory, and each file is written from them.
#include <map>
#include <string>
#include <vector>

#include "sprintsim/analysis/rmsd.hpp"
#include "sprintsim/analysis/solver_diagnostics.hpp"
#include "sprintsim/muscle/muscle_set.hpp"
#include "sprintsim/nlp/sparse_nlp.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/problem/tracking_problem.hpp"

namespace sprintsim::analysis {

/// One EMG channel against the mean activation of its MTUs at the solution's times.
struct EmgComparison {
  std::string channel;
  std::vector<std::string> muscles;
  double correlation = 0;  ///< Pearson's r; NaN when either series is constant
};

/// EMG channel → MTUs: a channel not in `map` is compared with the MTU of its own name, if any.
std::vector<EmgComparison> compare_emg(const problem::TrialSolution& solution, const trial::Table& envelopes_at_solution,
                                       const std::map<std::string, std::vector<std::string>>& map,
                                       const std::vector<std::string>& muscle_names);

/// What the writers need of one trial besides its solution.
struct RunTrial {
  const preprocess::Trial* data = nullptr;  ///< the processed trial
  std::string foot;                         ///< stance foot, "r" or "l"
  std::map<std::string, std::vector<std::string>> emg_muscles;
};

/// One stage of the solve as run (a continuation's, or the one solve).
struct StageRecord {
  std::string hessian;  ///< "differenced" or "gauss-newton"
  std::string status;   ///< Ipopt's status, or why the stage stopped
  int iterations = 0;
};

struct RunInputs {
  const problem::TrackingProblem* problem = nullptr;
  const model::Multibody* model = nullptr;
  const muscle::MuscleSet* muscles = nullptr;  ///< null: torque-driven
  std::vector<RunTrial> trials;                ///< in the problem's trial order
  std::string mode;                            ///< "track", "calibrate" or "validate"
  double height = 1.8;                         ///< [m] for the moment residual in BW × height
  std::vector<StageRecord> stages;             ///< every stage in order (summary.json "stages")
};

struct RunResults {
  std::vector<TrialRmsd> rmsd;
  std::vector<std::vector<EmgComparison>> emg;
  double max_pelvis_residual_bw = 0;  ///< max of force / BW and moment / (BW × height)
  std::string table;                  ///< per trial its RMSD line and its verdict, as printed at the end of a run
  bool tracks_data = true;            ///< every trial's verdict passed (analysis/verdict.hpp)
  std::vector<std::string> failing;   ///< per failing trial: "name: does not track the data: ..."
};

/// Writes every result file of the run into `folder` (which exists) from the solution x of
/// `solve`; `violations` as analysis::constraint_violations gives them.
RunResults write_run_folder(const std::string& folder, const RunInputs& inputs, const Eigen::VectorXd& x,
                            const nlp::SolveResult& solve, const std::vector<GroupViolation>& violations,
                            double wall_seconds);

}  // namespace sprintsim::analysis
