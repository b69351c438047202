#include "sprintsim/preprocess/trial_builder.hpp"

#include "sprintsim/core/interpolate.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/model/model_info.hpp"
#include "sprintsim/preprocess/id_tool.hpp"
#include "sprintsim/preprocess/loads.hpp"
#include "sprintsim/trial/filter.hpp"
#include "sprintsim/trial/quintic_spline.hpp"

namespace sprintsim::preprocess {

namespace {
std::string fmt(double v, int prec = 4) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(prec) << v;
  return o.str();
}
Eigen::VectorXd interp(const Eigen::VectorXd& t, const Eigen::VectorXd& y, const Eigen::VectorXd& at) {
  return interpolate_linear(t, y, at);
}
std::vector<Eigen::Index> rows_in(const Eigen::VectorXd& t, double a, double b) {
  std::vector<Eigen::Index> r;
  for (Eigen::Index i = 0; i < t.size(); ++i)
    if (t[i] >= a - 1e-9 && t[i] <= b + 1e-9) r.push_back(i);
  return r;
}
}  // namespace

std::vector<FootChannels> foot_channels(const trial::ExternalLoadsSpec& loads) {
  std::vector<FootChannels> out;
  for (const auto& f : loads.forces) {
    const std::string& b = f.body;
    const std::string foot = b.size() > 2 && b.substr(b.size() - 2) == "_r" ? "r" : (b.size() > 2 && b.substr(b.size() - 2) == "_l" ? "l" : b);
    out.push_back({foot, b, f.force_identifier + "y"});
  }
  return out;
}

std::vector<trial::Stance> find_all_stances(const trial::ExternalLoadsSpec& loads, const trial::Table& grf,
                                            double threshold) {
  std::vector<trial::Stance> all;
  for (const auto& fc : foot_channels(loads)) {
    const auto s = trial::find_stances(grf, fc.vertical_column, fc.foot, threshold);
    all.insert(all.end(), s.begin(), s.end());
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.touchdown < b.touchdown; });
  return all;
}

namespace {
// The chosen foot's stances whose windows fit the kinematics (or the GRF).
std::vector<std::pair<trial::Stance, trial::Window>> usable(const std::vector<trial::Stance>& all,
                                                             const std::string& foot, const trial::Table& grf,
                                                             const Eigen::VectorXd& mocap, int frames,
                                                             const std::string& mocap_file, std::string* first_error) {
  std::vector<std::pair<trial::Stance, trial::Window>> out;
  for (const auto& s : all) {
    if (s.foot != foot) continue;
    try {
      out.emplace_back(s, trial::analysis_window(s, grf, mocap, frames, mocap_file));
    } catch (const InputError& e) {
      if (first_error && first_error->empty()) *first_error = e.what();
    }
  }
  return out;
}
}  // namespace

