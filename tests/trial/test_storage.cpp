#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "sprintsim/core/error.hpp"
#include "sprintsim/trial/storage.hpp"
#include "sprintsim/trial/trc.hpp"

using namespace sprintsim;

namespace {
const char* kMot =
    "Coordinates\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\nendheader\n"
    "time\tknee_angle_r\tpelvis_tx\n0.0\t-10\t0.1\n0.01\t-11\t0.2\n0.02\t-12\t0.3\n";
}

TEST_CASE("a .mot reads with its labels, degrees flag and data", "[unit]") {
  const auto t = trial::read_storage_string(kMot, "k.mot");
  CHECK(t.in_degrees);
  REQUIRE(t.labels.size() == 2);
  CHECK(t.column("pelvis_tx")[2] == 0.3);
  CHECK(t.time.size() == 3);
}

TEST_CASE("old-style headers (datacolumns/datarows) read too", "[unit]") {
  const auto t = trial::read_storage_string(
      "grf.mot\ndatacolumns 2\ndatarows 2\nrange 0 1\nendheader\ntime ground_force_vy\n0 1\n1 2\n", "old.mot");
  CHECK_FALSE(t.in_degrees);
  CHECK(t.column("ground_force_vy")[1] == 2);
}

TEST_CASE("a .mot with a missing column gives file, column and nearest name", "[unit]") {
  const auto t = trial::read_storage_string(kMot, "sprint_ik.mot");
  CHECK_THROWS_WITH(t.require("knee_angle_l"), Catch::Contains("sprint_ik.mot: column 'knee_angle_l' missing") &&
                                                   Catch::Contains("nearest: 'knee_angle_r'"));
}

TEST_CASE("non-increasing time is refused with its line", "[unit]") {
  std::string bad = kMot;
  bad.replace(bad.find("0.02\t"), 4, "0.01");
  CHECK_THROWS_WITH(trial::read_storage_string(bad, "t.mot"),
                    Catch::Contains("t.mot:10: time 0.01 does not increase") &&
                        Catch::Contains("expected strictly increasing time"));
}

TEST_CASE("rows of the wrong width and words in data are refused", "[unit]") {
  std::string bad = kMot;
  bad += "0.03\t1\n";
  CHECK_THROWS_WITH(trial::read_storage_string(bad, "w.mot"), Catch::Contains("w.mot:11: row has 2 values, expected 3"));
  std::string word = kMot;
  word.replace(word.find("-11"), 3, "abc");
  CHECK_THROWS_WITH(trial::read_storage_string(word, "x.mot"), Catch::Contains("found 'abc', expected a number"));
  CHECK_THROWS_WITH(trial::read_storage_string("no header\n1 2\n", "h.mot"), Catch::Contains("no 'endheader'"));
}

TEST_CASE("write then read a table returns the same numbers, written atomically", "[unit]") {
  auto t = trial::read_storage_string(kMot, "k.mot");
  const std::string path = "test_storage_roundtrip.mot";
  trial::write_storage(path, t);
  const auto r = trial::read_storage(path);
  CHECK(r.in_degrees);
  CHECK((r.data - t.data).cwiseAbs().maxCoeff() < 1e-9);
  std::ifstream tmp(path + ".tmp-sprintsim");
  CHECK_FALSE(tmp.good());
  std::remove(path.c_str());
}

TEST_CASE(".trc round trip keeps metres and NaN gaps", "[unit]") {
  trial::MarkerData d;
  d.rate = 100;
  d.units = "mm";
  d.names = {"A", "B"};
  d.time = Eigen::Vector2d(0.0, 0.01);
  Eigen::Matrix3Xd X(3, 2);
  X << 1, 2, 3, 4, 5, 6;
  d.frames = {X, X * 2};
  d.frames[1](1, 1) = std::nan("");
  trial::write_trc("rt.trc", d);
  const auto r = trial::read_trc("rt.trc");
  CHECK(r.names == d.names);
  CHECK(r.frames[0](2, 1) == Approx(6.0));
  CHECK(std::isnan(r.frames[1](1, 1)));
  std::remove("rt.trc");
  CHECK_THROWS_WITH(trial::read_trc_string("hello\n", "bad.trc"), Catch::Contains("bad.trc:1: not a .trc file"));
}

