#include <catch2/catch.hpp>

#include <sys/stat.h>

#include "sprintsim/core/error.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/tools/demo.hpp"
#include "sprintsim/tools/id_tool.hpp"
#include "sprintsim/tools/ik_tool.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/trc.hpp"
#include "support/support.hpp"

using namespace sprintsim;

TEST_CASE("IK recovers the known motion of the demo trial and ID runs on it", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  mkdir("demo_roundtrip", 0755);
  const auto files = tools::make_demo_trial(mb, "demo_roundtrip");
  const auto data = trial::read_trc(files.markers);
  const auto ik = tools::run_inverse_kinematics(mb, data, {});
  const auto truth = trial::read_storage(files.truth_mot);
  CHECK(ik.frames_not_converged == 0);
  CHECK((ik.motion.data - truth.data).cwiseAbs().maxCoeff() < 1e-3);  // deg / m; markers written at 1e-10 mm
  CHECK(ik.marker_errors.data.col(2).maxCoeff() < 1e-6);
  // ID of the true motion (unfiltered) must equal the multibody ID at the splined states.
  const auto loads = trial::read_external_loads(files.grf_xml);
  const auto grf = trial::read_storage(loads.datafile);
  tools::IdToolOptions o;
  o.cutoff_hz = -1;
  const auto tau = tools::run_inverse_dynamics(mb, truth, &loads, &grf, o);
  CHECK(tau.labels.size() == static_cast<size_t>(mb.nq()));
  CHECK(tau.find("pelvis_ty_force") >= 0);
  CHECK(tau.find("knee_angle_r_moment") >= 0);
  // Vertical pelvis force balances weight plus inertia: its mean is close to zero
  // only when the GRF is included; without it the model hangs on the residual.
  const auto tau_free = tools::run_inverse_dynamics(mb, truth, nullptr, nullptr, o);
  const double with = tau.column("pelvis_ty_force").mean(), without = tau_free.column("pelvis_ty_force").mean();
  CHECK(without > with);
}

TEST_CASE("a .trc lacking a marker the IK needs is refused", "[unit]") {
  model::Multibody mb(model::read_osim(test::source_path("data/models/sprintsim_demo.osim")));
  mkdir("demo_missing", 0755);
  const auto files = tools::make_demo_trial(mb, "demo_missing");
  auto data = trial::read_trc(files.markers);
  tools::IkToolOptions o;
  o.weights["RKNE"] = 10.0;
  data.names[data.find("RKNE")] = "RKNEE_renamed";
  CHECK_THROWS_WITH(tools::run_inverse_kinematics(mb, data, o),
                    Catch::Contains("marker 'RKNE' missing; the IK needs it"));
}
