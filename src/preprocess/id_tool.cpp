#include "sprintsim/preprocess/id_tool.hpp"

#include <cmath>
#include <string>

#include "sprintsim/core/error.hpp"
#include "sprintsim/preprocess/loads.hpp"
#include "sprintsim/trial/filter.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/quintic_spline.hpp"

namespace sprintsim::preprocess {

Eigen::MatrixXd coordinates_from_table(const model::ModelSpec& model, const trial::Table& k) {
  const Eigen::Index n = k.time.size();
  Eigen::MatrixXd q(n, static_cast<Eigen::Index>(model.coordinates.size()));
  for (size_t c = 0; c < model.coordinates.size(); ++c) {
    const auto& coord = model.coordinates[c];
    const int col = k.require(coord.name);
    const double s = (k.in_degrees && coord.motion != model::MotionType::Translational) ? M_PI / 180.0 : 1.0;
    q.col(static_cast<Eigen::Index>(c)) = s * k.data.col(col);
  }
  return q;
}

ProcessedKinematics process_kinematics(const model::ModelSpec& model, const trial::Table& k,
                                       const IdToolOptions& o) {
  ProcessedKinematics out;
  out.time = k.time;
  const Eigen::MatrixXd q = coordinates_from_table(model, k);
  const Eigen::Index n = q.rows(), nc = q.cols();
  if (n < 6) throw InputError(k.file + ": " + std::to_string(n) + " rows, expected at least 6 to differentiate");
  const double dt = (k.time[n - 1] - k.time[0]) / static_cast<double>(n - 1);
  for (Eigen::Index i = 1; i < n; ++i)
    if (std::abs((k.time[i] - k.time[i - 1]) - dt) > 1e-3 * dt && o.cutoff_hz > 0)
      throw InputError(where(k.file, k.first_data_line + static_cast<int>(i)) +
                       ": time step differs from the mean step " + std::to_string(dt) +
                       " s; filtering expects uniform sampling");
  const int pad = o.cutoff_hz > 0 ? static_cast<int>(n / o.pad_fraction_denominator) : 0;
  // Padded time axis (uniform extension).
  Eigen::VectorXd tp(n + 2 * pad);
  for (Eigen::Index i = 0; i < tp.size(); ++i) tp[i] = k.time[0] + dt * static_cast<double>(i - pad);
  if (pad == 0) tp = k.time;
  out.q.resize(n, nc);
  out.v.resize(n, nc);
  out.a.resize(n, nc);
  const auto sos = o.cutoff_hz > 0 ? trial::butterworth_lowpass(o.filter_order, o.cutoff_hz, 1.0 / dt)
                                   : std::vector<trial::Biquad>{};
  for (Eigen::Index c = 0; c < nc; ++c) {
    Eigen::VectorXd x = q.col(c);
    if (o.cutoff_hz > 0) x = trial::filtfilt(sos, trial::pad_odd(x, pad));
    const trial::QuinticSpline s(tp, x);
    for (Eigen::Index i = 0; i < n; ++i) {
      out.q(i, c) = s.eval(k.time[i], 0);
      out.v(i, c) = s.eval(k.time[i], 1);
      out.a(i, c) = s.eval(k.time[i], 2);
    }
  }
  return out;
}

trial::Table run_inverse_dynamics(const model::Multibody& model, const trial::Table& kinematics,
                                  const trial::ExternalLoadsSpec* loads, const trial::Table* grf,
                                  const IdToolOptions& options) {
  const auto& spec = model.spec();
  {  // every coordinate at every time, and the GRF over the kinematics' span (one sample beyond)
    std::vector<int> cols;
    for (const auto& c : spec.coordinates) cols.push_back(kinematics.require(c.name));
    const Eigen::Index n = kinematics.time.size();
    if (n > 0) check_no_missing(kinematics, cols, kinematics.time[0], kinematics.time[n - 1], "inverse dynamics needs every coordinate");
    if (grf && n > 0 && grf->data.cols() > 0) {
      std::vector<int> all(static_cast<size_t>(grf->data.cols()));
      for (size_t c = 0; c < all.size(); ++c) all[c] = static_cast<int>(c);
      const double dt = grf->time.size() > 1 ? grf->time[1] - grf->time[0] : 0.0;
      check_no_missing(*grf, all, kinematics.time[0] - dt, kinematics.time[n - 1] + dt,
                       "inverse dynamics applies the GRF over the kinematics' time span");
    }
  }
  if (grf && grf->time.size() > 1) {  // times in seconds: a force plate samples at tens of hertz or more
    const Eigen::Index m = grf->time.size();
    const double rate = static_cast<double>(m - 1) / (grf->time[m - 1] - grf->time[0]);
    if (rate < 10)
      throw InputError(grf->file + ": sampled at " + std::to_string(rate) + " Hz on average, expected at least 10 Hz "
                       "(times in seconds, not milliseconds or frames)");
  }
  const ProcessedKinematics pk = process_kinematics(spec, kinematics, options);
  std::vector<ResolvedForce> forces;
  if (loads && grf) {
    forces = resolve_external_loads(*loads, spec, *grf);
    const double t0 = grf->time[0], t1 = grf->time[grf->time.size() - 1];
    if (pk.time[0] < t0 - 1e-9 || pk.time[pk.time.size() - 1] > t1 + 1e-9)
      throw InputError(kinematics.file + ": kinematics span " + std::to_string(pk.time[0]) + "–" +
                       std::to_string(pk.time[pk.time.size() - 1]) + " s but the GRF in " + grf->file + " only " +
                       std::to_string(t0) + "–" + std::to_string(t1) + " s; expected the GRF to cover the kinematics");
  }
  trial::Table out;
  out.name = "Inverse Dynamics Generalized Forces";
  for (const auto& c : spec.coordinates)
    out.labels.push_back(c.name + (c.motion == model::MotionType::Translational ? "_force" : "_moment"));
  out.time = pk.time;
  out.data.resize(pk.time.size(), static_cast<Eigen::Index>(spec.coordinates.size()));
  for (Eigen::Index i = 0; i < pk.time.size(); ++i) {
    std::vector<model::ExternalLoad> L;
    if (!forces.empty()) L = loads_at(forces, *grf, pk.time[i]);
    out.data.row(i) = model.calc_inverse_dynamics(pk.q.row(i).transpose(), pk.v.row(i).transpose(),
                                                  pk.a.row(i).transpose(), L)
                          .transpose();
  }
  return out;
}

GrfOffsetScan scan_grf_offset(const model::Multibody& model, const trial::Table& kinematics,
                              const trial::ExternalLoadsSpec& loads, const trial::Table& grf, const IdToolOptions& options,
                              double max_offset, double step, double start, double end) {
  const auto& spec = model.spec();
  if (!(step > 0) || !(max_offset >= 0) || max_offset / step > 1000)
    throw InputError("GRF offset scan: range " + std::to_string(max_offset) + " s in steps of " + std::to_string(step) +
                     " s, expected a step > 0 and at most 1000 steps each side");
  // The root joint's coordinates: translations give the force residual, rotations the moment.
  std::vector<int> force_rows, moment_rows;
  for (const auto& j : spec.joints)
    if (j.parent == model::kGround && j.coordinates.size() == 6)
      for (int c : j.coordinates)
        (spec.coordinates[static_cast<size_t>(c)].motion == model::MotionType::Translational ? force_rows : moment_rows)
            .push_back(c);
  if (force_rows.size() != 3)
    throw InputError("GRF offset scan: the model has no free root joint (6 coordinates, parent ground), expected one "
                     "whose residuals measure the mismatch");
  const ProcessedKinematics pk = process_kinematics(spec, kinematics, options);
  GrfOffsetScan out;
  out.body_weight = spec.total_mass() * 9.80665;
  const int ns = static_cast<int>(std::llround(max_offset / step));
  for (int k = -ns; k <= ns; ++k) {
    const double d = k * step;
    trial::Table g = grf;
    g.time.array() -= d;
    const auto forces = resolve_external_loads(loads, spec, g);
    GrfOffsetScanRow r;
    r.offset = d;
    double sf = 0, sm = 0;
    for (Eigen::Index i = 0; i < pk.time.size(); ++i) {
      const double t = pk.time[i];
      if (end > start && (t < start - 1e-9 || t > end + 1e-9)) continue;
      if (t < g.time[0] - 1e-9 || t > g.time[g.time.size() - 1] + 1e-9) continue;
      const Eigen::VectorXd tau = model.calc_inverse_dynamics(pk.q.row(i).transpose(), pk.v.row(i).transpose(),
                                                              pk.a.row(i).transpose(), loads_at(forces, g, t));
      for (int c : force_rows) sf += tau[c] * tau[c];
      for (int c : moment_rows) sm += tau[c] * tau[c];
      ++r.frames;
    }
    if (r.frames == 0) continue;
    r.force_rms = std::sqrt(sf / r.frames);
    r.moment_rms = std::sqrt(sm / r.frames);
    out.rows.push_back(r);
    if (out.best < 0 || r.force_rms < out.rows[static_cast<size_t>(out.best)].force_rms)
      out.best = static_cast<int>(out.rows.size()) - 1;
  }
  if (out.rows.empty())
    throw InputError(kinematics.file + ": no kinematics frame in the scanned window is covered by the GRF of " + grf.file);
  return out;
}

}  // namespace sprintsim::preprocess
