#include "sprintsim/analysis/run_folder.hpp"

#include "sprintsim/analysis/verdict.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/core/interpolate.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/trial/storage.hpp"

namespace sprintsim::analysis {

namespace {

constexpr double kDeg = 180.0 / M_PI;
using json = nlohmann::ordered_json;

/// JSON has no NaN or infinity: undefined values are null.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

trial::Table table(const std::string& name, const std::vector<std::string>& labels, const Eigen::VectorXd& t,
                   const Eigen::MatrixXd& data, bool degrees) {
  trial::Table T;
  T.name = name;
  T.labels = labels;
  T.time = t;
  T.data = data;
  T.in_degrees = degrees;
  return T;
}

std::vector<std::string> grf_labels(const std::string& foot) {
  std::vector<std::string> l;
  for (const char* k : {"vx", "vy", "vz", "px", "py", "pz"}) l.push_back("ground_force_" + foot + "_" + k);
  for (const char* k : {"x", "y", "z"}) l.push_back("ground_torque_" + foot + "_" + k);
  return l;
}

/// Force, centre of pressure from force and moment about c0, free moment (OpenSim's columns).
Eigen::MatrixXd grf_columns(const Eigen::MatrixXd& F, const Eigen::MatrixXd& M, const Eigen::Vector3d& c0) {
  Eigen::MatrixXd G(F.rows(), 9);
  for (Eigen::Index i = 0; i < F.rows(); ++i) {
    const Eigen::Vector3d Fi = F.row(i).transpose(), Mi = M.row(i).transpose();
    Eigen::Vector3d p = c0, T = Eigen::Vector3d::Zero();
    if (Fi.y() > 20) {
      p.x() += Mi.z() / Fi.y();
      p.z() -= Mi.x() / Fi.y();
      T.y() = Mi.y() - ((p - c0).cross(Fi)).y();
    }
    G.row(i) << Fi.transpose(), p.transpose(), T.transpose();
  }
  return G;
}

Eigen::MatrixXd to_degrees(Eigen::MatrixXd q, const model::ModelSpec& spec) {
  for (size_t c = 0; c < spec.coordinates.size(); ++c)
    if (spec.coordinates[c].motion != model::MotionType::Translational) q.col(static_cast<Eigen::Index>(c)) *= kDeg;
  return q;
}

/// The simulated and tracked series of one trial, and the processed data at their own rate.
void write_trial_series(const std::string& base, const RunInputs& in, const problem::TrialSolution& s, size_t t,
                        const std::string& mark) {
  const auto& spec = in.model->spec();
  const auto names = spec.coordinate_names();
  const auto& P = *in.problem;
  const RunTrial& rt = in.trials[t];
  trial::write_storage(base + "_kinematics.mot", table("Coordinates (simulated)" + mark, names, s.time, to_degrees(s.q, spec), true));
  trial::write_storage(base + "_kinematics_experimental.mot",
                       table("Coordinates (experimental, tracked)", names, s.time, to_degrees(s.q_exp, spec), true));
  const auto gl = grf_labels(rt.foot);
  const Eigen::Vector3d c0 = P.trials()[t].moment_point;
  trial::write_storage(base + "_grf.mot", table("GRF (simulated)" + mark, gl, s.time, grf_columns(s.grf_force, s.grf_moment, c0), false));
  trial::write_storage(base + "_grf_experimental.mot",
                       table("GRF (experimental, tracked)", gl, s.time, grf_columns(s.grf_force_exp, s.grf_moment_exp, c0), false));
  std::vector<std::string> ml;
  for (const auto& c : spec.coordinates) ml.push_back(c.name + (c.motion == model::MotionType::Translational ? "_force" : "_moment"));
  trial::write_storage(base + "_moments.sto", table("Joint moments (simulated)" + mark, ml, s.time, s.joint_moments, false));
  trial::write_storage(base + "_moments_experimental.sto",
                       table("Joint moments (inverse dynamics of the data)", ml, s.time, s.joint_moments_exp, false));
  if (in.muscles) {
    trial::write_storage(base + "_activations.sto", table("Activations" + mark, in.muscles->names, s.time, s.activation, false));
    trial::write_storage(base + "_tendon_forces.sto",
                         table("Normalised tendon forces" + mark, in.muscles->names, s.time, s.tendon_force, false));
  }
  std::vector<std::string> al;
  for (const auto& c : P.reserve_coordinates()) al.push_back(c + "_reserve");
  for (const auto& c : P.torque_coordinates()) al.push_back(c + "_actuator");
  Eigen::MatrixXd A(s.time.size(), static_cast<Eigen::Index>(al.size()));
  A << s.reserves, s.torques;
  trial::write_storage(base + "_actuators.sto", table("Reserve and upper-limb actuators [N m; N on translations]" + mark, al, s.time, A, false));
  // The processed data at their own (motion-capture) sampling rate over the window.
  const preprocess::Trial& T = *rt.data;
  trial::write_storage(base + "_kinematics_measured.mot", table("Coordinates (processed data)", names, T.time, to_degrees(T.q, spec), true));
  trial::write_storage(base + "_moments_measured.sto", T.joint_moments);
  for (const auto& g : T.grf) {
    if (g.foot != rt.foot) continue;
    Eigen::MatrixXd G(T.time.size(), 9);
    G << g.force, g.cop, g.moment;
    trial::write_storage(base + "_grf_measured.mot", table("GRF (processed data)", gl, T.time, G, false));
  }
  if (T.emg.data.cols() > 0) trial::write_storage(base + "_emg_measured.sto", T.emg);
}

std::string rmsd_csv(const TrialRmsd& R) {
  std::ostringstream csv;
  csv << "variable,rmsd\n" << std::setprecision(8);
  auto row = [&](const std::string& k, double v) {
    csv << k << ",";
    if (std::isfinite(v)) csv << v;
    else csv << "null";
    csv << "\n";
  };
  for (const auto& [k, v] : R.entries) row(k, v);
  for (const auto& [k, v] : R.categories) row("category." + k, v);
  return csv.str();
}

std::string table_line(const TrialRmsd& R, double BW) {
  std::ostringstream l;
  l << "trial " << R.name << ": pelvis angles " << std::fixed << std::setprecision(2) << R.category("pelvis_angles_deg")
    << " deg, pelvis translations " << R.category("pelvis_translations_cm") << " cm, lower-limb angles "
    << R.category("lower_limb_angles_deg") << " deg, GRF " << std::setprecision(3) << R.category("grf_bw") << " BW ("
    << std::setprecision(1) << R.category("grf_percent") << " %; vertical " << R.vertical_grf_percent
    << " %), lower-limb moments " << std::setprecision(1) << R.category("lower_limb_moments_nm")
    << " N m, largest pelvis residual " << std::setprecision(4) << R.max_pelvis_residual_force / BW << " BW\n";
  return l.str();
}

/// Every parameter of every effect at its value, as `validate` reads it back.
std::string parameters_toml(const problem::TrackingProblem& P, const Eigen::VectorXd& x, bool converged) {
  std::ostringstream params;
  params << "# sprintsim calibrated parameters" << (converged ? "" : " (NOT CONVERGED)") << "\n";
  std::vector<const effects::Effect*> all = {&P.contact_with(x)};
  for (const auto& e : P.effects_with(x)) all.push_back(e.get());
  for (const auto* e : all) {
    params << "\n[" << e->name() << "]\n";
    for (const auto& p : e->parameters()) params << p.name << " = " << std::setprecision(17) << p.value << "  # " << p.unit << "\n";
  }
  return params.str();
}

}  // namespace

std::vector<EmgComparison> compare_emg(const problem::TrialSolution& s, const trial::Table& E,
                                       const std::map<std::string, std::vector<std::string>>& map,
                                       const std::vector<std::string>& muscle_names) {
  std::vector<EmgComparison> out;
  for (size_t c = 0; c < E.labels.size(); ++c) {
    const std::string& ch = E.labels[c];
    std::vector<std::string> mtus;
    if (auto it = map.find(ch); it != map.end()) mtus = it->second;
    else if (std::find(muscle_names.begin(), muscle_names.end(), ch) != muscle_names.end()) mtus.push_back(ch);
    if (mtus.empty()) continue;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(s.time.size());
    for (const auto& m : mtus) a += s.activation.col(std::find(muscle_names.begin(), muscle_names.end(), m) - muscle_names.begin());
    a /= static_cast<double>(mtus.size());
    const Eigen::VectorXd e = E.data.col(static_cast<Eigen::Index>(c));
    const Eigen::VectorXd da = a.array() - a.mean(), de = e.array() - e.mean();
    const double den = da.norm() * de.norm();
    EmgComparison cmp;
    cmp.channel = ch;
    cmp.correlation = den > 0 ? da.dot(de) / den : std::numeric_limits<double>::quiet_NaN();
    cmp.muscles = std::move(mtus);
    out.push_back(std::move(cmp));
  }
  return out;
}

RunResults write_run_folder(const std::string& out, const RunInputs& in, const Eigen::VectorXd& x,
                            const nlp::SolveResult& res, const std::vector<GroupViolation>& violations, double wall_seconds) {
  const auto& P = *in.problem;
  const auto& spec = in.model->spec();
  const auto groups = model::find_coordinate_groups(*in.model);
  const std::string mark = res.converged ? "" : " NOT CONVERGED";
  const double BW = P.body_weight();
  RunResults rr;
  json summary = json::object();
  summary["converged"] = res.converged;
  summary["status"] = res.status;
  summary["mode"] = in.mode;
  summary["iterations"] = res.iterations;
  json& st = summary["stages"] = json::array();
  for (const auto& s : in.stages) st.push_back({{"hessian", s.hessian}, {"status", s.status}, {"iterations", s.iterations}});
  summary["objective"] = number(res.objective);
  summary["variables"] = P.num_variables();
  summary["constraints"] = P.num_constraints();
  summary["body_weight_n"] = number(BW);
  json& cv = summary["constraint_violation"] = json::object();
  for (const auto& v : violations) {
    cv[v.group]["scaled"] = number(v.violation);
    cv[v.group]["at"] = v.at;
  }
  json& trials = summary["trials"] = json::object();
  double worst_force = 0, worst_moment = 0;
  std::map<std::string, std::vector<double>> categories;
  for (size_t t = 0; t < in.trials.size(); ++t) {
    const auto s = P.solution(x, static_cast<int>(t));
    const std::string base = out + "/" + s.name;
    write_trial_series(base, in, s, t, mark);
    // EMG envelopes on the solution's times, each mapped channel against its MTUs' activation.
    const auto& emg = in.trials[t].data->emg;
    std::vector<EmgComparison> emg_cmp;
    if (emg.data.cols() > 0 && emg.time.size() > 1) {
      Eigen::MatrixXd E(s.time.size(), emg.data.cols());
      for (Eigen::Index c = 0; c < emg.data.cols(); ++c) E.col(c) = interpolate_linear(emg.time, emg.data.col(c), s.time);
      const auto env = table("EMG envelopes (normalised to their maxima)", emg.labels, s.time, E, false);
      trial::write_storage(base + "_emg.sto", env);
      if (in.muscles) emg_cmp = compare_emg(s, env, in.trials[t].emg_muscles, in.muscles->names);
    }
    TrialRmsd R = calc_trial_rmsd(s, spec, groups, BW);
    text::write_file_atomic(base + "_rmsd.csv", rmsd_csv(R));
    worst_force = std::max(worst_force, R.max_pelvis_residual_force);
    worst_moment = std::max(worst_moment, R.max_pelvis_residual_moment);
    const Eigen::Index N = s.time.size() - 1;
    json tj = json::object();
    tj["window_s"].push_back(number(s.time[0]));
    tj["window_s"].push_back(number(s.time[N]));
    tj["touchdown_s"] = number(P.trials()[t].touchdown);
    tj["takeoff_s"] = number(P.trials()[t].takeoff);
    tj["max_pelvis_residual_force_n"] = number(R.max_pelvis_residual_force);
    tj["max_pelvis_residual_moment_nm"] = number(R.max_pelvis_residual_moment);
    json& rm = tj["rmsd"] = json::object();
    for (const auto& [k, v] : R.entries) rm[k] = number(v);
    json& cat = tj["categories"] = json::object();
    for (const auto& [k, v] : R.categories) {
      cat[k] = number(v);
      categories[k].push_back(v);
    }
    if (emg.data.cols() > 0 && emg.time.size() > 1) {
      json& ej = tj["emg"] = json::object();
      for (const auto& e : emg_cmp) {
        ej[e.channel]["muscles"] = e.muscles;
        ej[e.channel]["correlation"] = number(e.correlation);
      }
    }
    // The verdict (analysis/verdict.hpp): converged is not yet right.
    const auto& dt = in.trials[t].data->time;
    const double data_dt = dt.size() > 1 ? (dt[dt.size() - 1] - dt[0]) / static_cast<double>(dt.size() - 1) : 0.0;
    const TrialVerdict verdict = judge_trial(P, x, static_cast<int>(t), s, R, data_dt,
                                             in.muscles ? in.muscles->names : std::vector<std::string>{});
    json& vj = tj["verdict"] = json::object();
    vj["tracks_data"] = verdict.passed();
    vj["text"] = verdict.text();
    json& checks = vj["checks"] = json::array();
    for (const auto& c : verdict.checks)
      checks.push_back({{"name", c.name}, {"value", number(c.value)}, {"limit", number(c.limit)}, {"passed", c.passed},
                        {"detail", c.detail}});
    if (!verdict.passed()) {
      rr.tracks_data = false;
      rr.failing.push_back(s.name + ": " + verdict.text());
    }
    trials[s.name] = tj;
    rr.table += table_line(R, BW);
    rr.table += "trial " + s.name + " verdict: " + verdict.text() + "\n";
    rr.rmsd.push_back(std::move(R));
    rr.emg.push_back(std::move(emg_cmp));
  }
  rr.max_pelvis_residual_bw = std::max(worst_force / BW, worst_moment / (BW * in.height));
  summary["max_pelvis_residual_bw"] = number(rr.max_pelvis_residual_bw);
  summary["max_pelvis_residual_force_bw"] = number(worst_force / BW);
  summary["max_pelvis_residual_moment_bw_height"] = number(worst_moment / (BW * in.height));
  // The RMSD table keyed by variable name: the first trial's entries, plus category means over trials.
  json& rm = summary["rmsd"] = json::object();
  for (const auto& [k, v] : rr.rmsd.front().entries) rm[k] = number(v);
  for (const auto& [k, v] : categories) {
    double sum = 0;
    for (const double c : v) sum += c;
    rm[k] = number(sum / static_cast<double>(v.size()));
  }
  json& pj = summary["parameters"] = json::object();
  const auto pn = P.parameter_names();
  const Eigen::VectorXd pv = P.parameter_values(x);
  for (size_t k = 0; k < pn.size(); ++k) pj[pn[k]] = number(pv[static_cast<Eigen::Index>(k)]);
  text::write_file_atomic(out + "/parameters.toml", parameters_toml(P, x, res.converged));
  contact::write_foot_layout(out + "/contact_layout.xml", P.contact_with(x).layout());
  summary["tracks_data"] = rr.tracks_data;
  summary["verdict"] = rr.tracks_data ? "tracks the data" : "does not track the data";
  summary["solve_seconds"] = number(res.elapsed_s);
  summary["wall_seconds"] = number(wall_seconds);
  text::write_file_atomic(out + "/summary.json", summary.dump(2) + "\n");
  return rr;
}

}  // namespace sprintsim::analysis
