#pragma once
/// Small text helpers shared by the readers: number parsing with clear errors,
/// splitting, trimming.
#include <cstdint>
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
/// The largest magnitude a number read from a file or the command line may have. No quantity of
/// a body, a motion, a force or a muscle in the units read (SI, degrees, millimetres) comes near
/// it, and every product the computations form of such numbers stays far from overflow (a value
/// of 1e300 is finite, but its square is not).
constexpr double kMaxMagnitude = 1e9;
/// parse_double that also refuses nan and inf (and overflow to inf), and magnitudes above
/// kMaxMagnitude: "found 'nan', expected a finite number".
double parse_finite(const std::string& token, const std::string& context, const std::string& what);
/// Throws InputError "context: what: found 'token', expected a number of magnitude at most 1e9"
/// when |v| > kMaxMagnitude (NaN passes: a data file's missing value).
void check_magnitude(double v, const std::string& token, const std::string& context, const std::string& what);
/// The shortest sampling interval a data file may have [s]: 1 µs (no motion-capture system,
/// force plate or EMG amplifier samples faster than 1 MHz; shorter steps are a corrupted time
/// column and turn every finite difference of the data into overflow).
constexpr double kMinTimeStep = 1e-6;
/// Throws InputError "context: time t does not increase ..." unless t > previous, and
/// "... follows the previous row by d s, expected at least 1e-06 s" unless t - previous >= kMinTimeStep.
void check_time_step(double previous, double t, const std::string& context);
/// Parse whitespace-separated doubles; `expected` < 0 means any count.
std::vector<double> parse_doubles(const std::string& s, const std::string& context,
                                  const std::string& what, int expected = -1);
/// parse_doubles, every number finite.
std::vector<double> parse_finite_doubles(const std::string& s, const std::string& context,
                                         const std::string& what, int expected = -1);
/// A token of a file as an error message quotes it: at most 40 characters, unprintable ones as
/// '?', in single quotes ("'1.2.3'"), so an error never echoes a file's contents.
std::string quote_token(const std::string& token);

/// An error message as one line a user can read: control characters (a newline in a name) as
/// '?', every word longer than 100 bytes cut to its first 30, "..." and its last 60 (a path keeps
/// its file name and line), the whole at most 560
/// bytes, never cut inside a UTF-8 character. A name or path of a bad input can be arbitrarily
/// long; the message's structure (file:line: what, found, expected) stays.
std::string error_line(const std::string& message);

/// The largest file read_file accepts [bytes]: 2 GiB.
constexpr std::uint64_t kMaxInputFileBytes = std::uint64_t{2} << 30;
/// The whole file, or InputError "<path>: cannot open the <what>". Only a regular file of at
/// most kMaxInputFileBytes is read: a directory, FIFO or device is an error naming it (a FIFO
/// is never waited on). A UTF-8 byte-order mark at the start is dropped.
std::string read_file(const std::string& path, const std::string& what = "file");
/// Writes `content` to `path` through a temporary file and a rename, so a
/// crash never leaves a half-written file. An existing `path` must be a writable regular file
/// (check_replaceable: a read-only file is never replaced); it keeps its permission bits.
void write_file_atomic(const std::string& path, const std::string& content);
/// Levenshtein distance, for "did you mean" hints.
int edit_distance(const std::string& a, const std::string& b);
/// A number as a person writes it and a program reads it back exactly: %g with the fewest digits
/// from 10 to 17 that give v again ("0.1", "1000000", "2.5e-07", "nan").
std::string format_number(double v);

/// The candidate nearest to `name`, or "" when none is close.
std::string nearest(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace sprintsim::text
