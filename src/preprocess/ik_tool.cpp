#include "sprintsim/preprocess/ik_tool.hpp"

#include <tinyxml2.h>

#include <cmath>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/inverse_kinematics.hpp"

namespace sprintsim::preprocess {

std::map<std::string, double> read_marker_weights(const std::string& path, bool* exclusive) {
  std::map<std::string, double> w;
  if (exclusive) *exclusive = false;
  if (path.size() > 4 && path.substr(path.size() - 4) == ".xml") {
    tinyxml2::XMLDocument doc;
    const std::string content = text::read_file(path, "marker weights file");
    if (doc.Parse(content.c_str(), content.size()) != tinyxml2::XML_SUCCESS)
      throw InputError(where(path, doc.ErrorLineNum()) + ": cannot read marker weights (" + doc.ErrorName() + ")");
    std::vector<const tinyxml2::XMLElement*> stack{doc.RootElement()};
    while (!stack.empty()) {
      const auto* e = stack.back();
      stack.pop_back();
      if (!e) continue;
      if (std::string(e->Name()) == "IKMarkerTask") {
        const char* n = e->Attribute("name");
        const auto* ap = e->FirstChildElement("apply");
        const auto* we = e->FirstChildElement("weight");
        const bool apply = !ap || !ap->GetText() || text::lower(text::trim(ap->GetText())) != "false";
        const double wt = we && we->GetText() ? text::parse_finite(we->GetText(), where(path, we->GetLineNum()), "weight") : 1.0;
        if (wt < 0) throw InputError(where(path, we->GetLineNum()) + ": weight " + text::format_number(wt) + ", expected >= 0");
        if (n && apply) w[n] = wt;
        if (exclusive) *exclusive = true;
      }
      for (const auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) stack.push_back(c);
    }
    return w;
  }
  std::istringstream in(text::read_file(path, "marker weights file"));
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    const auto tok = text::split_ws(line);
    if (tok.empty()) continue;
    if (tok.size() != 2)
      throw InputError(where(path, ln) + ": found " + std::to_string(tok.size()) + " fields, expected 'MARKER WEIGHT'");
    const double v = text::parse_finite(tok[1], where(path, ln), "weight of marker " + text::quote_token(tok[0]));
    if (v < 0)
      throw InputError(where(path, ln) + ": weight " + text::quote_token(tok[1]) + " of marker " +
                       text::quote_token(tok[0]) + ", expected >= 0");
    if (w.count(tok[0]))
      throw InputError(where(path, ln) + ": marker " + text::quote_token(tok[0]) + " is given a weight twice, expected once");
    w[tok[0]] = v;
  }
  return w;
}

