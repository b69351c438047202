#include "sprintsim/core/error.hpp"

namespace sprintsim {

std::string where(const std::string& file, int line) {
  if (line > 0) return file + ":" + std::to_string(line);
  return file;
}

void throw_input_error(const std::string& file, int line, const std::string& message) {
  throw InputError(where(file, line) + ": " + message);
}

}  // namespace sprintsim
