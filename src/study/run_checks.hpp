#pragma once
// The run folder's input rule, shared by the commands that write into a study's folder
// (track, calibrate, validate in run.cpp; check-derivatives in check_study.cpp).
#include <string>

#include "sprintsim/study/study.hpp"

namespace sprintsim::study {

/// Throws InputError when a file the study reads lies in `run_folder` under a name the run
/// writes (study.toml, solution.csv, polynomials.txt, ..., and each trial's NAME_*), compared
/// by folder identity. A folder that does not exist yet holds no inputs.
void check_run_folder_inputs(const Study& s, const std::string& run_folder, const std::string& parameters);

}  // namespace sprintsim::study