TEST_CASE("a non-finite cell or an unknown inDegrees is refused with file, line and column", "[unit]") {
  const std::string mot(kMot);
  for (const char* bad : {"inf", "-inf", "1e999"}) {
    std::string m = mot;
    m.replace(m.find("-11"), 3, bad);
    CHECK_THROWS_WITH(trial::read_storage_string(m, "k.mot"),
                      Catch::Contains("k.mot:9:2: column 'knee_angle_r'") && Catch::Contains("expected a finite number"));
  }
  std::string m = mot;
  m.replace(m.find("0.01\t"), 4, "nan");
  CHECK_THROWS_WITH(trial::read_storage_string(m, "k.mot"), Catch::Contains("k.mot:9:1: column 'time': found 'nan'"));
  m = mot;
  m.replace(m.find("-11"), 3, "nan");  // a missing value: refused where one is needed
  const auto gap = trial::read_storage_string(m, "k.mot");
  CHECK(std::isnan(gap.data(1, 0)));
  CHECK_NOTHROW(trial::check_no_missing(gap, {0, 1}, 0.015, 1.0, "x"));
  CHECK_THROWS_WITH(trial::check_no_missing(gap, {0, 1}, 0.0, 1.0, "inverse dynamics needs it"),
                    Catch::Contains("k.mot:9:2: column 'knee_angle_r' is NaN at time 0.01, expected a number "
                                    "(inverse dynamics needs it)"));
  m = mot;
  m.replace(m.find("inDegrees=yes"), 13, "inDegrees=maybe");
  CHECK_THROWS_WITH(trial::read_storage_string(m, "k.mot"), Catch::Contains("k.mot:5: inDegrees='maybe', expected yes or no"));
  m = mot;
  m.replace(m.find("inDegrees=yes"), 13, "inDegrees=no");
  CHECK_FALSE(trial::read_storage_string(m, "k.mot").in_degrees);
  m = mot;
  m.replace(m.find("inDegrees=yes"), 13, "inDegrees=yes\ninDegrees=no");
  CHECK_THROWS_WITH(trial::read_storage_string(m, "k.mot"),
                    Catch::Contains("k.mot:6: inDegrees=no contradicts inDegrees=yes on line 5, expected one inDegrees line"));
}

namespace {
const char* kTrc =
    "PathFileType\t4\t(X/Y/Z)\tm.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "100\t100\t2\t2\tmm\t100\t1\t2\n"
    "Frame#\tTime\tA\t\t\tB\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0\t1\t2\t3\t4\t5\t6\n"
    "2\t0.01\t1\t2\t3\t\t\t\t\n";
}  // namespace

TEST_CASE(".trc rows must have a cell per coordinate; inf and a bad rate are refused", "[unit]") {
  const std::string trc(kTrc);
  const auto ok = trial::read_trc_string(trc, "m.trc");
  CHECK(std::isnan(ok.frames[1](0, 1)));  // empty cells are gaps; a trailing empty cell is ignored
  CHECK(trial::read_trc_string("\xEF\xBB\xBF" + trc, "bom.trc").names.size() == 2);
  std::string s = trc;
  s.replace(s.find("\t5\t6\n"), 5, "\t5\n");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("m.trc:7: row has 7 tab-separated cells, expected 8"));
  s = trc;
  s.replace(s.find("\t5\t6\n"), 5, "\t5\t6\t7\n");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("m.trc:7: row has 9 tab-separated cells, expected 8"));
  s = trc;
  s.replace(s.find("\t5\t6\n"), 5, "\t5\tinf\n");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("m.trc:7:8: marker 'B': found 'inf'"));
  s = trc;
  s.replace(s.find("\t5\t6\n"), 5, "\t5\tnan\n");
  CHECK(std::isnan(trial::read_trc_string(s, "m.trc").frames[0](2, 1)));  // NaN is a gap, as OpenSim writes one
  s = trc;
  s.replace(s.find("100\t100"), 3, "nan");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("m.trc:3: DataRate: found 'nan'"));
  s = trc;
  s.replace(s.find("100\t100"), 3, "-1");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("expected a rate > 0"));
}

TEST_CASE(".trc headers must agree with the data; marker names are unique; time steps are at least 1 µs", "[unit]") {
  const std::string trc(kTrc);
  std::string s = trc;
  s.replace(s.find("	2	2	mm"), 7, "	3	2	mm");  // NumFrames 3, two rows: a truncated file
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("m.trc:3: NumFrames 3, but the file has 2 frames"));
  s = trc;
  s.replace(s.find("	2	2	mm"), 7, "	2	3	mm");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("m.trc:3: NumMarkers 3, but line 4 names 2 markers"));
  s = trc;
  s.replace(s.find("	B	"), 3, "	A	");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"), Catch::Contains("m.trc:4:6: marker 'A' is named twice"));
  s = trc;
  s.replace(s.find("2	0.01	"), 7, "2	1e-9	");
  CHECK_THROWS_WITH(trial::read_trc_string(s, "m.trc"),
                    Catch::Contains("m.trc:8: time 1e-09 follows the previous row by 1e-09 s, expected a step of at least 1e-06 s"));
}
