#pragma once
/// Small text helpers shared by the readers: number parsing with clear errors,
/// splitting, trimming.
#include <string>
#include <vector>

namespace sprintsim::text {

std::string trim(const std::string& s);
std::vector<std::string> split_ws(const std::string& s);
std::vector<std::string> split(const std::string& s, char delim);
bool starts_with(const std::string& s, const std::string& prefix);
std::string lower(std::string s);
/// Parse a double or throw InputError naming `context` (e.g. "file:line").
double parse_double(const std::string& token, const std::string& context,
                    const std::string& what);
/// Parse whitespace-separated doubles; `expected` < 0 means any count.
std::vector<double> parse_doubles(const std::string& s, const std::string& context,
                                  const std::string& what, int expected = -1);
/// The whole file, or InputError "<path>: cannot open the <what>".
std::string read_file(const std::string& path, const std::string& what = "file");
/// Writes `content` to `path` through a temporary file and a rename, so a
/// crash never leaves a half-written file.
void write_file_atomic(const std::string& path, const std::string& content);
/// Levenshtein distance, for "did you mean" hints.
int edit_distance(const std::string& a, const std::string& b);
/// A number as a person writes it: %g with up to 10 significant digits ("0.1", "1e+06", "nan").
std::string format_number(double v);

/// The candidate nearest to `name`, or "" when none is close.
std::string nearest(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace sprintsim::text
