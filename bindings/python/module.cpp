// sprintsim._core: type conversions only; behaviour lives in the library.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "sprintsim/core/error.hpp"
#include "sprintsim/contact/drag.hpp"
#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/contact/smooth_contact.hpp"
#include "sprintsim/model/model.hpp"
#include "sprintsim/muscle/degroote2016.hpp"
#include "sprintsim/model/model_info.hpp"
#include "sprintsim/model/multibody.hpp"
#include "sprintsim/model/muscle_paths.hpp"
#include "sprintsim/preprocess/id_tool.hpp"
#include "sprintsim/preprocess/ik_tool.hpp"
#include "sprintsim/diagnosis/diagnosis.hpp"
#include "sprintsim/study/study.hpp"
#include "sprintsim/synth/synth.hpp"
#include "sprintsim/preprocess/trial_builder.hpp"
#include "sprintsim/trial/emg.hpp"
#include "sprintsim/trial/external_loads.hpp"
#include "sprintsim/trial/filter.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

namespace py = pybind11;
using namespace sprintsim;

namespace {
py::dict table_dict(const trial::Table& t) {
  py::dict d;
  d["name"] = t.name;
  d["labels"] = t.labels;
  d["time"] = t.time;
  d["data"] = t.data;
  d["in_degrees"] = t.in_degrees;
  return d;
}
}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "sprintsim C++ core";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::set_error(input_error, e.what());
    }
  });

  py::class_<model::ExternalLoad>(m, "ExternalLoad")
      .def(py::init<>())
      .def_readwrite("body", &model::ExternalLoad::body)
      .def_readwrite("point", &model::ExternalLoad::point_G)
      .def_readwrite("force", &model::ExternalLoad::force_G)
      .def_readwrite("moment", &model::ExternalLoad::moment_G);

  py::class_<model::Multibody>(m, "Model")
      .def(py::init([](const std::string& path) { return model::Multibody(model::read_osim(path)); }), py::arg("path"))
      .def_property_readonly("nq", &model::Multibody::nq)
      .def_property_readonly("coordinate_names", [](const model::Multibody& mb) { return mb.spec().coordinate_names(); })
      .def_property_readonly("body_names",
                             [](const model::Multibody& mb) {
                               std::vector<std::string> n;
                               for (const auto& b : mb.spec().bodies) n.push_back(b.name);
                               return n;
                             })
      .def_property_readonly("total_mass", [](const model::Multibody& mb) { return mb.spec().total_mass(); })
      .def_property_readonly("warnings", [](const model::Multibody& mb) { return mb.spec().warnings; })
      .def("summary_json", [](const model::Multibody& mb) { return model::model_summary_json(mb.spec()); })
      .def("body_index", [](const model::Multibody& mb, const std::string& n) {
        const int b = mb.spec().find_body(n);
        if (b < 0) throw InputError("no body named '" + n + "'");
        return b;
      })
      .def("default_q", &model::Multibody::default_q)
      .def_property_readonly("muscle_names",
                             [](const model::Multibody& mb) {
                               std::vector<std::string> n;
                               for (const auto& m : mb.spec().muscles) n.push_back(m.name);
                               return n;
                             })
      .def("muscle_parameters",
           [](const model::Multibody& mb) {
             py::dict out;
             for (const auto& m : mb.spec().muscles) {
               py::dict d;
               d["max_isometric_force"] = m.max_isometric_force;
               d["optimal_fiber_length"] = m.optimal_fiber_length;
               d["tendon_slack_length"] = m.tendon_slack_length;
               d["pennation_angle"] = m.pennation_angle;
               d["max_contraction_velocity"] = m.max_contraction_velocity;
               out[py::str(m.name)] = d;
             }
             return out;
           },
           "the model file's muscle parameters by name [N, m, rad, optimal fibre lengths/s]")
      .def("muscle_paths",
           [](const model::Multibody& mb, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
             const auto g = model::calc_muscle_paths(mb, q, v);
             py::dict d;
             d["length"] = g.length;
             d["speed"] = g.speed;
             d["moment_arms"] = g.moment_arms;
             return d;
           },
           py::arg("q"), py::arg("v") = Eigen::VectorXd())
      .def("body_positions",
           [](const model::Multibody& mb, const Eigen::VectorXd& q) {
             const auto P = mb.calc_body_poses(q);
             Eigen::MatrixXd out(P.size(), 3);
             for (size_t i = 0; i < P.size(); ++i) out.row(i) = P[i].p.transpose();
             return out;
           })
      .def(
          "station_position",
          [](const model::Multibody& mb, const Eigen::VectorXd& q, const std::string& body, const Eigen::Vector3d& point) {
            const int b = mb.spec().find_body(body);
            if (b < 0) throw InputError("no body named '" + body + "'");
            return mb.calc_station_position(q, b, point);
          },
          py::arg("q"), py::arg("body"), py::arg("point"), "ground-frame position [m] of a point fixed in a body (its frame)")
      .def("marker_positions", [](const model::Multibody& mb, const Eigen::VectorXd& q) {
        return Eigen::MatrixXd(mb.calc_marker_positions(q).transpose());
      })
      .def("com", [](const model::Multibody& m, const Eigen::VectorXd& q) { return m.calc_com(q); })
      .def("mass_matrix", &model::Multibody::calc_mass_matrix)
      .def("station_jacobian", &model::Multibody::calc_station_jacobian)
      .def("inverse_dynamics", &model::Multibody::calc_inverse_dynamics, py::arg("q"), py::arg("v"), py::arg("a"),
           py::arg("loads") = std::vector<model::ExternalLoad>{})
      .def("inverse_dynamics_derivatives",
           [](const model::Multibody& mb, const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
              const std::vector<model::ExternalLoad>& loads) {
             const auto d = mb.calc_inverse_dynamics_derivatives(q, v, a, loads);
             py::dict out;
             out["tau"] = d.tau;
             out["dtau_dq"] = d.dtau_dq;
             out["dtau_dv"] = d.dtau_dv;
             out["dtau_da"] = d.dtau_da;
             out["dtau_dloads"] = d.dtau_dloads;
             return out;
           },
           py::arg("q"), py::arg("v"), py::arg("a"), py::arg("loads") = std::vector<model::ExternalLoad>{});

  m.def("filtfilt_butter",
        [](const Eigen::VectorXd& x, double fs, double fc, int order, const std::string& btype) {
          if (btype != "low" && btype != "high") throw InputError("btype '" + btype + "', expected 'low' or 'high'");
          const auto sos = btype == "low" ? trial::butterworth_lowpass(order, fc, fs) : trial::butterworth_highpass(order, fc, fs);
          return trial::filtfilt_scipy(sos, order, x);
        },
        py::arg("x"), py::arg("fs"), py::arg("fc"), py::arg("order") = 4, py::arg("btype") = "low",
        "Zero-lag Butterworth filter with scipy.signal.filtfilt's default padding (odd, 3*(order+1) samples).");
  m.def(
      "run_study",
      [](const std::string& study, const std::string& mode, const std::string& output, bool force,
         const std::string& parameters, const std::vector<std::string>& overrides) {
        const auto st = sprintsim::study::read_study(study, overrides);
        sprintsim::study::RunOptions ro;
        ro.output = output;
        ro.force = force;
        ro.parameters = parameters;
        const auto m = mode == "track" ? sprintsim::study::StudyMode::Track
                       : mode == "calibrate" ? sprintsim::study::StudyMode::Calibrate
                       : mode == "validate" ? sprintsim::study::StudyMode::Validate
                                            : throw sprintsim::InputError("run_study: mode '" + mode +
                                                                          "', expected track, calibrate or validate");
        const auto r = sprintsim::study::run_study(st, m, ro);
        py::dict d;
        d["converged"] = r.converged;
        d["status"] = r.status;
        d["output"] = r.output;
        d["iterations"] = r.iterations;
        d["wall_seconds"] = r.wall_seconds;
        d["objective"] = r.objective;
        d["max_pelvis_residual_bw"] = r.max_pelvis_residual_bw;
        d["summary"] = r.summary_table;
        return d;
      },
      py::arg("study"), py::arg("mode") = "track", py::arg("output") = "", py::arg("force") = false,
      py::arg("parameters") = "", py::arg("overrides") = std::vector<std::string>{});
  m.def(
      "diagnose",
      [](const std::string& study, const std::string& output, const std::string& baseline,
         const std::vector<std::string>& candidates, int confirm, int resolves, double null_threshold, bool force,
         const std::vector<std::string>& overrides, int mesh_check, double probe_wrench, bool ablation) {
        const auto st = sprintsim::study::read_study(study, overrides);
        sprintsim::diagnosis::DiagnoseOptions o;
        o.output = output;
        o.baseline = baseline;
        o.candidates = candidates;
        o.confirm = confirm;
        o.resolves = resolves;
        o.null_threshold = null_threshold;
        o.mesh_check = mesh_check;
        o.probe_wrench = probe_wrench;
        o.ablation = ablation;
        o.force = force;
        const auto r = sprintsim::diagnosis::diagnose(st, o);
        return r.verdict;
      },
      py::arg("study"), py::arg("output"), py::arg("baseline") = "", py::arg("candidates") = std::vector<std::string>{},
      py::arg("confirm") = 3, py::arg("resolves") = 2, py::arg("null_threshold") = 0.02, py::arg("force") = false,
      py::arg("overrides") = std::vector<std::string>{}, py::arg("mesh_check") = 2, py::arg("probe_wrench") = 0.5, py::arg("ablation") = true);
  m.def(
      "synth",
      [](const std::string& phase, const std::string& output, std::uint64_t seed, const std::string& model,
         const std::string& polynomials, int intervals, int tracking_intervals, bool force,
         const std::vector<std::string>& overrides) {
        sprintsim::synth::SynthOptions o;
        o.phase = phase;
        o.output = output;
        o.seed = seed;
        o.model = model;
        o.polynomials = polynomials;
        o.intervals = intervals;
        o.tracking_intervals = tracking_intervals;
        o.force = force;
        o.overrides = overrides;
        const auto r = sprintsim::synth::synth_trial(o);
        py::dict d;
        d["folder"] = r.folder;
        d["converged"] = r.converged;
        d["status"] = r.status;
        d["speed"] = r.speed;
        d["contacts"] = r.contacts;
        d["contact_time"] = r.contact_time;
        d["flight_time"] = r.flight_time;
        d["step_length"] = r.step_length;
        d["com_rate_touchdown"] = r.com_rate_touchdown;
        d["com_rate_takeoff"] = r.com_rate_takeoff;
        d["peak_vertical_bw"] = r.peak_vertical_bw;
        d["peak_braking_bw"] = r.peak_braking_bw;
        d["peak_propulsive_bw"] = r.peak_propulsive_bw;
        d["outside_published_ranges"] = r.in_range_failures;
        d["files"] = r.files;
        return d;
      },
      py::arg("phase"), py::arg("output"), py::arg("seed") = 1, py::arg("model") = "", py::arg("polynomials") = "",
      py::arg("intervals") = 30, py::arg("tracking_intervals") = 10, py::arg("force") = false,
      py::arg("overrides") = std::vector<std::string>{});
  m.def("trial_info", [](const std::string& loads, const std::string& kinematics, const std::string& foot) {
    return preprocess::trial_info(loads, kinematics, foot, true);
  }, py::arg("loads"), py::arg("kinematics") = "", py::arg("foot") = "r");
  m.def("read_emg_csv", [](const std::string& path) { return table_dict(trial::read_emg_csv(path)); });
  m.def("smooth_contact",
        [](const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& w, double stiffness,
           double dissipation, double radius) {
          contact::SmoothContactParameters P;
          P.radius = radius;
          const auto r = contact::calc_smooth_contact(p, v, w, stiffness, dissipation, P);
          py::dict d;
          d["force"] = r.force;
          d["point"] = r.point;
          d["indentation"] = r.indentation;
          d["jacobian"] = Eigen::MatrixXd(r.jacobian);
          return d;
        },
        py::arg("center"), py::arg("center_velocity"), py::arg("angular_velocity"), py::arg("stiffness") = 1e6,
        py::arg("dissipation") = 0.5, py::arg("radius") = 0.02,
        "Smooth sphere-half-space contact force on the sphere (floor y = 0), its point and Jacobian "
        "with respect to [center, center_velocity, angular_velocity, stiffness, dissipation].");
  m.def("drag_force",
        [](double speed, double height, double mass, double wind, double temperature, double pressure, double cd) {
          return contact::calc_drag(speed, wind, contact::frontal_area(height, mass), cd,
                                    contact::air_density(temperature, pressure)).force;
        },
        py::arg("speed"), py::arg("height"), py::arg("mass"), py::arg("wind") = 0.0, py::arg("temperature") = 20.0,
        py::arg("pressure") = 760.0, py::arg("drag_coefficient") = 0.9, "Samozino drag along the running direction [N].");
  m.def("write_default_foot_layout", [](const std::string& path, const std::string& side) {
    contact::write_foot_layout(path, contact::default_foot_layout(side));
  }, py::arg("path"), py::arg("side") = "r");
  m.def("muscle_curves", [](double fiber_length_norm, double fiber_velocity_norm, double tendon_length_norm) {
    py::dict d;
    d["active_force_length"] = muscle::calc_active_force_length(fiber_length_norm).f;
    d["passive_force_length"] = muscle::calc_passive_force_length(fiber_length_norm).f;
    d["force_velocity"] = muscle::calc_force_velocity(fiber_velocity_norm).f;
    d["tendon_force_length"] = muscle::calc_tendon_force_length(tendon_length_norm).f;
    return d;
  }, py::arg("fiber_length_norm") = 1.0, py::arg("fiber_velocity_norm") = 0.0, py::arg("tendon_length_norm") = 1.0,
  "De Groote et al. 2016 curves at the given normalised fibre length, velocity and tendon length.");
  m.def("read_storage", [](const std::string& path) { return table_dict(trial::read_storage(path)); });
  m.def("run_inverse_kinematics",
        [](const model::Multibody& mb, const std::string& trc, const std::map<std::string, double>& locks_deg) {
          preprocess::IkToolOptions o;
          for (const auto& [k, v] : locks_deg) o.locks[k] = v * M_PI / 180.0;
          const auto r = preprocess::run_inverse_kinematics(mb, trial::read_trc(trc), o);
          py::dict d = table_dict(r.motion);
          d["marker_error_rms"] = Eigen::VectorXd(r.marker_errors.data.col(1));
          return d;
        },
        py::arg("model"), py::arg("trc"), py::arg("locks_deg") = std::map<std::string, double>{});
  m.def("run_inverse_dynamics",
        [](const model::Multibody& mb, const std::string& kinematics, const std::string& loads_xml, double cutoff) {
          preprocess::IdToolOptions o;
          o.cutoff_hz = cutoff;
          const auto k = trial::read_storage(kinematics);
          trial::ExternalLoadsSpec L;
          trial::Table grf;
          if (!loads_xml.empty()) {
            L = trial::read_external_loads(loads_xml);
            grf = trial::read_storage(L.datafile);
          }
          const auto t = preprocess::run_inverse_dynamics(mb, k, loads_xml.empty() ? nullptr : &L,
                                                     loads_xml.empty() ? nullptr : &grf, o);
          return table_dict(t);
        },
        py::arg("model"), py::arg("kinematics"), py::arg("loads") = "", py::arg("cutoff") = -1.0);
}
