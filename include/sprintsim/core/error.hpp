#pragma once
/// Errors raised by sprintsim. `InputError` is for anything a user gave us
/// (files, options, Python arguments): its message names the input, where in
/// it, what was found and what was expected. Broken invariants are
/// `std::logic_error`.
#include <stdexcept>
#include <string>

namespace sprintsim {

class InputError : public std::runtime_error {
public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// "file:line: what" when line > 0, else "file: what".
std::string where(const std::string& file, int line);

[[noreturn]] void throw_input_error(const std::string& file, int line,
                                    const std::string& message);

/// Always-on invariant check (a bug if it fails).
#define SPRINTSIM_ASSERT(cond, msg)                                             \
  do {                                                                          \
    if (!(cond)) throw std::logic_error(std::string("sprintsim internal: ") + (msg)); \
  } while (0)

}  // namespace sprintsim
