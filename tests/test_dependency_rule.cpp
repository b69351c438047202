// The dependency rule of STYLE.md: only model/ includes Simbody (and only in
// its simbody_*.cpp reference files); only nlp/ includes Ipopt; every area
// includes only the areas below it (the arrows of README.md's layout).
#include <catch2/catch.hpp>

#include <dirent.h>

#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "support/support.hpp"

namespace {
void list(const std::string& dir, std::vector<std::string>& out) {
  DIR* d = opendir(dir.c_str());
  if (!d) return;
  while (dirent* e = readdir(d)) {
    const std::string n = e->d_name;
    if (n == "." || n == "..") continue;
    const std::string p = dir + "/" + n;
    if (e->d_type == DT_DIR) list(p, out);
    else if (n.size() > 4 && (n.substr(n.size() - 4) == ".cpp" || n.substr(n.size() - 4) == ".hpp")) out.push_back(p);
  }
  closedir(d);
}
std::vector<std::string> includes(const std::string& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("#include", 0) == 0) out.push_back(line);
  return out;
}
}  // namespace

TEST_CASE("include lines respect the dependency rule", "[unit]") {
  std::vector<std::string> files;
  for (const char* d : {"src", "include", "apps", "bindings"}) list(sprintsim::test::source_path(d), files);
  REQUIRE(files.size() > 20);
  for (const auto& f : files) {
    for (const auto& inc : includes(f)) {
      const bool simbody = inc.find("Simbody.h") != std::string::npos || inc.find("SimTK") != std::string::npos;
      if (simbody) CHECK(f.find("src/model/simbody_") != std::string::npos);
      if (inc.find("IpTNLP") != std::string::npos) CHECK(f.find("/nlp/") != std::string::npos);
      if (f.find("/trial/") != std::string::npos) CHECK(inc.find("sprintsim/model/") == std::string::npos);
      if (f.find("/contact/") != std::string::npos) {
        CHECK(inc.find("sprintsim/model/") == std::string::npos);
        CHECK(inc.find("sprintsim/trial/") == std::string::npos);
      }
    }
  }
}

namespace {
/// The area of a path under src/ or include/sprintsim/ ("" elsewhere).
std::string area_of(const std::string& file) {
  for (const std::string root : {"/src/", "/include/sprintsim/"}) {
    const auto p = file.find(root);
    if (p == std::string::npos) continue;
    const auto b = p + root.size(), e = file.find('/', b);
    if (e != std::string::npos) return file.substr(b, e - b);
  }
  return "";
}
}  // namespace

TEST_CASE("every area includes only the areas its arrows allow", "[unit]") {
  // area -> the areas it may include (besides itself)
  const std::map<std::string, std::set<std::string>> allowed = {
      {"core", {}},
      {"model", {"core"}},
      {"muscle", {"core"}},
      {"contact", {"core"}},
      {"trial", {"core"}},
      {"transcription", {"core"}},
      {"nlp", {"core"}},
      {"effects", {"core", "contact", "model"}},
      {"problem", {"core", "model", "muscle", "contact", "effects", "nlp", "transcription"}},
      {"preprocess", {"core", "model", "muscle", "trial", "problem"}},
      {"analysis", {"core", "model", "muscle", "contact", "effects", "trial", "nlp", "problem", "preprocess"}},
      {"study", {"core", "model", "muscle", "contact", "effects", "trial", "nlp", "problem", "preprocess", "analysis"}},
      {"synth", {"core", "model", "muscle", "contact", "effects", "trial", "nlp", "problem", "preprocess", "analysis", "study"}},
      {"diagnosis", {"core", "model", "muscle", "contact", "effects", "trial", "nlp", "problem", "preprocess", "analysis", "study"}},
  };
  std::vector<std::string> files;
  for (const char* d : {"src", "include"}) list(sprintsim::test::source_path(d), files);
  int checked = 0;
  for (const auto& f : files) {
    const std::string area = area_of(f);
    INFO(f);
    REQUIRE(allowed.count(area) == 1);  // a new area is added to this table with its arrows
    for (const auto& inc : includes(f)) {
      const auto p = inc.find("\"sprintsim/");
      if (p == std::string::npos) continue;
      const auto b = p + 11, e = inc.find('/', b);
      const std::string to = inc.substr(b, e - b);
      INFO(inc);
      CHECK((to == area || allowed.at(area).count(to) == 1));
      ++checked;
    }
  }
  CHECK(checked > 100);
}
