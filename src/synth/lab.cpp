// The truth measured as a lab measures a sprinter (docs/synthetic.md §3): kinematics at 250 Hz
// with the noise of an IK result, the truth contact model's GRF at 2000 Hz through a force plate
// (delay, noise, low-pass, threshold), EMG-like signals from the activations.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "sprintsim/contact/smooth_contact.hpp"
#include "sprintsim/core/error.hpp"
#include "sprintsim/core/interpolate.hpp"
#include "sprintsim/trial/filter.hpp"
#include "synth_internal.hpp"

namespace sprintsim::synth {

double hermite(const Eigen::VectorXd& t, const Eigen::VectorXd& y, const Eigen::VectorXd& dy, double x, double* d) {
  Eigen::Index i = 0;
  const Eigen::Index n = t.size();
  if (x <= t[0]) i = 0;
  else if (x >= t[n - 1]) i = n - 2;
  else i = std::upper_bound(t.data(), t.data() + n, x) - t.data() - 1;
  const double h = t[i + 1] - t[i], s = std::clamp((x - t[i]) / h, 0.0, 1.0);
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  if (d)
    *d = ((6 * s2 - 6 * s) * y[i] + (3 * s2 - 4 * s + 1) * h * dy[i] + (-6 * s2 + 6 * s) * y[i + 1] +
          (3 * s2 - 2 * s) * h * dy[i + 1]) / h;
  return h00 * y[i] + h10 * h * dy[i] + h01 * y[i + 1] + h11 * h * dy[i + 1];
}

TruthSolution read_truth_solution(const model::Multibody& mb, const std::string& run_folder) {
  TruthSolution s{mb, run_folder + "/solution.csv", analysis::read_solution_csv(run_folder + "/solution.csv")};
  const auto& q0s = truth_series(s, "q[" + mb.spec().coordinates[0].name + "]@truth");
  s.w0 = q0s.first[0], s.w1 = q0s.first[q0s.first.size() - 1];
  return s;
}

const std::pair<Eigen::VectorXd, Eigen::VectorXd>& truth_series(const TruthSolution& s, const std::string& key) {
  const auto it = s.series.series.find(key);
  if (it == s.series.series.end()) throw InputError(s.file + ": no series '" + key + "'");
  return it->second;
}

void truth_state_at(const TruthSolution& s, double t, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  const int nq = s.mb.nq();
  const auto& spec = s.mb.spec();
  q.resize(nq), v.resize(nq);
  for (int c = 0; c < nq; ++c) {
    const auto& Q = truth_series(s, "q[" + spec.coordinates[c].name + "]@truth");
    const auto& V = truth_series(s, "v[" + spec.coordinates[c].name + "]@truth");
    double d = 0;
    q[c] = hermite(Q.first, Q.second, V.second, t, &d);
    v[c] = interpolate_linear(V.first, V.second, t);
  }
}

LabRecord measure_kinematics(const TruthSolution& s, const SynthOptions& o, SynthRandom& random) {
  auto& rng = random.engine;
  auto& normal = random.normal;
  const auto& spec = s.mb.spec();
  const int nq = s.mb.nq();
  const int k0 = static_cast<int>(std::ceil(s.w0 * kMocapRate - 1e-9)), k1 = static_cast<int>(std::floor(s.w1 * kMocapRate + 1e-9));
  LabRecord r;
  r.time.resize(k1 - k0 + 1);
  r.data.resize(r.time.size(), nq), r.truth.resize(r.time.size(), nq);
  for (Eigen::Index k = 0; k < r.time.size(); ++k) {
    r.time[k] = (k0 + k) / kMocapRate;
    Eigen::VectorXd q, v;
    truth_state_at(s, r.time[k], q, v);
    r.truth.row(k) = q.transpose();
    for (int c = 0; c < nq; ++c) {
      const double sd = spec.coordinates[c].motion == model::MotionType::Rotational ? o.noise_angle_deg * kDeg
                                                                                    : o.noise_translation;
      q[c] += sd * normal(rng);
    }
    r.data.row(k) = q.transpose();
  }
  return r;
}

namespace {

/// The mesh points (the GRF controls' times, where the solve makes them equal to the contact
/// model's force) and the window's end.
Eigen::VectorXd contact_times(const TruthSolution& s, const contact::FootLayout& layout) {
  const auto it = s.series.series.find("grf[" + layout.spheres.front().name + "_x]@truth");
  if (it == s.series.series.end()) throw InputError(s.file + ": no GRF controls of sphere " + layout.spheres.front().name);
  Eigen::VectorXd tn = it->second.first;
  tn.conservativeResize(tn.size() + 1);
  tn[tn.size() - 1] = s.w1;
  return tn;
}

/// The truth contact model's force and moment about the origin (columns fx fy fz mx my mz) at tn.
Eigen::MatrixXd contact_force_moment(const TruthSolution& s, const contact::FootLayout& layout, const Eigen::VectorXd& tn) {
  const auto& spec = s.mb.spec();
  Eigen::MatrixXd FM(tn.size(), 6);
  for (Eigen::Index n = 0; n < tn.size(); ++n) {
    Eigen::VectorXd q, v;
    truth_state_at(s, tn[n], q, v);
    Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
    for (const auto& sp : layout.spheres) {
      const auto k = s.mb.calc_station_kinematics(q, v, spec.find_body(sp.body), sp.location);
      const auto c = contact::calc_smooth_contact_value(k.p, k.v, k.w, layout.stiffness.value,
                                                        layout.dissipation.value, layout.params);
      F += c.force;
      M += c.point.cross(c.force);
    }
    FM.row(n) << F.transpose(), M.transpose();
  }
  return FM;
}

/// The lab's processing: noise, low-pass, 20 N threshold (forces, COP and torque zeroed below).
Eigen::MatrixXd force_plate(const Eigen::MatrixXd& fg_true, const SynthOptions& o, SynthRandom& random) {
  auto& rng = random.engine;
  auto& normal = random.normal;
  Eigen::MatrixXd fg = fg_true;
  for (int c = 0; c < 3; ++c) {
    for (Eigen::Index i = 0; i < fg.rows(); ++i) fg(i, c) += o.noise_force * normal(rng);
    fg.col(c) = trial::lowpass_zero_lag(Eigen::VectorXd(fg.col(c)), kGrfRate, o.lab_grf_cutoff, 4);
  }
  for (Eigen::Index i = 0; i < fg.rows(); ++i)
    if (fg(i, 1) < 20.0) fg.row(i).setZero();
  return fg;
}

}  // namespace

LabRecord measure_grf(const TruthSolution& s, const contact::FootLayout& layout, const SynthOptions& o, SynthRandom& random) {
  // Force and moment about the origin at the mesh points interpolated to 2000 Hz (C¹ cubic,
  // central-difference slopes), then shifted by the GRF time offset.
  const Eigen::VectorXd tn = contact_times(s, layout);
  const Eigen::MatrixXd FM = contact_force_moment(s, layout, tn);
  Eigen::MatrixXd dFM = Eigen::MatrixXd::Zero(tn.size(), 6);
  for (Eigen::Index n = 0; n < tn.size(); ++n) {
    const Eigen::Index a0 = std::max<Eigen::Index>(n - 1, 0), a1 = std::min<Eigen::Index>(n + 1, tn.size() - 1);
    dFM.row(n) = (FM.row(a1) - FM.row(a0)) / (tn[a1] - tn[a0]);
  }
  const int g0 = static_cast<int>(std::ceil(s.w0 * kGrfRate - 1e-9)), g1 = static_cast<int>(std::floor(s.w1 * kGrfRate + 1e-9));
  LabRecord r;
  r.time.resize(g1 - g0 + 1);
  r.truth = Eigen::MatrixXd::Zero(r.time.size(), 9);
  for (Eigen::Index i = 0; i < r.time.size(); ++i) {
    r.time[i] = (g0 + i) / kGrfRate;
    const double tt = std::clamp(r.time[i] - o.grf_time_offset, s.w0, s.w1);
    Eigen::Vector3d F, M;
    for (int c = 0; c < 6; ++c) {
      const double val = hermite(tn, FM.col(c), dFM.col(c), tt, nullptr);
      (c < 3 ? F[c] : M[c - 3]) = val;
    }
    if (F.y() > 1.0) {  // centre of pressure on the floor and the free moment
      const double px = M.z() / F.y(), pz = -M.x() / F.y();
      const double ty = M.y() - (pz * F.x() - px * F.z());
      r.truth.row(i) << F.x(), F.y(), F.z(), px, 0, pz, 0, ty, 0;
    }
  }
  r.data = force_plate(r.truth, o, random);
  return r;
}

namespace {

struct EmgChannel {
  const char* name;
  std::vector<std::string> mtus;
};

const std::vector<EmgChannel>& emg_channels() {
  static const std::vector<EmgChannel> c{
      {"TA", {"tib_ant_r"}},   {"VL", {"vas_lat_r"}},   {"VM", {"vas_med_r"}},  {"RF", {"rect_fem_r"}},
      {"BF", {"bifemlh_r"}},   {"ST", {"semimem_r", "semiten_r"}}, {"MG", {"med_gas_r"}},
      {"LG", {"lat_gas_r"}},   {"SOL", {"soleus_r"}},
      {"GMAX", {"glut_max1_r", "glut_max2_r", "glut_max3_r"}},
      {"GMED", {"glut_med1_r", "glut_med2_r", "glut_med3_r"}}};
  return c;
}

}  // namespace

EmgRecord measure_emg(const TruthSolution& s, const Eigen::VectorXd& tg, SynthRandom& random) {
  auto& rng = random.engine;
  auto& normal = random.normal;
  auto& uni = random.uni;
  EmgRecord r;
  trial::Table& e = r.table;
  e.name = "emg";
  e.time = tg;
  e.data = Eigen::MatrixXd::Zero(tg.size(), static_cast<Eigen::Index>(emg_channels().size()));
  std::ostringstream emg_map;
  int col = 0;
  emg_map << "{ ";
  for (const auto& ch : emg_channels()) {
    const double gain = 1e-3 * (0.8 + 0.4 * (uni(rng) + 1) / 2);  // 0.8–1.2 mV at full activation
    e.labels.push_back(ch.name);
    emg_map << (col ? ", " : "") << ch.name << " = [";
    for (size_t j = 0; j < ch.mtus.size(); ++j) emg_map << (j ? ", " : "") << toml_string(ch.mtus[j]);
    emg_map << "]";
    for (Eigen::Index i = 0; i < tg.size(); ++i) {
      double a = 0;
      int n = 0;
      for (const auto& m : ch.mtus) {
        const auto it = s.series.series.find("activation[" + m + "]@truth");
        if (it == s.series.series.end()) continue;
        a += interpolate_linear(it->second.first, it->second.second, tg[i]);
        ++n;
      }
      a = n ? a / n : 0.0;
      e.data(i, col) = gain * (a * normal(rng) + 0.01 * normal(rng));
    }
    ++col;
  }
  emg_map << " }";
  r.muscles_toml = emg_map.str();
  return r;
}

}  // namespace sprintsim::synth
