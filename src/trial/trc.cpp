#include "sprintsim/trial/trc.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"
#include "sprintsim/trial/storage.hpp"

namespace sprintsim::trial {

int MarkerData::find(const std::string& n) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == n) return static_cast<int>(i);
  return -1;
}

MarkerData read_trc_string(const std::string& content, const std::string& file) {
  MarkerData d;
  d.file = file;
  std::istringstream in(content);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  if (!lines.empty() && text::starts_with(lines[0], "\xEF\xBB\xBF")) lines[0].erase(0, 3);  // UTF-8 BOM
  if (lines.size() < 5 || !text::starts_with(lines[0], "PathFileType"))
    throw InputError(where(file, 1) + ": not a .trc file (expected 'PathFileType' on line 1 and 5 header lines)");
  const auto keys = text::split(lines[1], '\t');
  const auto vals = text::split(lines[2], '\t');
  double scale = 1.0;
  long long header_frames = -1, header_markers = -1;  // NumFrames, NumMarkers (−1: not given)
  for (size_t i = 0; i < keys.size() && i < vals.size(); ++i) {
    const std::string k = text::trim(keys[i]);
    if (k == "DataRate") {
      d.rate = text::parse_finite(vals[i], where(file, 3), "DataRate");
      if (!(d.rate > 0))
        throw InputError(where(file, 3) + ": DataRate " + text::quote_token(text::trim(vals[i])) +
                         ", expected a rate > 0 [Hz]");
    }
    if (k == "Units") d.units = text::trim(vals[i]);
    if (k == "NumFrames" || k == "NumMarkers") {
      const double n = text::parse_finite(vals[i], where(file, 3), k);
      if (!(n >= 0 && n == std::floor(n)))
        throw InputError(where(file, 3) + ": " + k + " " + text::quote_token(text::trim(vals[i])) + ", expected a count >= 0");
      (k == "NumFrames" ? header_frames : header_markers) = static_cast<long long>(n);
    }
  }
  if (d.units == "mm") scale = 1e-3;
  else if (d.units == "cm") scale = 1e-2;
  else if (d.units == "m") scale = 1.0;
  else throw InputError(where(file, 3) + ": Units " + text::quote_token(d.units) + ", expected mm, cm or m");
  const auto name_tok = text::split(lines[3], '\t');
  if (name_tok.size() < 3 || text::trim(name_tok[0]) != "Frame#")
    throw InputError(where(file, 4) + ": expected 'Frame#<TAB>Time<TAB>marker names'");
  for (size_t i = 2; i < name_tok.size(); ++i) {
    const std::string n = text::trim(name_tok[i]);
    if (n.empty()) continue;
    if (d.find(n) >= 0)
      throw InputError(where(file, 4) + ":" + std::to_string(i + 1) + ": marker " + text::quote_token(n) +
                       " is named twice, expected unique marker names");
    d.names.push_back(n);
  }
  if (header_markers >= 0 && header_markers != static_cast<long long>(d.names.size()))
    throw InputError(where(file, 3) + ": NumMarkers " + std::to_string(header_markers) + ", but line 4 names " +
                     std::to_string(d.names.size()) + " markers, expected the same count");
  const size_t nm = d.names.size();
  std::vector<double> times;
  for (size_t li = 5; li < lines.size(); ++li) {
    if (text::trim(lines[li]).empty()) continue;
    auto tok = text::split(lines[li], '\t');
    const std::string ctx = where(file, static_cast<int>(li + 1));
    const size_t ncell = 2 + 3 * nm;  // Frame#, Time, X Y Z per marker; trailing empty cells ignored
    while (tok.size() > ncell && text::trim(tok.back()).empty()) tok.pop_back();
    if (tok.size() != ncell)
      throw InputError(ctx + ": row has " + std::to_string(tok.size()) + " tab-separated cells, expected " +
                       std::to_string(ncell) + " (Frame#, Time and X Y Z of each of the " + std::to_string(nm) +
                       " markers; an empty cell is a gap)");
    const double t = text::parse_finite(tok[1], ctx + ":2", "Time");
    if (!times.empty()) text::check_time_step(times.back(), t, ctx);
    Eigen::Matrix3Xd X(3, nm);
    for (size_t m = 0; m < nm; ++m) {
      for (int k = 0; k < 3; ++k) {
        const size_t c = 2 + 3 * m + static_cast<size_t>(k);
        const std::string v = c < tok.size() ? text::trim(tok[c]) : "";
        // An empty cell or NaN is a gap (as OpenSim writes one); inf is refused.
        const double x =
            v.empty() ? std::nan("") : text::parse_double(v, ctx + ":" + std::to_string(c + 1), "marker '" + d.names[m] + "'");
        if (std::isinf(x))
          throw InputError(ctx + ":" + std::to_string(c + 1) + ": marker '" + d.names[m] + "': found " +
                           text::quote_token(v) + ", expected a finite coordinate (or an empty cell or NaN for a gap)");
        text::check_magnitude(x, v, ctx + ":" + std::to_string(c + 1), "marker '" + d.names[m] + "'");
        X(k, static_cast<Eigen::Index>(m)) = scale * x;
      }
    }
    times.push_back(t);
    d.frames.push_back(X);
  }
  if (times.empty()) throw InputError(file + ": no marker frames");
  if (header_frames >= 0 && header_frames != static_cast<long long>(times.size()))
    throw InputError(where(file, 3) + ": NumFrames " + std::to_string(header_frames) + ", but the file has " +
                     std::to_string(times.size()) + " frames (truncated?), expected the same count");
  d.time = Eigen::Map<Eigen::VectorXd>(times.data(), static_cast<Eigen::Index>(times.size()));
  return d;
}

MarkerData read_trc(const std::string& path) {
  return read_trc_string(text::read_file(path), path);
}

void write_trc(const std::string& path, const MarkerData& d) {
  std::ostringstream s;
  const size_t nf = d.frames.size(), nm = d.names.size();
  s << "PathFileType\t4\t(X/Y/Z)\t" << path << "\n";
  s << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  s << d.rate << "\t" << d.rate << "\t" << nf << "\t" << nm << "\tmm\t" << d.rate << "\t1\t" << nf << "\n";
  s << "Frame#\tTime";
  for (const auto& n : d.names) s << "\t" << n << "\t\t";
  s << "\n\t";
  for (size_t m = 0; m < nm; ++m) s << "\tX" << m + 1 << "\tY" << m + 1 << "\tZ" << m + 1;
  s << "\n\n" << std::setprecision(10);
  for (size_t f = 0; f < nf; ++f) {
    s << f + 1 << "\t" << d.time[static_cast<Eigen::Index>(f)];
    for (size_t m = 0; m < nm; ++m)
      for (int k = 0; k < 3; ++k) {
        const double v = d.frames[f](k, static_cast<Eigen::Index>(m));
        s << "\t";
        if (std::isfinite(v)) s << 1000.0 * v;
      }
    s << "\n";
  }
  write_file_atomic(path, s.str());
}

}  // namespace sprintsim::trial
