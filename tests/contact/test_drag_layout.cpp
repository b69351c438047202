#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "sprintsim/contact/drag.hpp"
#include "sprintsim/contact/foot_layout.hpp"
#include "sprintsim/core/error.hpp"

using namespace sprintsim;

TEST_CASE("drag matches a hand calculation from Samozino's formula", "[unit]") {
  // Paper's athlete: 72.2 kg, 1.79 m, 10 m/s, still air at 20 °C and 760 mmHg.
  const double bsa = 0.2025 * std::pow(1.79, 0.725) * std::pow(72.2, 0.425);  // Du Bois
  const double A = 0.266 * bsa;
  const double rho = 1.293 * 273.0 / 293.0;
  CHECK(contact::frontal_area(1.79, 72.2) == Approx(A).epsilon(1e-14));
  CHECK(contact::air_density(20, 760) == Approx(rho).epsilon(1e-14));
  const auto d = contact::calc_drag(10.0, 0.0, A, 0.9, rho);
  CHECK(d.force == Approx(-0.5 * rho * A * 0.9 * 100.0).epsilon(1e-14));
  CHECK(d.force == Approx(-27.45).margin(0.05));  // 0.5 · 1.2047 · 0.5064 · 0.9 · 10²
  // Dorn sprinter: 75.9 kg at 9.5 m/s (height not in the data; 1.80 m assumed here).
  const double A2 = contact::frontal_area(1.80, 75.9);
  CHECK(A2 == Approx(0.266 * 0.2025 * std::pow(1.80, 0.725) * std::pow(75.9, 0.425)).epsilon(1e-14));
  CHECK(contact::calc_drag(9.5, 0.0, A2, 0.9, rho).force == Approx(-0.5 * rho * A2 * 0.9 * 9.5 * 9.5).epsilon(1e-14));
  // No drag when the wind blows as fast as the runner; a head wind adds drag.
  CHECK(contact::calc_drag(9.5, 9.5, A2, 0.9, rho).force == 0.0);
  CHECK(contact::calc_drag(9.5, -2.0, A2, 0.9, rho).force < contact::calc_drag(9.5, 0.0, A2, 0.9, rho).force);
  CHECK_THROWS_WITH(contact::frontal_area(17.9, 72.2), Catch::Contains("height 17.9"));
}

TEST_CASE("drag and spring derivatives agree with central differences", "[derivative]") {
  const double A = 0.5, rho = 1.2, Cd = 0.9, h = 1e-6;
  for (double s : {-3.0, 0.7, 5.0, 9.5}) {
    for (double w : {-2.0, 0.0, 1.5}) {
      if (std::abs(s - w) < 0.1) continue;
      const auto d = contact::calc_drag(s, w, A, Cd, rho);
      const auto f = [&](double ss, double ww, double AA, double cc) { return contact::calc_drag(ss, ww, AA, cc, rho).force; };
      CHECK(d.dforce_dspeed == Approx((f(s + h, w, A, Cd) - f(s - h, w, A, Cd)) / (2 * h)).epsilon(1e-7));
      CHECK(d.dforce_dwind == Approx((f(s, w + h, A, Cd) - f(s, w - h, A, Cd)) / (2 * h)).epsilon(1e-7));
      CHECK(d.dforce_darea == Approx((f(s, w, A + h, Cd) - f(s, w, A - h, Cd)) / (2 * h)).epsilon(1e-7));
      CHECK(d.dforce_dcd == Approx((f(s, w, A, Cd + h) - f(s, w, A, Cd - h)) / (2 * h)).epsilon(1e-7));
      const double dp = contact::calc_drag(s + h, w, A, Cd, rho).dforce_dspeed,
                   dm = contact::calc_drag(s - h, w, A, Cd, rho).dforce_dspeed;
      CHECK(d.d2force_dspeed2 == Approx((dp - dm) / (2 * h)).epsilon(1e-6));
    }
  }
  const auto sp = contact::calc_rotational_spring(0.3, 65.0);
  CHECK(sp.tau == Approx(-19.5));
  CHECK(sp.dtau_dq == Approx((contact::calc_rotational_spring(0.3 + h, 65).tau - contact::calc_rotational_spring(0.3 - h, 65).tau) / (2 * h)));
  CHECK(sp.dtau_dk == Approx((contact::calc_rotational_spring(0.3, 65 + h).tau - contact::calc_rotational_spring(0.3, 65 - h).tau) / (2 * h)));
}

