#pragma once
/// A run's solution.csv: every NLP variable as "variable,time,value", written after a solve,
/// read back as named time series, and used as the start of another run on another mesh.
#include <Eigen/Core>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "sprintsim/problem/tracking_problem.hpp"

namespace sprintsim::analysis {

/// Writes every variable of x as "variable,time,value" rows (time empty for the
/// shared parameters) — the run folder's solution.csv, what warm starts read.
void write_solution(const std::string& path, const problem::TrackingProblem& problem, const Eigen::VectorXd& x);

/// A solution.csv read back: each timed series ("q[knee_angle_r]@trial", the name up to
/// ".node") as sorted (times, values), and the untimed parameters by name.
struct SolutionSeries {
  std::map<std::string, std::pair<Eigen::VectorXd, Eigen::VectorXd>> series;
  std::map<std::string, double> fixed;
};
/// InputError naming the file and line for a malformed row.
SolutionSeries read_solution_csv(const std::string& solution_csv);

/// A start point for `problem` from a solution.csv of another run: each variable
/// takes the value of the variable of the same name (group, element, trial) at
/// its own time, linearly interpolated (held beyond the ends), so the mesh may
/// differ; parameters by name; what the file lacks keeps problem's default guess.
/// `matched` (optional) receives how many variables came from the file.
/// InputError naming the file and line for a malformed row, or when nothing matches.
Eigen::VectorXd warm_start_guess(const problem::TrackingProblem& problem, const std::string& solution_csv,
                                 int* matched = nullptr);
/// The same from several solution.csv files: the first file that has a series (or parameter)
/// gives it, e.g. one run per trial as the start of a simultaneous calibration.
Eigen::VectorXd warm_start_guess(const problem::TrackingProblem& problem, const std::vector<std::string>& solution_csvs,
                                 int* matched = nullptr);

}  // namespace sprintsim::analysis
