#include "sprintsim/core/text.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <iomanip>
#include <sstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/output_guard.hpp"

namespace sprintsim::text {

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) out.push_back(tok);
  return out;
}

std::vector<std::string> split(const std::string& s, char delim) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == delim) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string quote_token(const std::string& token) {
  constexpr size_t kMax = 40;
  std::string t;
  for (char c : token.size() > kMax ? token.substr(0, kMax) : token)
    t += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return "'" + t + (token.size() > kMax ? "...'" : "'");
}

namespace {
/// s cut to at most n bytes, backing off so no UTF-8 character is split.
std::string cut_utf8(const std::string& s, size_t n) {
  if (s.size() <= n) return s;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n);
}
}  // namespace

std::string error_line(const std::string& message) {
  constexpr size_t kWord = 100, kHead = 30, kTail = 60, kLine = 560;
  std::string out, word;
  auto tail_utf8 = [](const std::string& w, size_t n) {  // the last n bytes, from a character's start
    size_t k = w.size() - n;
    while (k < w.size() && (static_cast<unsigned char>(w[k]) & 0xC0) == 0x80) ++k;
    return w.substr(k);
  };
  auto flush = [&] {  // a long word keeps its start and its end (a path's file name and line)
    out += word.size() > kWord ? cut_utf8(word, kHead) + "..." + tail_utf8(word, kTail) : word;
    word.clear();
  };
  for (char c : message) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) c = '?';
    if (c == ' ') {
      flush();
      out += ' ';
    } else {
      word += c;
    }
  }
  flush();
  return out.size() > kLine ? cut_utf8(out, kLine) + "..." : out;
}

double parse_double(const std::string& token, const std::string& context,
                    const std::string& what) {
  const std::string t = trim(token);
  if (t.empty()) throw InputError(context + ": " + what + ": found an empty value, expected a number");
  // Decimal notation only: strtod also reads C's hexadecimal floats ("0x1p4"), which no data file
  // of this field holds.
  if (t.find_first_of("xX") != std::string::npos)
    throw InputError(context + ": " + what + ": found " + quote_token(t) + ", expected a decimal number");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) {
    const std::string low = lower(t);
    if (low == "nan") return std::nan("");
    throw InputError(context + ": " + what + ": found " + quote_token(t) + ", expected a number");
  }
  return v;
}

double parse_finite(const std::string& token, const std::string& context, const std::string& what) {
  const double v = parse_double(token, context, what);
  if (!std::isfinite(v))
    throw InputError(context + ": " + what + ": found " + quote_token(trim(token)) +
                     ", expected a finite number");
  check_magnitude(v, token, context, what);
  return v;
}

void check_magnitude(double v, const std::string& token, const std::string& context, const std::string& what) {
  if (std::abs(v) > kMaxMagnitude)
    throw InputError(context + ": " + what + ": found " + quote_token(trim(token)) +
                     ", expected a number of magnitude at most 1e9");
}

void check_time_step(double previous, double t, const std::string& context) {
  std::ostringstream m;
  m << std::setprecision(10) << context << ": time " << t;
  if (!(t > previous)) {
    m << " does not increase (previous row " << previous << "), expected strictly increasing time";
    throw InputError(m.str());
  }
  if (t - previous < kMinTimeStep) {
    m << " follows the previous row by " << std::setprecision(3) << t - previous
      << " s, expected a step of at least 1e-06 s (a sampling rate of at most 1 MHz)";
    throw InputError(m.str());
  }
}

std::vector<double> parse_doubles(const std::string& s, const std::string& context,
                                  const std::string& what, int expected) {
  std::vector<double> out;
  for (const auto& tok : split_ws(s)) out.push_back(parse_double(tok, context, what));
  if (expected >= 0 && static_cast<int>(out.size()) != expected) {
    throw InputError(context + ": " + what + ": found " + std::to_string(out.size()) + " numbers, expected " +
                     std::to_string(expected));
  }
  return out;
}

std::vector<double> parse_finite_doubles(const std::string& s, const std::string& context,
                                         const std::string& what, int expected) {
  auto out = parse_doubles(s, context, what, expected);
  for (const auto& tok : split_ws(s)) parse_finite(tok, context, what);
  return out;
}

std::string read_file(const std::string& path, const std::string& what) {
  // O_NONBLOCK: opening a FIFO does not wait for a writer; only regular files are read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
      throw InputError(path + ": is a directory, expected the " + what);
    throw InputError(path + ": cannot open the " + what);
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(path + ": cannot open the " + what);
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected the " + what);
  if (!S_ISREG(st.st_mode))
    throw InputError(path + ": is not a regular file (a FIFO, socket or device), expected the " + what);
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > kMaxInputFileBytes)
    throw InputError(path + ": the " + what + " has " + std::to_string(size) + " bytes, expected at most " +
                     std::to_string(kMaxInputFileBytes) + " (2 GiB)");
  std::string out;
  out.reserve(static_cast<size_t>(size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(path + ": reading the " + what + " failed");
    }
    if (n == 0) break;
    out.append(buf, static_cast<size_t>(n));
    if (out.size() > kMaxInputFileBytes)
      throw InputError(path + ": the " + what + " grew past " + std::to_string(kMaxInputFileBytes) +
                       " bytes while read, expected at most that");
  }
  if (starts_with(out, "\xEF\xBB\xBF")) out.erase(0, 3);  // a UTF-8 byte-order mark
  return out;
}

void write_file_atomic(const std::string& path, const std::string& content) {
  check_replaceable(path);
  struct stat old {};
  const bool existed = ::stat(path.c_str(), &old) == 0;
  const std::string tmp = path + ".tmp-sprintsim";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (is the folder there and writable?)");
    out << content;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path + ": writing failed (disk full?)");
    }
  }
  if (existed) (void)::chmod(tmp.c_str(), old.st_mode & 07777);  // the replaced file keeps its mode
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot replace the file");
  }
}

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(const std::string& name, const std::vector<std::string>& candidates) {
  std::string best;
  int best_d = 1 << 30;
  for (const auto& c : candidates) {
    const int d = edit_distance(name, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  if (best_d > std::max<int>(3, static_cast<int>(name.size()) / 2)) return "";
  return best;
}

std::string format_number(double v) {
  char buf[40];
  for (int digits = 10; digits <= 17; ++digits) {  // the shortest of these that reads back as v
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (!std::isfinite(v) || std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace sprintsim::text
