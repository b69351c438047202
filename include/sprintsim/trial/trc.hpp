#pragma once
/// OpenSim .trc marker files: header, marker names, X/Y/Z triplets; positions
/// converted to metres. Missing samples (empty fields) are NaN.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace sprintsim::trial {

struct MarkerData {
  std::string file;
  double rate = 0;                    ///< [Hz]
  std::string units;                  ///< as in the file ("mm", "m")
  std::vector<std::string> names;
  Eigen::VectorXd time;               ///< [s]
  std::vector<Eigen::Matrix3Xd> frames;  ///< per time: 3 × markers [m]

  int find(const std::string& name) const;
};

MarkerData read_trc(const std::string& path);
MarkerData read_trc_string(const std::string& content, const std::string& file);
void write_trc(const std::string& path, const MarkerData& data);

}  // namespace sprintsim::trial
