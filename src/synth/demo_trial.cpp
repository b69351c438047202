#include "sprintsim/synth/demo_trial.hpp"

#include <cmath>

#include "sprintsim/core/error.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

namespace sprintsim::synth {

DemoTrialFiles make_demo_trial(const model::Multibody& model, const std::string& folder) {
  const auto& spec = model.spec();
  const double rate = 200.0, duration = 0.6;
  const int n = static_cast<int>(duration * rate) + 1;
  trial::Table truth;
  truth.name = "demo truth";
  truth.in_degrees = true;
  truth.labels = spec.coordinate_names();
  truth.time.resize(n);
  truth.data.resize(n, model.nq());
  trial::MarkerData md;
  md.rate = rate;
  md.units = "mm";
  for (const auto& m : spec.markers) md.names.push_back(m.name);
  const double speed = 6.0;  // forward running speed [m/s]
  // The known motion, as a function of time.
  auto pose = [&](double t) {
    Eigen::VectorXd q = model.default_q();
    for (int c = 0; c < model.nq(); ++c) {
      const auto& co = spec.coordinates[c];
      const std::string& nm = co.name;
      const double phase = 2.0 * M_PI * t / duration;
      if (nm == "pelvis_tx") q[c] = speed * t;
      else if (nm == "pelvis_ty") q[c] = 0.95 + 0.03 * std::sin(2.0 * phase);
      else if (co.motion == model::MotionType::Translational) q[c] = 0.0;
      else {
        const double side = nm.size() > 2 && nm.substr(nm.size() - 2) == "_l" ? M_PI : 0.0;
        const double amp = nm.find("knee") != std::string::npos ? 0.6 : 0.35;
        const double off = nm.find("knee") != std::string::npos ? -0.7 : 0.0;
        q[c] = off + amp * std::sin(phase + side + 0.1 * c);
        if (co.clamped) q[c] = std::min(std::max(q[c], co.range_min + 1e-3), co.range_max - 1e-3);
      }
    }
    return q;
  };
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    truth.time[i] = t;
    const Eigen::VectorXd q = pose(t);
    for (int c = 0; c < model.nq(); ++c)
      truth.data(i, c) = spec.coordinates[c].motion == model::MotionType::Translational ? q[c] : q[c] * 180.0 / M_PI;
    md.frames.push_back(model.calc_marker_positions(q));
  }
  md.time = truth.time;
  // A smooth vertical force bump under the right foot body during 0.1–0.3 s.
  const int foot = [&] {
    for (const char* b : {"calcn_r", "foot_r", "shank_r", "tibia_r"}) {
      const int i = spec.find_body(b);
      if (i >= 0) return i;
    }
    return static_cast<int>(spec.bodies.size()) - 1;
  }();
  trial::Table grf;
  grf.name = "demo GRF";
  grf.labels = {"ground_force_r_vx", "ground_force_r_vy", "ground_force_r_vz", "ground_force_r_px",
                "ground_force_r_py", "ground_force_r_pz", "ground_torque_r_x", "ground_torque_r_y",
                "ground_torque_r_z"};
  const int ng = static_cast<int>(duration * 1000.0) + 1;
  grf.time.resize(ng);
  grf.data.setZero(ng, 9);
  const double mg = spec.total_mass() * std::abs(spec.gravity[1]);
  for (int i = 0; i < ng; ++i) {
    const double t = i / 1000.0;
    grf.time[i] = t;
    if (t > 0.1 && t < 0.3) {
      const double s = std::sin(M_PI * (t - 0.1) / 0.2);
      grf.data(i, 1) = 2.5 * mg * s * s;
      grf.data(i, 0) = 0.2 * mg * std::sin(2.0 * M_PI * (t - 0.1) / 0.2);
      // Centre of pressure on the floor under the foot (10 cm ahead of its origin).
      const Eigen::Vector3d under = model.calc_station_position(pose(t), foot, Eigen::Vector3d(0.1, 0.0, 0.0));
      grf.data(i, 3) = under.x();
      grf.data(i, 5) = under.z();
    }
  }
  DemoTrialFiles f;
  f.markers = folder + "/demo_markers.trc";
  f.grf_mot = folder + "/demo_grf.mot";
  f.grf_xml = folder + "/demo_grf.xml";
  f.truth_mot = folder + "/demo_truth.mot";
  trial::write_trc(f.markers, md);
  trial::write_storage(f.grf_mot, grf);
  trial::write_storage(f.truth_mot, truth);
  trial::write_file_atomic(
      f.grf_xml,
      "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">\n  <ExternalLoads>\n"
      "    <objects>\n      <ExternalForce name=\"RightGRF\">\n        <applied_to_body>" +
          spec.bodies[foot].name +
          "</applied_to_body>\n        <force_expressed_in_body>ground</force_expressed_in_body>\n"
          "        <point_expressed_in_body>ground</point_expressed_in_body>\n"
          "        <force_identifier>ground_force_r_v</force_identifier>\n"
          "        <point_identifier>ground_force_r_p</point_identifier>\n"
          "        <torque_identifier>ground_torque_r_</torque_identifier>\n      </ExternalForce>\n"
          "    </objects>\n    <datafile>demo_grf.mot</datafile>\n  </ExternalLoads>\n</OpenSimDocument>\n");
  return f;
}

}  // namespace sprintsim::synth
