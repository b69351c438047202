#pragma once
/// OpenSim tables: .mot and .sto (every header variant: "version=1 / nRows /
/// nColumns / inDegrees / endheader", the older "datacolumns / datarows /
/// range" style, free text lines), read with line-numbered errors and written
/// whole (temporary file, then rename).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace sprintsim::trial {

struct Table {
  std::string name;                 ///< first header line
  std::string file;                 ///< where it came from (for messages)
  std::vector<std::string> labels;  ///< data columns, without "time"
  Eigen::VectorXd time;             ///< [s], strictly increasing
  Eigen::MatrixXd data;             ///< rows = time samples, cols = labels
  bool in_degrees = false;          ///< header inDegrees=yes
  int first_data_line = 0;          ///< line number of the first data row

  int find(const std::string& label) const;  ///< −1 if absent
  /// Column index or InputError "file: column 'x' missing (did you mean ...)".
  int require(const std::string& label) const;
  Eigen::VectorXd column(const std::string& label) const { return data.col(require(label)); }
};

/// Reads a .mot/.sto. Checks: a header ended by "endheader", a label row
/// starting with "time", inDegrees yes or no, the same number of values in every row,
/// numbers only, finite time strictly increasing, no inf (a NaN cell is a missing value:
/// check_no_missing where one is needed). Errors name file:line:column.
Table read_storage(const std::string& path);
Table read_storage_string(const std::string& content, const std::string& file);

/// Throws InputError "file:line:column: column 'x' is NaN at time t, expected a number
/// (<purpose>)" for the first NaN of `columns` (data column indices) in rows with time in [t0, t1].
void check_no_missing(const Table& table, const std::vector<int>& columns, double t0, double t1,
                      const std::string& purpose);

/// Fills t.time and t.data from rows of [time, values...] (all the same width).
void fill_from_rows(Table& t, const std::vector<std::vector<double>>& rows);

/// Writes an OpenSim .mot/.sto atomically.
void write_storage(const std::string& path, const Table& table);

/// Writes `content` to `path` through a temporary file and a rename, so a
/// crash never leaves a half-written file.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace sprintsim::trial
