// IK and ID on the real sprint against OpenSim's own outputs.
#include <catch2/catch.hpp>

#include <cmath>

#include "sprintsim/model/multibody.hpp"
#include "sprintsim/preprocess/id_tool.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"
#include "support/support.hpp"

using namespace sprintsim;

TEST_CASE("IK of the sprint matches OpenSim's IK", "[ik_id]") {
  const std::string d = test::data_path("dorn2012_sprint/");
  model::Multibody mb(model::read_osim(d + "model/JA1_SCALED_Osim40.osim"));
  preprocess::IkToolOptions o;
  o.locks = test::reference_ik_locks();
  o.start_time = 0.36;
  o.end_time = 0.82;
  const auto res = preprocess::run_inverse_kinematics(mb, trial::read_trc(d + "sprint/sprint.trc"), o);
  const auto ref = trial::read_storage(d + "sprint/sprint_ik.mot");
  REQUIRE(res.motion.time.size() == ref.time.size());
  for (const auto& c : mb.spec().coordinates) {
    INFO(c.name);
    const Eigen::VectorXd diff = res.motion.column(c.name) - ref.column(c.name);
    const double rms = std::sqrt(diff.squaredNorm() / static_cast<double>(diff.size()));
    if (c.motion == model::MotionType::Translational) CHECK(rms < 0.005);
    else CHECK(rms < 1.0);
  }
  const auto err = trial::read_storage(d + "sprint/sprint_ik_marker_errors.sto");
  CHECK(std::abs(res.marker_errors.column("marker_error_RMS").mean() - err.column("marker_error_RMS").mean()) < 0.001);
}

TEST_CASE("ID of the sprint at 12 Hz matches OpenSim's ID within 2 % of each peak", "[ik_id]") {
  const std::string d = test::data_path("dorn2012_sprint/");
  model::Multibody mb(model::read_osim(d + "model/JA1_SCALED_Osim40.osim"));
  const auto loads = trial::read_external_loads(d + "sprint/sprint_grf.xml");
  const auto grf = trial::read_storage(loads.datafile);
  preprocess::IdToolOptions o;
  o.cutoff_hz = 12;
  const auto tau = preprocess::run_inverse_dynamics(mb, trial::read_storage(d + "sprint/sprint_ik.mot"), &loads, &grf, o);
  const auto ref = trial::read_storage(d + "sprint/sprint_id.sto");
  REQUIRE(tau.time.size() == ref.time.size());
  for (const auto& label : ref.labels) {
    INFO(label);
    const Eigen::VectorXd r = ref.column(label), diff = tau.column(label) - r;
    const double rms = std::sqrt(diff.squaredNorm() / static_cast<double>(diff.size()));
    const double peak = r.cwiseAbs().maxCoeff();
    if (peak > 1e-6) CHECK(rms < 0.02 * peak);
  }
}