IkToolResult run_inverse_kinematics(const model::Multibody& model, const trial::MarkerData& data,
                                    const IkToolOptions& o) {
  const auto& spec = model.spec();
  IkToolResult res;
  // Marker set: model markers present in the .trc.
  std::vector<int> model_idx, data_idx;
  std::vector<double> weights;
  for (const auto& [name, wt] : o.weights) {
    if (spec.find_marker(name) < 0)
      throw InputError("marker weights name marker '" + name + "', which model " + spec.file + " does not have");
    if (data.find(name) < 0)
      throw InputError(data.file + ": marker '" + name + "' missing; the IK needs it (it has a weight), expected it among the " +
                       std::to_string(data.names.size()) + " markers of the .trc");
  }
  for (size_t m = 0; m < spec.markers.size(); ++m) {
    const auto& name = spec.markers[m].name;
    const int d = data.find(name);
    auto it = o.weights.find(name);
    if (o.weights_exclusive && it == o.weights.end()) continue;
    if (d < 0) continue;
    const double w = it == o.weights.end() ? 1.0 : it->second;
    if (w <= 0) continue;
    model_idx.push_back(static_cast<int>(m));
    data_idx.push_back(d);
    weights.push_back(w);
    res.markers_used.push_back(name);
  }
  if (model_idx.size() < 3)
    throw InputError(data.file + ": only " + std::to_string(model_idx.size()) +
                     " of its markers are in model " + spec.file + ", expected at least 3 shared marker names");
  std::vector<bool> locked(model.nq(), false);
  Eigen::VectorXd q = model.default_q();
  for (int c = 0; c < model.nq(); ++c) locked[c] = spec.coordinates[c].locked;
  for (const auto& [name, value] : o.locks) {
    const int c = spec.find_coordinate(name);
    if (c < 0) throw InputError("--lock names coordinate '" + name + "', which model " + spec.file + " does not have");
    locked[c] = true;
    q[c] = value;
  }
  model::InverseKinematicsSolver solver(model, model_idx, weights, locked);
  res.motion.name = "Coordinates";
  res.motion.in_degrees = true;
  res.motion.labels = spec.coordinate_names();
  res.marker_errors.name = "Model Marker Errors from IK";
  res.marker_errors.labels = {"total_squared_error", "marker_error_RMS", "marker_error_max"};
  std::vector<double> times;
  std::vector<Eigen::VectorXd> qs;
  std::vector<Eigen::Vector3d> errs;
  bool first = true;
  int in_range = 0;
  for (size_t f = 0; f < data.frames.size(); ++f) {
    const double t = data.time[static_cast<Eigen::Index>(f)];
    if (t >= o.start_time - 1e-9 && t <= o.end_time + 1e-9) ++in_range;
  }
  if (in_range == 0) throw InputError(data.file + ": no frames inside the requested time range");
  if (o.progress)
    *o.progress << "ik: " << in_range << " frames, " << model_idx.size() << " markers, " << model.nq() << " coordinates\n";
  for (size_t f = 0; f < data.frames.size(); ++f) {
    const double t = data.time[static_cast<Eigen::Index>(f)];
    if (t < o.start_time - 1e-9 || t > o.end_time + 1e-9) continue;
    Eigen::Matrix3Xd targets(3, model_idx.size());
    for (size_t i = 0; i < model_idx.size(); ++i) targets.col(i) = data.frames[f].col(data_idx[i]);
    if (first) {
      // Start the pelvis translation at the offset between marker centroids.
      const Eigen::Matrix3Xd all = model.calc_marker_positions(q);
      Eigen::Vector3d shift = Eigen::Vector3d::Zero();
      int n = 0;
      for (size_t i = 0; i < model_idx.size(); ++i)
        if (targets.col(i).allFinite()) {
          shift += targets.col(i) - all.col(model_idx[i]);
          ++n;
        }
      if (n) shift /= n;
      const auto& root = spec.joints.front();
      for (int k = 3; k < 6; ++k) {
        const int c = root.axes[k].coordinate;
        if (c >= 0 && !locked[c]) q[c] += (root.X_PF.R * root.axes[k].axis).dot(shift);
      }
    }
    auto r = solver.solve(targets, q);
    if (first) r = solver.solve(targets, r.q);  // a second pass from the refined start
    first = false;
    if (!r.converged) ++res.frames_not_converged;
    q = r.q;
    times.push_back(t);
    qs.push_back(q);
    errs.emplace_back(r.total_squared_error, r.rms_error, r.max_error);
  }
  if (times.empty()) throw InputError(data.file + ": no frames inside the requested time range");
  const Eigen::Index n = static_cast<Eigen::Index>(times.size());
  res.motion.time = Eigen::Map<Eigen::VectorXd>(times.data(), n);
  res.marker_errors.time = res.motion.time;
  res.motion.data.resize(n, model.nq());
  res.marker_errors.data.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int c = 0; c < model.nq(); ++c) {
      const bool rot = spec.coordinates[c].motion != model::MotionType::Translational;
      res.motion.data(i, c) = rot ? qs[i][c] * 180.0 / M_PI : qs[i][c];
    }
    res.marker_errors.data.row(i) = errs[i].transpose();
  }
  return res;
}

}  // namespace sprintsim::preprocess
