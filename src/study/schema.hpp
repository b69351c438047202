#pragma once
// The study file's keys as one table (private to src/study/; the public view is
// study::study_keys() in sprintsim/study/study.hpp).
#include <sys/stat.h>

#include <functional>
#include <string>
#include <vector>

#include "sprintsim/study/study.hpp"
#include "toml_reader.hpp"

namespace sprintsim::study {

/// One key: `read` checks a TOML node and stores it into the study (or the [[trial]] being
/// read); `show` gives its value in a study as TOML text — on a default-constructed Study,
/// the key's default. `note` qualifies the default ("(required)", "(the layout's: 0.001)").
struct Field {
  const char* key;
  const char* doc;
  std::function<void(const Reader&, const toml::node&, const std::string& where, Study&, StudyTrial&)> read;
  std::function<std::string(Study&, StudyTrial&)> show;
  const char* note = nullptr;
};

const std::vector<Field>& fields();

/// p relative to dir unless absolute or empty, without "." and "x/.." steps.
std::string resolve_path(const std::string& dir, const std::string& p);
bool file_exists(const std::string& p);

}  // namespace sprintsim::study
