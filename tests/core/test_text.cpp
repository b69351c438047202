#include <catch2/catch.hpp>

#include <cmath>

#include "sprintsim/core/error.hpp"
#include "sprintsim/core/text.hpp"

using namespace sprintsim;

TEST_CASE("parse_double names the context and the bad token", "[unit]") {
  CHECK(text::parse_double(" 1.5 ", "f:3", "x") == 1.5);
  try {
    text::parse_double("abc", "f.mot:3", "column 'x'");
    FAIL("no throw");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("f.mot:3: column 'x': found 'abc', expected a number") != std::string::npos);
  }
  CHECK_THROWS_WITH(text::parse_doubles("1 2", "f:1", "range", 3), Catch::Contains("found 2 numbers"));
}

TEST_CASE("nearest suggests close names only", "[unit]") {
  CHECK(text::nearest("knee_angle_rr", {"knee_angle_r", "hip_flexion_r"}) == "knee_angle_r");
  CHECK(text::nearest("zzzzzzzzzzzz", {"a", "b"}).empty());
}

TEST_CASE("format_number writes numbers as people do", "[unit]") {
  CHECK(sprintsim::text::format_number(0.1) == "0.1");
  CHECK(sprintsim::text::format_number(-1) == "-1");
  CHECK(sprintsim::text::format_number(1e6) == "1000000");
  CHECK(sprintsim::text::format_number(2.5e-7) == "2.5e-07");
  CHECK(sprintsim::text::format_number(std::nan("")) == "nan");
  for (const double v : {1.0 / 3, 2.0 / 250 + 0.4, -9.80665, 1e-300})  // read back exactly
    CHECK(std::strtod(sprintsim::text::format_number(v).c_str(), nullptr) == v);
}

TEST_CASE("an error message is one readable line: no control characters, long words and lines cut", "[unit]") {
  CHECK(text::error_line("in/a.xml:3: body 'no\nbody' missing") == "in/a.xml:3: body 'no?body' missing");
  const std::string path = "/tmp/" + std::string(300, 'd') + "/kin.mot:12:";
  const std::string line = text::error_line(path + " column 'x': found 'abc'");
  CHECK(line.find("kin.mot:12:") != std::string::npos);  // a long path keeps its file name and line
  CHECK(line.find("column 'x': found 'abc'") != std::string::npos);
  CHECK(line.size() < 200);
  std::string many;
  for (int k = 0; k < 200; ++k) many += "word ";
  CHECK(text::error_line(many).size() <= 563);
  const std::string accents(200, 'a');
  CHECK(text::error_line("x " + std::string(120, 'a') + "\xC3\xA9" + accents).find("...") != std::string::npos);
}
