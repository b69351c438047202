#include "sprintsim/trial/emg.hpp"

#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/trial/filter.hpp"

namespace sprintsim::trial {

Table read_emg_csv_string(const std::string& content, const std::string& file) {
  std::istringstream in(content);
  std::string line;
  int ln = 0;
  Table t;
  t.file = file;
  t.name = "EMG";
  std::vector<std::vector<double>> rows;
  size_t ncol = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (text::trim(line).empty()) continue;
    auto tok = text::split(line, ',');
    if (ncol == 0) {
      for (auto& s : tok) s = text::trim(s);
      if (text::lower(tok[0]) != "time")
        throw InputError(where(file, ln) + ": first column is " + text::quote_token(tok[0]) + ", expected 'time'");
      t.labels.assign(tok.begin() + 1, tok.end());
      if (t.labels.empty()) throw InputError(where(file, ln) + ": only a time column, expected at least one EMG channel");
      for (size_t c = 0; c < t.labels.size(); ++c) {
        if (t.labels[c].empty())
          throw InputError(where(file, ln) + ": column " + std::to_string(c + 2) + " has no name, expected a channel name");
        for (size_t d = 0; d < c; ++d)
          if (t.labels[d] == t.labels[c])
            throw InputError(where(file, ln) + ": channel " + text::quote_token(t.labels[c]) + " is named twice (columns " +
                             std::to_string(d + 2) + " and " + std::to_string(c + 2) + "), expected unique names");
      }
      ncol = tok.size();
      continue;
    }
    const std::string ctx = where(file, ln);
    if (tok.size() != ncol)
      throw InputError(ctx + ": row has " + std::to_string(tok.size()) + " values, expected " + std::to_string(ncol));
    std::vector<double> r(ncol);
    for (size_t c = 0; c < ncol; ++c) {
      r[c] = c ? text::parse_double(tok[c], ctx, "channel '" + t.labels[c - 1] + "'") : text::parse_finite(tok[c], ctx, "time");
      if (c) text::check_magnitude(r[c], tok[c], ctx, "channel '" + t.labels[c - 1] + "'");
    }
    if (!rows.empty()) text::check_time_step(rows.back()[0], r[0], ctx);
    if (rows.empty()) t.first_data_line = ln;
    rows.push_back(std::move(r));
  }
  if (rows.empty()) throw InputError(file + ": no EMG samples");
  fill_from_rows(t, rows);
  return t;
}

Table read_emg_csv(const std::string& path) { return read_emg_csv_string(text::read_file(path, "EMG file"), path); }

void write_emg_csv(const std::string& path, const Table& t) {
  std::ostringstream s;
  s << "time";
  for (const auto& l : t.labels) s << "," << l;
  s << "\n" << std::setprecision(12);
  for (Eigen::Index i = 0; i < t.time.size(); ++i) {
    s << t.time[i];
    for (Eigen::Index c = 0; c < t.data.cols(); ++c) s << "," << t.data(i, c);
    s << "\n";
  }
  text::write_file_atomic(path, s.str());
}

double uniform_rate(const Table& t, double tol) {
  const Eigen::Index n = t.time.size();
  if (n < 2) throw InputError(t.file + ": " + std::to_string(n) + " samples, expected at least 2");
  const double dt = t.time[1] - t.time[0];
  for (Eigen::Index i = 1; i < n; ++i) {
    const double step = t.time[i] - t.time[i - 1];
    if (std::abs(step - dt) > tol * dt) {
      std::ostringstream m;
      m << where(t.file, t.first_data_line ? t.first_data_line + static_cast<int>(i) : 0) << ": time step " << step
        << " s differs from the first step " << dt << " s; expected uniform sampling";
      throw InputError(m.str());
    }
  }
  const double rate = static_cast<double>(n - 1) / (t.time[n - 1] - t.time[0]);
  // Motion capture, force plates and EMG sample at tens of hertz or more; a slower record is one
  // whose times are not in seconds (milliseconds, frame numbers).
  if (rate < 10)
    throw InputError(t.file + ": sampled at " + text::format_number(rate) + " Hz, expected at least 10 Hz (times in "
                     "seconds, not milliseconds or frames)");
  return rate;
}

Table emg_envelope(const Table& raw, const EmgOptions& o) {
  const double fs = uniform_rate(raw);
  Table env = raw;
  env.name = "EMG envelope";
  const auto hp = butterworth_highpass(o.order, o.band_low, fs);
  const bool band_high = o.band_high < fs / 2;
  const auto lp_band = band_high ? butterworth_lowpass(o.order, o.band_high, fs) : std::vector<Biquad>{};
  const auto lp_env = butterworth_lowpass(o.order, o.envelope_cutoff, fs);
  for (Eigen::Index c = 0; c < raw.data.cols(); ++c) {
    Eigen::VectorXd x = raw.data.col(c);
    if (!x.allFinite()) throw InputError(raw.file + ": channel '" + raw.labels[c] + "' has NaN or infinite samples");
    x = filtfilt_scipy(hp, o.order, x);                       // (44) band-pass: high-pass ...
    if (band_high) x = filtfilt_scipy(lp_band, o.order, x);  // ... then low-pass
    x = x.cwiseAbs();                                         // (45) full-wave rectification
    env.data.col(c) = filtfilt_scipy(lp_env, o.order, x);     // (46) envelope
  }
  return env;
}

std::vector<double> normalise_emg(std::vector<Table*> envs) {
  std::map<std::string, double> peak;
  for (const Table* t : envs)
    for (size_t c = 0; c < t->labels.size(); ++c) {
      double& p = peak[t->labels[c]];
      p = std::max(p, t->data.col(static_cast<Eigen::Index>(c)).maxCoeff());
    }
  std::vector<double> used;
  for (Table* t : envs)
    for (size_t c = 0; c < t->labels.size(); ++c) {
      const double p = peak[t->labels[c]];
      if (p > 0) t->data.col(static_cast<Eigen::Index>(c)) /= p;
    }
  for (const auto& [k, v] : peak) used.push_back(v);
  return used;
}

}  // namespace sprintsim::trial
