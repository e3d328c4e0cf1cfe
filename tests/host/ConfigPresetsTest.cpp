/// \file ConfigPresetsTest.cpp
/// The built-in presets: the paper's Table I (docs/method.md section 0; the rows written out
/// again here from the paper's table), demo and ci; `gavel presets`.
#include "ConfigTestHelpers.hpp"
#include "host/config/Config.hpp"
#include <catch2/catch.hpp>
#include <string>
#include <vector>

using gavel::host::Config;

namespace {

struct TableRow {
  std::string name;
  long long particles;
  double sigma_x;  // [N/m]
  double rate;     // [1/s]
  double porosity; // [1]
  std::string packing;
};

// docs/method.md section 0, Table I of the paper.
const std::vector<TableRow> table_one = {
    {"D20kSc5", 19520, 1e5, 2.3e-9, 0.156, "dense"},
    {"L20kSc5", 19353, 1e5, 2.3e-9, 0.190, "loose"},
    {"D5kSc5", 6374, 1e5, 2.4e-9, 0.159, "dense"},
    {"L5kSc5", 5504, 1e5, 2.4e-9, 0.192, "loose"},
    {"D2kSc5", 1593, 1e5, 1.3e-9, 0.165, "dense"},
    {"D5kSc6", 6374, 1e6, 2.4e-9, 0.154, "dense"},
    {"D5kFc5", 6374, 1e5, 7.0e-9, 0.159, "dense"},
    {"D5kFc6", 6374, 1e6, 7.0e-9, 0.154, "dense"},
    {"D5kFc7", 6374, 1e7, 7.0e-9, 0.120, "dense"},
};

} // namespace

TEST_CASE("the presets: Table I in order, the N = 1593 series and L2kFc5, demo and ci") {
  CHECK(gavel::host::presetNames() ==
        std::vector<std::string>{"D20kSc5", "L20kSc5", "D5kSc5", "L5kSc5", "D2kSc5", "D5kSc6",
                                 "D5kFc5", "D5kFc6", "D5kFc7", "D2kFc5", "D2kFc6", "D2kFc7",
                                 "L2kFc5", "demo", "ci"});
  for (const auto& p : gavel::host::presets()) {
    INFO(p.name);
    CHECK(gavel::host::isPreset(p.name));
    CHECK(p.config.run.preset == p.name);
    CHECK_FALSE(p.description.empty());
    CHECK(p.description.find('\n') == std::string::npos);
    CHECK_NOTHROW(p.config.validate());
  }
  CHECK_FALSE(gavel::host::isPreset("d5ksc5"));
}

TEST_CASE("Table I presets carry the paper's N, sigma_x, rate, porosity and packing") {
  for (const auto& row : table_one) {
    INFO(row.name);
    const Config c = gavel::host::preset(row.name);
    CHECK(c.sample.particles == row.particles);
    CHECK(c.loading.confining_stress == row.sigma_x);
    CHECK(c.preparationConfiningStress() == row.sigma_x);
    CHECK(c.loading.strain_rate == row.rate);
    CHECK(c.sample.porosity == row.porosity);
    CHECK(c.sample.packing == row.packing);
    CHECK(c.loading.until_strain == 0.1);
    CHECK(c.calibratesFriction());
    CHECK(c.preparation.friction_start == (row.packing == "dense" ? 0.0 : 0.6));
    // dense samples are tapped after the frictionless inflation (docs/method-notes.md)
    CHECK(c.preparation.taps == (row.packing == "dense" ? 10 : 0));
    // Everything else is the default of Config::defaults().
    Config expected = Config::defaults();
    expected.run.preset = row.name;
    expected.sample.particles = row.particles;
    expected.sample.porosity = row.porosity;
    expected.sample.packing = row.packing;
    expected.loading.confining_stress = row.sigma_x;
    expected.loading.strain_rate = row.rate;
    expected.loading.until_strain = 0.1;
    expected.preparation.friction_start = row.packing == "dense" ? 0.0 : 0.6;
    expected.preparation.taps = row.packing == "dense" ? 10 : 0;
    CHECK(gavel::host::test::fieldDifferences(c, expected).empty());
  }
}

TEST_CASE("the N = 1593 pressure series: D2kSc5's sample at D5kFc5/6/7's rate and stresses") {
  const Config base = gavel::host::preset("D2kSc5");
  for (const char* suffix : {"5", "6", "7"}) {
    const Config ours = gavel::host::preset(std::string("D2kFc") + suffix);
    const Config paper = gavel::host::preset(std::string("D5kFc") + suffix);
    INFO(suffix);
    CHECK(ours.sample.particles == base.sample.particles);
    CHECK(ours.sample.packing == base.sample.packing);
    CHECK(ours.preparation.taps == base.preparation.taps);
    CHECK(ours.calibratesFriction());
    CHECK(ours.run.seed == base.run.seed);
    CHECK(ours.loading.strain_rate == paper.loading.strain_rate);
    CHECK(ours.loading.confining_stress == paper.loading.confining_stress);
    CHECK(ours.loading.until_strain == paper.loading.until_strain);
    // D2kSc5's target shifted by the D5kFc series' fall of porosity with sigma_x
    CHECK(ours.sample.porosity ==
          Approx(base.sample.porosity + paper.sample.porosity - 0.159).margin(1e-12));
    // labelled as ours wherever the presets are listed
    CHECK(gavel::host::preset(std::string("D2kFc") + suffix).run.preset ==
          std::string("D2kFc") + suffix);
  }
  for (const auto& p : gavel::host::presets())
    if (p.name.rfind("D2kFc", 0) == 0) CHECK(p.description.rfind("not in the paper", 0) == 0);
}

TEST_CASE("demo and ci presets: valid, no calibration, slow enough for the servo") {
  for (const char* name : {"demo", "ci"}) {
    const Config c = gavel::host::preset(name);
    INFO(name);
    CHECK_NOTHROW(c.validate());
    CHECK(c.loading.confining_stress == 1e5);
    CHECK(c.sample.packing == "dense");
    // a fixed compaction friction: no calibration trials, so the run starts in seconds
    REQUIRE_FALSE(c.calibratesFriction());
    // the proportional servo lags the dilating sample by an error proportional to S; measured
    // 9e-4 at S = 5e-8 with N = 200 (gavel run ci --set loading.strain_rate=2e-8)
    CHECK(c.scaledStrainRate() <= 5.0e-8);
  }
  CHECK(gavel::host::preset("ci").sample.particles < gavel::host::preset("demo").sample.particles);
}

TEST_CASE("the presets table lists every preset with N, sigma_x, rate, phi_0, packing, S") {
  const std::string table = gavel::host::formatPresetTable();
  INFO(table);
  for (const auto& p : gavel::host::presets()) {
    CHECK(table.find(p.name) != std::string::npos);
    CHECK(table.find(p.description) != std::string::npos);
  }
  // D5kSc5: S = 2.4e-9 * sqrt(6.25) = 6e-9.
  const auto line_start = table.find("D5kSc5 ");
  REQUIRE(line_start != std::string::npos);
  const std::string line = table.substr(line_start, table.find('\n', line_start) - line_start);
  for (const char* cell : {"6374", "1e5", "2.4e-9", "0.159", "dense", "6e-9"})
    CHECK(line.find(cell) != std::string::npos);
  CHECK(table.find("S = strain_rate * sqrt(<m>/k_n)") != std::string::npos);
}
