#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/output_guard.hpp"
#include "sprintsim/core/text.hpp"

using namespace sprintsim;

namespace {
/// A fresh folder under the test's working directory, removed (with its files) at the end.
struct Folder {
  std::string path;
  explicit Folder(const std::string& name) : path("test_output_guard_" + name) {
    clean();
    ::mkdir(path.c_str(), 0755);
  }
  ~Folder() { clean(); }
  void clean() const { std::filesystem::remove_all(path); }
  std::string file(const std::string& name, const std::string& content) const {
    const std::string f = path + "/" + name;
    std::ofstream(f) << content;
    return f;
  }
};
}  // namespace

TEST_CASE("the output guard knows an input by identity, not by spelling", "[unit]") {
  const Folder d("identity");
  const std::string in = d.file("in.trc", "x\n");
  ::symlink("in.trc", (d.path + "/link.trc").c_str());
  char cwd[4096];
  REQUIRE(::getcwd(cwd, sizeof cwd));
  for (const std::string& out : {d.path + "/../" + d.path + "/./in.trc", std::string(cwd) + "/" + in}) {
    OutputGuard g;
    g.add_input(in, "--markers");
    CHECK_THROWS_WITH(g.check_output(out, "--output"), Catch::Contains("output would overwrite an input file") &&
                                                           Catch::Contains("--markers"));
  }
  {  // a symbolic link is never replaced, whatever it points to
    OutputGuard g;
    g.add_input(in, "--markers");
    CHECK_THROWS_WITH(g.check_output(d.path + "/link.trc", "--output"), Catch::Contains("link.trc: --output is a symbolic link"));
    CHECK_THROWS_WITH(g.check_output(d.path + "/no_folder/x.mot", "--output"),
                      Catch::Contains("x.mot: --output names a file in " + d.path + "/no_folder, which is not a folder"));
  }
  OutputGuard g;
  g.add_input(in, "--markers");
  g.add_input(d.path + "/not_there.mot", "--kinematics");  // ignored: its reader reports it
  CHECK_NOTHROW(g.check_output(d.path + "/new.mot", "--output"));
  CHECK_THROWS_WITH(g.check_output(d.path + "/./new.mot", "--marker-errors"),
                    Catch::Contains("same file as --output"));
  CHECK_NOTHROW(g.check_output("", "--report"));
}

TEST_CASE("a read-only file, a directory or a FIFO is never replaced", "[unit]") {
  const Folder d("replace");
  const std::string ro = d.file("ro.sto", "keep\n");
  ::chmod(ro.c_str(), 0444);
  // Kept also for root, whom access() would let write it.
  CHECK_THROWS_WITH(text::write_file_atomic(ro, "new\n"), Catch::Contains("ro.sto: the file is read-only"));
  CHECK(text::read_file(ro) == "keep\n");
  CHECK_THROWS_WITH(check_replaceable(d.path), Catch::Contains("is a directory"));
  const std::string fifo = d.path + "/fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  CHECK_THROWS_WITH(check_replaceable(fifo), Catch::Contains("is not a regular file"));
  // A replaced file keeps its permission bits.
  const std::string f = d.file("mode.sto", "old\n");
  ::chmod(f.c_str(), 0640);
  text::write_file_atomic(f, "new\n");
  struct stat st {};
  REQUIRE(::stat(f.c_str(), &st) == 0);
  CHECK((st.st_mode & 0777) == 0640);
  CHECK(text::read_file(f) == "new\n");
}

TEST_CASE("read_file reads regular files only, without a byte-order mark", "[unit]") {
  const Folder d("read");
  const std::string fifo = d.path + "/fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  CHECK_THROWS_WITH(text::read_file(fifo, "model file"),
                    Catch::Contains("fifo: is not a regular file") && Catch::Contains("expected the model file"));
  CHECK_THROWS_WITH(text::read_file("/dev/zero", "marker file"), Catch::Contains("/dev/zero: is not a regular file"));
  CHECK_THROWS_WITH(text::read_file(d.path, "study file"), Catch::Contains("is a directory, expected the study file"));
  CHECK_THROWS_WITH(text::read_file(d.path + "/none"), Catch::Contains("none: cannot open the file"));
  CHECK(text::read_file(d.file("bom.txt", "\xEF\xBB\xBFPathFileType\n")) == "PathFileType\n");
  CHECK_THROWS_WITH(check_input_file(fifo, "solution file"), Catch::Contains("expected the solution file"));
  CHECK_NOTHROW(check_input_file(d.path + "/none", "solution file"));
}

TEST_CASE("a name that becomes part of an output path stays one name", "[unit]") {
  CHECK_NOTHROW(check_path_component("sprint_01.v2", "trial.0.name"));
  for (const std::string bad : {"../../x/sprint", "a/b", "..", ".", "", "a\\b", "x..y"})
    CHECK_THROWS_WITH(check_path_component(bad, "s.toml: trial.0.name"),
                      Catch::Contains("s.toml: trial.0.name: '" + bad + "'"));
  // A long name is refused without being echoed.
  const std::string huge(100000, 'a');
  CHECK_THROWS_WITH(check_path_component(huge, "trial.0.name"), Catch::Contains("a name of 100000 characters"));
  try {
    check_path_component(huge, "trial.0.name");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).size() < 200);
  }
}

TEST_CASE("an input inside a folder a command fills is found by identity, at any depth and spelling", "[unit]") {
  Folder f("inside");
  ::mkdir((f.path + "/sub").c_str(), 0755);
  const std::string deep = f.file("sub/model.osim", "x");
  Folder other("outside");
  const std::string out = other.file("model.osim", "x");
  CHECK(is_inside_folder(deep, f.path));
  CHECK(is_inside_folder(deep, f.path + "/sub/../."));
  CHECK(is_inside_folder(std::filesystem::absolute(deep).string(), f.path));
  CHECK_FALSE(is_inside_folder(out, f.path));
  CHECK_FALSE(is_inside_folder(deep, f.path + "/missing"));
  CHECK_THROWS_WITH(check_outside_folder(deep, "model (--model)", f.path, "synth"),
                    Catch::Contains("the model (--model) lies inside the output folder") && Catch::Contains("synth"));
  CHECK_NOTHROW(check_outside_folder(out, "model (--model)", f.path, "synth"));
}

TEST_CASE("parse_finite refuses nan, inf, overflow and magnitudes above 1e9; errors quote one short token", "[unit]") {
  CHECK(text::parse_finite("-1e9", "f:1", "x") == -1e9);
  CHECK_THROWS_WITH(text::parse_finite("1e308", "f:1", "x"),
                    Catch::Contains("f:1: x: found '1e308', expected a number of magnitude at most 1e9"));
  for (const char* bad : {"nan", "NaN", "inf", "-Infinity", "1e999"})
    CHECK_THROWS_WITH(text::parse_finite(bad, "f.mot:3:2", "column 'x'"),
                      Catch::Contains("f.mot:3:2: column 'x': found '") && Catch::Contains("expected a finite number"));
  CHECK_THROWS_WITH(text::parse_finite_doubles("1 nan 2", "f:1", "range"), Catch::Contains("expected a finite number"));
  const std::string long_token(500, 'z');
  try {
    text::parse_double(long_token, "f:1", "x");
    FAIL("no throw");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).size() < 120);
    CHECK(std::string(e.what()).find("zzz...'") != std::string::npos);
  }
  CHECK(text::quote_token("a\x01" "b") == "'a?b'");
}
