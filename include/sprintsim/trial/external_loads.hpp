#pragma once
/// OpenSim ExternalLoads (.xml): which data columns act on which body, and in
/// which frame. sprintsim applies forces and points expressed in ground (the
/// form GRF data take); other frames are refused with a clear error.
#include <string>
#include <vector>


namespace sprintsim::trial {

struct ExternalForceSpec {
  std::string name;
  std::string body;              ///< applied_to_body
  std::string force_identifier;  ///< column prefix, + "x", "y", "z"
  std::string point_identifier;
  std::string torque_identifier; ///< may be empty
  int line = 0;
};

struct ExternalLoadsSpec {
  std::string file;
  std::string datafile;          ///< resolved relative to the .xml's folder
  double load_kinematics_cutoff = -1;
  std::vector<ExternalForceSpec> forces;
};

ExternalLoadsSpec read_external_loads(const std::string& path);

}  // namespace sprintsim::trial
