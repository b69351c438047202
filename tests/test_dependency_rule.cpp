// The dependency rule of STYLE.md: only model/ includes Simbody (and only in
// its simbody_*.cpp reference files); only nlp/ includes Ipopt; trial/ and
// contact/ know no model.
#include <catch2/catch.hpp>

#include <dirent.h>

#include <fstream>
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