Trial make_trial(const model::Multibody& model, const std::string& kin_path, const std::string& loads_path,
                 const TrialOptions& o) {
  const auto& spec = model.spec();
  Trial T;
  T.name = kin_path;
  T.coordinates = spec.coordinate_names();
  const trial::Table kin = trial::read_storage(kin_path);
  const auto loads = trial::read_external_loads(loads_path);
  if (loads.datafile.empty()) throw InputError(loads_path + ": <datafile> is empty, expected the GRF .mot");
  trial::Table grf = trial::read_storage(loads.datafile);
  if (o.grf_time_offset != 0) grf.time.array() -= o.grf_time_offset;  // eq. 125
  const double fs_grf = trial::uniform_rate(grf), fs_kin = trial::uniform_rate(kin);
  T.stances = find_all_stances(loads, grf, o.threshold);
  std::string why;
  const auto candidates = usable(T.stances, o.foot, grf, kin.time, o.search_frames, kin_path, &why);
  if (o.stance < 0 || o.stance >= static_cast<int>(candidates.size()))
    throw InputError(loads.datafile + ": stance " + std::to_string(o.stance) + " of foot '" + o.foot + "' requested, but " +
                     std::to_string(candidates.size()) + " of its stances have a window inside the data" +
                     (why.empty() ? std::string() : " (" + why + ")"));
  T.stance = candidates[o.stance].first;
  T.window = candidates[o.stance].second;
  if (o.grf_time_offset != 0)
    T.record.push_back("GRF times moved back by " + fmt(o.grf_time_offset, 4) + " s (the record's delay behind the kinematics)");
  T.record.push_back("events: vertical GRF threshold " + fmt(o.threshold, 1) + " N; " + o.foot + " stance " +
                     fmt(T.stance.touchdown) + "–" + fmt(T.stance.takeoff) + " s");
  if (std::isfinite(o.window_start) || std::isfinite(o.window_end)) {
    if (!std::isfinite(o.window_start) || !std::isfinite(o.window_end))
      throw InputError(kin_path + ": an explicit window needs both its start and its end");
    auto snap = [&](double t) {
      Eigen::Index best = 0;
      for (Eigen::Index i = 1; i < kin.time.size(); ++i)
        if (std::abs(kin.time[i] - t) < std::abs(kin.time[best] - t)) best = i;
      return kin.time[best];
    };
    const double dt = 0.5 / fs_kin;
    if (o.window_start < kin.time[0] - dt || o.window_end > kin.time[kin.time.size() - 1] + dt)
      throw InputError(kin_path + ": window " + fmt(o.window_start) + "–" + fmt(o.window_end) + " s runs past the kinematics (" +
                       fmt(kin.time[0]) + "–" + fmt(kin.time[kin.time.size() - 1]) + " s)");
    const double a = snap(o.window_start), b = snap(o.window_end);
    if (!(a < T.stance.touchdown && b > T.stance.takeoff))
      throw InputError(kin_path + ": window " + fmt(a) + "–" + fmt(b) + " s does not hold the " + o.foot + " stance " +
                       fmt(T.stance.touchdown) + "–" + fmt(T.stance.takeoff) + " s");
    T.window.start = a;
    T.window.end = b;
    T.record.push_back("window: given, snapped to motion-capture samples: " + fmt(T.window.start) + "–" + fmt(T.window.end) + " s");
  } else {
    T.record.push_back("window: " + std::to_string(o.search_frames) + " GRF frames before touchdown and after take-off, " +
                       "snapped to motion-capture samples: " + fmt(T.window.start) + "–" + fmt(T.window.end) + " s");
  }
  // Kinematics: filter the whole record, spline, keep the window.
  const Eigen::MatrixXd q_raw = coordinates_from_table(spec, kin);
  const auto win = rows_in(kin.time, T.window.start, T.window.end);
  T.time.resize(static_cast<Eigen::Index>(win.size()));
  for (size_t k = 0; k < win.size(); ++k) T.time[k] = kin.time[win[k]];
  const Eigen::Index n = T.time.size(), nq = q_raw.cols();
  T.q.resize(n, nq);
  T.v.resize(n, nq);
  T.a.resize(n, nq);
  for (Eigen::Index c = 0; c < nq; ++c) {
    Eigen::VectorXd x = q_raw.col(c);
    for (Eigen::Index i : win)
      if (!std::isfinite(x[i]))
        throw InputError(where(kin_path, kin.first_data_line + static_cast<int>(i)) + ": coordinate '" + T.coordinates[c] +
                         "' is NaN inside the window " + fmt(T.window.start) + "–" + fmt(T.window.end) + " s");
    x = trial::lowpass_zero_lag(x, fs_kin, o.kinematics_cutoff, o.filter_order);
    const trial::QuinticSpline s(kin.time, x);
    for (Eigen::Index k = 0; k < n; ++k) {
      T.q(k, c) = s.eval(T.time[k], 0);
      T.v(k, c) = s.eval(T.time[k], 1);
      T.a(k, c) = s.eval(T.time[k], 2);
    }
  }
  T.record.push_back("kinematics: " + (o.kinematics_cutoff > 0 ? std::to_string(o.filter_order) + "th-order zero-lag Butterworth low-pass " + fmt(o.kinematics_cutoff, 1) + " Hz (scipy filtfilt: odd padding of 3(order+1) samples)" : std::string("not filtered")) +
                     ", quintic B-spline interpolation for velocities and accelerations");
  // GRF: filter every column over the whole record, resample at the window times.
  for (Eigen::Index c = 0; c < grf.data.cols(); ++c) {
    for (Eigen::Index i = 0; i < grf.time.size(); ++i)
      if (!std::isfinite(grf.data(i, c)) && grf.time[i] >= T.window.start && grf.time[i] <= T.window.end)
        throw InputError(where(loads.datafile, grf.first_data_line + static_cast<int>(i)) + ": column '" + grf.labels[c] +
                         "' is NaN inside the window");
    grf.data.col(c) = trial::lowpass_zero_lag(grf.data.col(c), fs_grf, o.grf_cutoff, o.filter_order);
  }
  T.record.push_back("GRF: " + (o.grf_cutoff > 0 ? std::to_string(o.filter_order) + "th-order zero-lag Butterworth low-pass " + fmt(o.grf_cutoff, 1) + " Hz on force, centre of pressure and free moment" : std::string("not filtered")) +
                     ", linearly resampled at the motion-capture times");
  const auto resolved = resolve_external_loads(loads, spec, grf);
  for (size_t f = 0; f < resolved.size(); ++f) {
    GrfSeries g;
    g.foot = foot_channels(loads)[f].foot;
    g.body = loads.forces[f].body;
    g.force.resize(n, 3);
    g.cop.resize(n, 3);
    g.moment.setZero(n, 3);
    for (int k = 0; k < 3; ++k) {
      g.force.col(k) = interp(grf.time, grf.data.col(resolved[f].force[k]), T.time);
      g.cop.col(k) = interp(grf.time, grf.data.col(resolved[f].point[k]), T.time);
      if (resolved[f].torque[k] >= 0) g.moment.col(k) = interp(grf.time, grf.data.col(resolved[f].torque[k]), T.time);
    }
    T.grf.push_back(std::move(g));
  }
  // Inverse dynamics on the processed data.
  T.joint_moments.name = "Inverse Dynamics Generalized Forces (processed trial)";
  for (const auto& c : spec.coordinates)
    T.joint_moments.labels.push_back(c.name + (c.motion == model::MotionType::Translational ? "_force" : "_moment"));
  T.joint_moments.time = T.time;
  T.joint_moments.data.resize(n, nq);
  for (Eigen::Index k = 0; k < n; ++k) {
    std::vector<model::ExternalLoad> L;
    for (size_t f = 0; f < T.grf.size(); ++f)
      L.push_back({resolved[f].body, T.grf[f].cop.row(k).transpose(), T.grf[f].force.row(k).transpose(),
                   T.grf[f].moment.row(k).transpose()});
    T.joint_moments.data.row(k) =
        model.calc_inverse_dynamics(T.q.row(k).transpose(), T.v.row(k).transpose(), T.a.row(k).transpose(), L).transpose();
  }
  const auto& root = spec.joints.front();
  T.pelvis_residuals.resize(n, static_cast<Eigen::Index>(root.coordinates.size()));
  for (size_t c = 0; c < root.coordinates.size(); ++c)
    T.pelvis_residuals.col(static_cast<Eigen::Index>(c)) = T.joint_moments.data.col(root.coordinates[c]);
  T.record.push_back("joint moments and pelvis residuals: inverse dynamics of the processed kinematics and GRF");
  // EMG envelopes, normalised to the maxima over all given files.
  if (!o.emg_files.empty()) {
    std::vector<trial::Table> envs;
    for (const auto& f : o.emg_files) {
      const auto raw = trial::read_emg_csv(f);
      try {
        envs.push_back(trial::emg_envelope(raw, o.emg));
      } catch (const InputError& e) {
        throw InputError(f + ": EMG envelope: " + e.what());
      }
    }
    std::vector<trial::Table*> ptrs;
    for (auto& e : envs) ptrs.push_back(&e);
    trial::normalise_emg(ptrs);
    const trial::Table& e = envs.front();
    // The envelopes are interpolated at the trial's times: the first file must cover the window
    // (held values beyond its ends would be tracked as EMG).
    const double t0 = T.time[0], t1 = T.time[T.time.size() - 1];
    if (e.time.size() < 2 || e.time[0] > t0 + 1e-6 || e.time[e.time.size() - 1] < t1 - 1e-6)
      throw InputError(o.emg_files.front() + ": its times (" + fmt(e.time[0], 3) + "–" + fmt(e.time[e.time.size() - 1], 3) +
                       " s) do not cover the trial's window (" + fmt(t0, 3) + "–" + fmt(t1, 3) +
                       " s), expected EMG recorded with the trial");
    T.emg.name = "EMG envelopes (normalised)";
    T.emg.labels = e.labels;
    T.emg.time = T.time;
    T.emg.data.resize(n, e.data.cols());
    for (Eigen::Index c = 0; c < e.data.cols(); ++c) T.emg.data.col(c) = interp(e.time, e.data.col(c), T.time);
    T.record.push_back("EMG: band-pass " + fmt(o.emg.band_low, 0) + "–" + fmt(o.emg.band_high, 0) +
                       " Hz, full-wave rectification, low-pass " + fmt(o.emg.envelope_cutoff, 0) +
                       " Hz (each 4th-order zero-lag Butterworth), normalised to the maximum over " +
                       std::to_string(o.emg_files.size()) + " file(s)");
  }
  return T;
}