TEST_CASE("the default foot layout is valid, and writes and reads back", "[unit]") {
  const auto L = contact::default_foot_layout("r");
  REQUIRE(L.spheres.size() == 6);
  int rear = 0, fore = 0;
  for (const auto& s : L.spheres) {
    rear += s.body == "calcn_r";
    fore += s.body == "toes_r";
  }
  CHECK(rear == 4);
  CHECK(fore == 2);
  CHECK(L.params.radius == 0.02);
  CHECK(L.params.static_friction == 0.95);
  CHECK(L.params.transition_velocity == 0.001);
  CHECK_NOTHROW(contact::check_foot_layout(L));
  CHECK_NOTHROW(contact::check_foot_layout(contact::default_foot_layout("l")));
  contact::write_foot_layout("layout_rt.xml", L);
  const auto R = contact::read_foot_layout("layout_rt.xml");
  REQUIRE(R.spheres.size() == 6);
  for (size_t i = 0; i < 6; ++i) {
    CHECK(R.spheres[i].name == L.spheres[i].name);
    CHECK((R.spheres[i].location - L.spheres[i].location).norm() < 1e-15);
    CHECK((R.spheres[i].upper - L.spheres[i].upper).norm() < 1e-15);
  }
  CHECK(R.stiffness.value == L.stiffness.value);
  CHECK(R.params.friction_smoothing == 0.0);
  // The smooth friction law's ε (eq. 37a) round-trips; a negative one is refused with the file.
  auto Ls = L;
  Ls.params.friction_smoothing = 0.05;
  contact::write_foot_layout("layout_rt.xml", Ls);
  CHECK(contact::read_foot_layout("layout_rt.xml").params.friction_smoothing == 0.05);
  {
    std::ifstream in("layout_rt.xml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("<friction_smoothing>0.05<");
    REQUIRE(at != std::string::npos);
    text.replace(at, 25, "<friction_smoothing>-0.2<");
    std::ofstream("layout_neg.xml") << text;
  }
  CHECK_THROWS_WITH(contact::read_foot_layout("layout_neg.xml"),
                    Catch::Contains("layout_neg.xml") && Catch::Contains("<friction_smoothing> -0.2"));
  std::remove("layout_rt.xml");
  std::remove("layout_neg.xml");
}

TEST_CASE("layout values outside bounds or overlapping boxes are refused by name", "[unit]") {
  auto L = contact::default_foot_layout("r");
  L.spheres[2].location.y() = 0.01;  // above the segment origin
  CHECK_THROWS_WITH(contact::check_foot_layout(L), Catch::Contains("sphere 's3' y = 0.01 m lies outside its bounds [-0.05, 0]"));
  L = contact::default_foot_layout("r");
  L.spheres[3].lower.z() = -0.01;  // s4's box now overlaps s3's
  L.spheres[3].location.z() = 0.0;
  CHECK_THROWS_WITH(contact::check_foot_layout(L), Catch::Contains("spheres 's3' and 's4' overlap"));
  L = contact::default_foot_layout("r");
  L.stiffness.value = 5e7;
  CHECK_THROWS_WITH(contact::check_foot_layout(L), Catch::Contains("stiffness"));
  {
    std::FILE* f = std::fopen("layout_bad.xml", "w");
    std::fputs("<ContactLayout>\n  <Sphere name=\"s1\" body=\"toes_r\">\n    <location>0.1 0</location>\n  </Sphere>\n</ContactLayout>\n", f);
    std::fclose(f);
  }
  CHECK_THROWS_WITH(contact::read_foot_layout("layout_bad.xml"),
                    Catch::Contains("layout_bad.xml:3: <location>: found 2 numbers"));
  std::remove("layout_bad.xml");
  CHECK_THROWS_WITH(contact::read_foot_layout("nope.xml"), Catch::Contains("nope.xml: cannot open"));
}
