#include "sprintsim/trial/storage.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

namespace sprintsim::trial {

int Table::find(const std::string& label) const {
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) return static_cast<int>(i);
  return -1;
}

int Table::require(const std::string& label) const {
  const int i = find(label);
  if (i < 0) {
    const std::string hint = text::nearest(label, labels);
    throw InputError(file + ": column '" + label + "' missing" +
                     (hint.empty() ? std::string() : " (nearest: '" + hint + "')") +
                     "; expected it among the " + std::to_string(labels.size()) + " data columns");
  }
  return i;
}

void fill_from_rows(Table& t, const std::vector<std::vector<double>>& rows) {
  const size_t ncol = rows.empty() ? 1 : rows.front().size();
  t.time.resize(static_cast<Eigen::Index>(rows.size()));
  t.data.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(ncol - 1));
  for (size_t i = 0; i < rows.size(); ++i) {
    t.time[static_cast<Eigen::Index>(i)] = rows[i][0];
    for (size_t c = 1; c < ncol; ++c) t.data(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c - 1)) = rows[i][c];
  }
}

Table read_storage_string(const std::string& content, const std::string& file) {
  Table t;
  t.file = file;
  std::istringstream in(content);
  std::string line;
  int ln = 0;
  bool ended = false;
  int degrees_line = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string tl = text::trim(line);
    if (ln == 1) t.name = tl;
    if (text::lower(tl) == "endheader") {
      ended = true;
      break;
    }
    const auto eq = tl.find('=');
    if (eq != std::string::npos && text::lower(text::trim(tl.substr(0, eq))) == "indegrees") {
      const std::string v = text::lower(text::trim(tl.substr(eq + 1)));
      if (v != "yes" && v != "no")
        throw InputError(where(file, ln) + ": inDegrees=" + text::quote_token(text::trim(tl.substr(eq + 1))) +
                         ", expected yes or no");
      if (degrees_line && t.in_degrees != (v == "yes"))
        throw InputError(where(file, ln) + ": inDegrees=" + v + " contradicts inDegrees=" + (t.in_degrees ? "yes" : "no") +
                         " on line " + std::to_string(degrees_line) + ", expected one inDegrees line");
      t.in_degrees = v == "yes";
      degrees_line = ln;
    }
  }
  if (!ended) throw InputError(file + ": no 'endheader' line found, expected an OpenSim .mot/.sto header ending with one");
  // Label row (skip blank lines).
  int label_line = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!text::trim(line).empty()) {
      label_line = ln;
      break;
    }
  }
  if (!label_line) throw InputError(file + ":" + std::to_string(ln) + ": no column labels after 'endheader'");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> labels = line.find('\t') != std::string::npos ? text::split(line, '\t') : text::split_ws(line);
  for (auto& l : labels) l = text::trim(l);
  while (!labels.empty() && labels.back().empty()) labels.pop_back();
  if (labels.empty() || text::lower(labels[0]) != "time")
    throw InputError(where(file, label_line) + ": first column label is " + text::quote_token(labels.empty() ? "" : labels[0]) +
                     ", expected 'time'");
  t.labels.assign(labels.begin() + 1, labels.end());
  const size_t ncol = labels.size();
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    ++ln;
    const std::string tl = text::trim(line);
    if (tl.empty()) continue;
    const auto tok = text::split_ws(tl);
    const std::string ctx = where(file, ln);
    if (tok.size() != ncol)
      throw InputError(ctx + ": row has " + std::to_string(tok.size()) + " values, expected " + std::to_string(ncol) +
                       " (one per column label)");
    std::vector<double> r(ncol);
    for (size_t c = 0; c < ncol; ++c) {
      // NaN is a missing value (its user refuses it where it needs one); inf and overflow are refused here.
      const std::string cc = ctx + ":" + std::to_string(c + 1), what = "column '" + labels[c] + "'";
      r[c] = c == 0 ? text::parse_finite(tok[c], cc, what) : text::parse_double(tok[c], cc, what);
      if (std::isinf(r[c]))
        throw InputError(cc + ": " + what + ": found " + text::quote_token(tok[c]) +
                         ", expected a finite number (or NaN for a missing value)");
      text::check_magnitude(r[c], tok[c], cc, what);
    }
    if (!rows.empty()) text::check_time_step(rows.back()[0], r[0], ctx);
    if (rows.empty()) t.first_data_line = ln;
    rows.push_back(std::move(r));
  }
  if (rows.empty()) throw InputError(file + ": no data rows, expected at least one");
  fill_from_rows(t, rows);
  return t;
}

void check_no_missing(const Table& t, const std::vector<int>& columns, double t0, double t1,
                      const std::string& purpose) {
  for (Eigen::Index i = 0; i < t.time.size(); ++i) {
    if (t.time[i] < t0 || t.time[i] > t1) continue;
    for (int c : columns)
      if (std::isnan(t.data(i, c))) {
        std::ostringstream m;
        m << std::setprecision(10) << where(t.file, t.first_data_line > 0 ? t.first_data_line + static_cast<int>(i) : 0)
          << ":" << c + 2 << ": column '" << t.labels[static_cast<size_t>(c)] << "' is NaN at time " << t.time[i]
          << ", expected a number (" << purpose << ")";
        throw InputError(m.str());
      }
  }
}

Table read_storage(const std::string& path) {
  return read_storage_string(text::read_file(path), path);
}

void write_file_atomic(const std::string& path, const std::string& content) {
  text::write_file_atomic(path, content);
}

void write_storage(const std::string& path, const Table& t) {
  std::ostringstream s;
  s << (t.name.empty() ? "sprintsim" : t.name) << "\n";
  s << "version=1\n";
  s << "nRows=" << t.time.size() << "\n";
  s << "nColumns=" << t.labels.size() + 1 << "\n";
  s << "inDegrees=" << (t.in_degrees ? "yes" : "no") << "\n";
  s << "endheader\n";
  s << "time";
  for (const auto& l : t.labels) s << "\t" << l;
  s << "\n";
  s << std::setprecision(10);
  for (Eigen::Index i = 0; i < t.time.size(); ++i) {
    s << t.time[i];
    for (Eigen::Index c = 0; c < t.data.cols(); ++c) s << "\t" << t.data(i, c);
    s << "\n";
  }
  write_file_atomic(path, s.str());
}

}  // namespace sprintsim::trial