std::string trial_info(const std::string& loads_path, const std::string& kin_path, const std::string& foot, bool json,
                       double threshold, int frames) {
  const auto loads = trial::read_external_loads(loads_path);
  if (loads.datafile.empty()) throw InputError(loads_path + ": <datafile> is empty, expected the GRF .mot");
  const trial::Table grf = trial::read_storage(loads.datafile);
  const double fs = trial::uniform_rate(grf);
  const auto stances = find_all_stances(loads, grf, threshold);
  trial::Table kin;
  const bool have_kin = !kin_path.empty();
  if (have_kin) kin = trial::read_storage(kin_path);
  const Eigen::VectorXd mocap = have_kin ? kin.time : grf.time;
  std::string why;
  const auto cand = usable(stances, foot, grf, mocap, frames, have_kin ? kin_path : loads.datafile, &why);
  if (cand.empty()) {
    if (why.empty()) {  // no stance of that foot at all: say which feet the loads name
      std::string feet;
      for (const auto& fc : foot_channels(loads)) feet += (feet.empty() ? "" : ", ") + text::quote_token(fc.body);
      why = loads.datafile + ": no stance of foot '" + foot + "' (vertical GRF >= " + fmt(threshold, 1) +
            " N); the forces of " + loads_path + " are applied to " + (feet.empty() ? "no body" : feet) +
            ", expected a body whose name ends in _" + foot;
    }
    throw InputError("no window for foot " + foot + ": " + why);
  }
  std::ostringstream o;
  o << std::setprecision(6);
  const bool has_window = !cand.empty();
  const trial::Window w = has_window ? cand.front().second : trial::Window{};
  const auto grf_rows = has_window ? rows_in(grf.time, w.start, w.end) : std::vector<Eigen::Index>{};
  const auto kin_rows = has_window && have_kin ? rows_in(kin.time, w.start, w.end) : std::vector<Eigen::Index>{};
  auto range = [&](const trial::Table& t, Eigen::Index c, const std::vector<Eigen::Index>& rows) {
    double lo = 1e300, hi = -1e300;
    for (Eigen::Index i : rows) {
      lo = std::min(lo, t.data(i, c));
      hi = std::max(hi, t.data(i, c));
    }
    return std::make_pair(lo, hi);
  };
  if (json) {
    using nlohmann::ordered_json;
    ordered_json j;
    j["loads"] = loads_path;
    j["grf_file"] = loads.datafile;
    j["grf_rate"] = fs;
    j["grf_samples"] = grf.time.size();
    j["threshold"] = threshold;
    j["stances"] = ordered_json::array();
    for (const auto& st : stances) j["stances"].push_back({{"foot", st.foot}, {"touchdown", st.touchdown}, {"takeoff", st.takeoff}});
    j["foot"] = foot;
    if (has_window) {
      j["window"] = {{"start", w.start}, {"end", w.end}, {"touchdown", cand.front().first.touchdown},
                     {"takeoff", cand.front().first.takeoff}, {"search_frames", frames},
                     {"grf_samples", grf_rows.size()}, {"kinematics_samples", kin_rows.size()}};
    } else {
      j["window"] = nullptr;
      j["window_error"] = why;
    }
    if (have_kin) {
      j["kinematics_file"] = kin_path;
      j["kinematics_samples"] = kin.time.size();
    }
    j["ranges"] = ordered_json::object();
    if (has_window) {
      for (Eigen::Index c = 0; c < grf.data.cols(); ++c) {
        const auto [lo, hi] = range(grf, c, grf_rows);
        j["ranges"][grf.labels[static_cast<size_t>(c)]] = {lo, hi};
      }
      if (have_kin)
        for (Eigen::Index c = 0; c < kin.data.cols(); ++c) {
          const auto [lo, hi] = range(kin, c, kin_rows);
          j["ranges"][kin.labels[static_cast<size_t>(c)]] = {lo, hi};
        }
    }
    return j.dump(-1, ' ', false, ordered_json::error_handler_t::replace) + "\n";
  }
  o << "GRF " << loads.datafile << ": " << grf.time.size() << " samples at " << fs << " Hz, " << grf.time[0] << "–"
    << grf.time[grf.time.size() - 1] << " s\n";
  o << "stances (vertical GRF >= " << threshold << " N):\n";
  for (const auto& s : stances)
    o << "  " << s.foot << "  touchdown " << std::fixed << std::setprecision(3) << s.touchdown << " s  take-off "
      << s.takeoff << " s  (" << std::setprecision(0) << 1000 * (s.takeoff - s.touchdown) << " ms)\n";
  o << std::defaultfloat << std::setprecision(6);
  if (has_window) {
    o << "window for foot " << foot << ": " << w.start << "–" << w.end << " s (" << frames
      << " GRF frames around the stance " << cand.front().first.touchdown << "–" << cand.front().first.takeoff
      << " s, snapped to " << (have_kin ? "kinematics" : "GRF") << " samples); " << grf_rows.size() << " GRF samples";
    if (have_kin) o << ", " << kin_rows.size() << " of " << kin.time.size() << " kinematics samples";
    o << "\n  ranges in the window:\n";
    for (Eigen::Index c = 0; c < grf.data.cols(); ++c) {
      const auto [lo, hi] = range(grf, c, grf_rows);
      o << "    " << std::left << std::setw(24) << grf.labels[c] << std::right << " " << lo << " .. " << hi << "\n";
    }
    if (have_kin)
      for (Eigen::Index c = 0; c < kin.data.cols(); ++c) {
        const auto [lo, hi] = range(kin, c, kin_rows);
        o << "    " << std::left << std::setw(24) << kin.labels[c] << std::right << " " << lo << " .. " << hi
          << (kin.in_degrees ? "" : "") << "\n";
      }
  } else {
    o << "no window for foot " << foot << ": " << why << "\n";
  }
  return o.str();
}

}  // namespace sprintsim::preprocess
