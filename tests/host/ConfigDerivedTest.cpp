/// \file ConfigDerivedTest.cpp
/// Derived quantities against hand-computed values (docs/method.md sections 0, 4.3, 5.2 and 8.1).
#include "host/config/Config.hpp"
#include <catch2/catch.hpp>
#include <cmath>

using Catch::Matchers::WithinRel;
using gavel::host::Config;

namespace {
constexpr double pi = 3.14159265358979323846;
}

TEST_CASE("D5kSc5: <r^2>, box, placement fraction (docs/method.md sections 0 and 5.2)") {
  const Config c = gavel::host::preset("D5kSc5");
  // <r^2> = (1.2e-3^3 - 0.8e-3^3) / (3 * 0.4e-3) = 1.216e-9 / 1.2e-3 = 1.01333e-6 m^2
  CHECK_THAT(c.meanSquareRadius(), WithinRel(1.216e-9 / 1.2e-3, 1e-12));
  // A = 6374 pi 1.01333e-6 / (1 - 0.159) = 0.0241275 m^2
  CHECK_THAT(c.boxArea(), WithinRel(6374 * pi * (1.216e-9 / 1.2e-3) / 0.841, 1e-12));
  // w = 109.8 mm, h = 219.7 mm (docs/method.md section 0)
  CHECK(std::round(c.boxWidth() * 1e4) / 10 == 109.8);
  CHECK(std::round(c.boxHeight() * 1e4) / 10 == 219.7);
  CHECK_THAT(c.boxHeight() / c.boxWidth(), WithinRel(2.0, 1e-15));
  // (1 - 0.159) / 1.5^2 = 0.373778
  CHECK_THAT(c.placementSolidFraction(), WithinRel(0.841 / 2.25, 1e-15));
}

TEST_CASE("box of D20kSc5 and D2kSc5 (docs/method.md section 0)") {
  // w = 192 mm, h = 384 mm; w = 55 mm, h = 110 mm
  const Config d20 = gavel::host::preset("D20kSc5");
  CHECK(std::round(d20.boxWidth() * 1e3) == 192);
  CHECK(std::round(d20.boxHeight() * 1e3) == 384);
  const Config d2 = gavel::host::preset("D2kSc5");
  CHECK(std::round(d2.boxWidth() * 1e3) == 55);
  CHECK(std::round(d2.boxHeight() * 1e3) == 110);
}

TEST_CASE("density scaling: <m>, rho_s, S (docs/method.md section 4.3)") {
  const Config c = gavel::host::preset("D5kSc5");
  // <m> = 6.25 s^2 * 1e9 N/m = 6.25e9 kg
  CHECK_THAT(c.meanMass(), WithinRel(6.25e9, 1e-15));
  // rho_s = 6.25e9 / (pi * 1.01333e-6) = 1.963e15 kg/m^2
  CHECK_THAT(c.solidDensity(), WithinRel(6.25e9 / (pi * 1.0133333333333333e-6), 1e-12));
  CHECK(std::round(c.solidDensity() / 1e12) == 1963);
  // S = 2.4e-9 * sqrt(6.25) = 6.0e-9
  CHECK_THAT(c.scaledStrainRate(), WithinRel(6.0e-9, 1e-14));
  // D5kFc7: 7.0e-9 * 2.5 = 1.75e-8; a "fast" variant <m>/k_n = 30 gives 7e-9 sqrt(30)
  Config f = gavel::host::preset("D5kFc7");
  CHECK_THAT(f.scaledStrainRate(), WithinRel(1.75e-8, 1e-14));
  f.set("sample.mean_mass_over_stiffness=30");
  CHECK_THAT(f.scaledStrainRate(), WithinRel(7.0e-9 * std::sqrt(30.0), 1e-14));
  CHECK_THAT(f.meanMass(), WithinRel(3.0e10, 1e-15));
}

TEST_CASE("K_D at the start of loading (docs/method.md section 8.1)") {
  const Config c = gavel::host::preset("D5kSc5");
  // (1/6) N <m> (h eps_dot)^2 with h = 0.219675 m: 6374 * 6.25e9 / 6 * (0.219675 * 2.4e-9)^2
  const double h = std::sqrt(2.0 * 6374 * pi * (1.216e-9 / 1.2e-3) / 0.841);
  CHECK_THAT(c.boxHeight(), WithinRel(h, 1e-12));
  CHECK_THAT(c.referenceKineticEnergy(),
             WithinRel(6374.0 * 6.25e9 / 6.0 * (h * 2.4e-9) * (h * 2.4e-9), 1e-12));
  CHECK_THAT(c.referenceKineticEnergy(), WithinRel(1.8455e-6, 1e-4));
}

TEST_CASE("<r^2> for equal radii and for a mean radius away from the midpoint") {
  Config c = gavel::host::preset("ci");
  c.set("sample.radius_min=1e-3");
  c.set("sample.radius_max=1e-3");
  CHECK(c.meanSquareRadius() == 1e-3 * 1e-3);
  // Uniform on [0.8, 1.2] mm rescaled to <r> = 1.1 mm: 1.1^2 * 1.01333e-6
  c = gavel::host::preset("ci");
  c.set("sample.mean_radius=1.1e-3");
  CHECK_THAT(c.meanSquareRadius(), WithinRel(1.21 * (1.216e-9 / 1.2e-3), 1e-12));
}

TEST_CASE("sigma_0 follows sigma_x unless given") {
  Config c = gavel::host::preset("D5kFc7");
  CHECK(c.preparationConfiningStress() == 1e7);
  c.preparation.confining_stress = 2e6;
  CHECK(c.preparationConfiningStress() == 2e6);
}

TEST_CASE("snapshot schedule: every until_strain / n, or the strains listed") {
  Config c = gavel::host::preset("ci");
  c.set("loading.until_strain=0.003");
  // the default n = 10: eps_y = 0, 3e-4, 6e-4, ..., 3e-3 (11 snapshots, the last exactly u)
  const auto every_tenth = c.snapshotStrains();
  REQUIRE(every_tenth.size() == 11);
  for (int k = 0; k < 10; ++k) CHECK(every_tenth[k] == 0.003 * k / 10.0);
  CHECK(every_tenth[10] == 0.003);
  c.set("output.snapshot_intervals=3"); // 0, 1e-3, 2e-3, 3e-3
  const auto thirds = c.snapshotStrains();
  REQUIRE(thirds.size() == 4);
  CHECK(thirds[1] == 0.003 / 3.0);
  CHECK(thirds[3] == 0.003);
  c.set("output.snapshot_intervals=0");
  CHECK(c.snapshotStrains().empty());
  // a list replaces the schedule, whatever n is
  c.set("output.snapshot_intervals=10");
  c.set("output.snapshot_strains=[0.001, 0.0025]");
  CHECK(c.snapshotStrains() == std::vector<double>{0.001, 0.0025});
}
