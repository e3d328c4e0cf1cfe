/// \file ConfigRoundTripTest.cpp
/// toToml() -> fromToml() gives back the same configuration, bitwise, field by field.
#include "ConfigTestHelpers.hpp"
#include "host/config/Config.hpp"
#include "host/config/ConfigKeys.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

using gavel::host::Config;
using gavel::host::test::field_count;
using gavel::host::test::fieldDifferences;

namespace {

/// Every member away from its default, with doubles that need all 17 digits.
Config everyKeyChanged() {
  Config c = Config::defaults();
  c.run.preset = "ci"; // fromToml starts from ci, then every key overrides it
  c.run.seed = 987654321012LL;
  c.run.backend = "openmp";
  c.run.step_kernel = "resident";
  c.run.resident_teams = 17;
  c.sample.particles = 777;
  c.sample.radius_min = 0.1 + 0.2; // 0.30000000000000004
  c.sample.radius_max = 1.0 / 3.0;
  c.sample.mean_radius = std::nextafter(0.31, 1.0);
  c.sample.aspect_ratio = 1.5e-300 * 1e300;
  c.sample.porosity = 0.123456789012345678;
  c.sample.packing = "loose";
  c.sample.mean_mass_over_stiffness = 30.000000000000004;
  c.contact.normal_stiffness = 1.2345678901234567e8;
  c.contact.tangential_stiffness = 7.0e8;
  c.contact.wall_stiffness = 2.0e9;
  c.contact.friction = 0.4999999999999999;
  c.damping.alpha = 0.07;
  c.damping.alpha_preparation = 0.7;
  c.timestep.safety = 0.9;
  c.timestep.coordination = 4.5;
  c.neighbor.skin = 1.0e-4;
  c.neighbor.capacity = 24;
  c.neighbor.reorder = false;
  c.neighbor.batch_steps = 500;
  c.preparation.confining_stress = 2.5e5;
  c.preparation.initial_scale = 1.75;
  c.preparation.growth_interval = 20;
  c.preparation.growth_fast = 3.0;
  c.preparation.growth_slow = 0.3;
  c.preparation.taps = 3;
  c.preparation.tap_energy = 0.7;
  c.preparation.friction = 0.25;
  c.preparation.friction_start = 0.125;
  c.preparation.calibration_tolerance = 0.002;
  c.preparation.calibration_iterations = 12;
  c.preparation.stress_tolerance = 5.0e-4;
  c.preparation.unbalanced_tolerance = 5.0e-5;
  c.preparation.max_steps = 123456789012LL;
  c.loading.confining_stress = 3.3e5;
  c.loading.strain_rate = 2.4e-9 * 3.0;
  c.loading.halt_factor = 4.0;
  c.loading.resume_factor = 0.1;
  c.loading.until_strain = 0.05;
  c.loading.max_avalanches = 1000;
  c.loading.servo_gain = 0.6;
  c.loading.servo_cap = 0.2;
  c.loading.servo_search = 0.02;
  c.loading.restart_window = 0;
  c.loading.gate_energy = "total";
  c.output.timeseries_interval = 100;
  c.output.relaxation_interval = 1;
  c.output.timeseries_relaxation_interval = 7;
  c.output.traces = {2, 10, 100};
  c.output.trace_stride = 1;
  c.output.trace_before = 0;
  c.output.snapshot_strains = {0.0, 0.1 * 0.1, 0.05};
  c.output.snapshot_intervals = 4;
  c.output.checkpoint_interval = 3600.5;
  c.output.flush_interval = 1.0 / 7.0;
  return c;
}

} // namespace

TEST_CASE("every preset round-trips through toToml/fromToml bitwise, field by field") {
  for (const auto& p : gavel::host::presets()) {
    INFO("preset " << p.name);
    const std::string text = p.config.toToml();
    const Config back = Config::fromToml(text, p.name + ".toml");
    CHECK(fieldDifferences(p.config, back).empty());
    CHECK(gavel::host::differingKeys(p.config, back).empty());
    CHECK(back == p.config);
    CHECK(back.toToml() == text);
  }
}

TEST_CASE("a configuration with every key changed round-trips bitwise") {
  const Config changed = everyKeyChanged();
  // Each member really differs from its default, so the round trip below checks all of them.
  CHECK(fieldDifferences(changed, Config::defaults()).size() == field_count);
  CHECK(gavel::host::differingKeys(changed, Config::defaults()).size() ==
        gavel::host::configKeys().size());
  CHECK(gavel::host::configKeys().size() == field_count);

  const Config back = Config::fromToml(changed.toToml(), "changed.toml");
  CHECK(fieldDifferences(changed, back).empty());
  CHECK(back.preparation.confining_stress.has_value());
  CHECK(back.preparation.friction.has_value());
  CHECK(back.toToml() == changed.toToml());
}

TEST_CASE("toToml writes every key once, each with a unit comment, and resolves sigma_0") {
  const Config c = gavel::host::preset("D5kSc5");
  REQUIRE_FALSE(c.preparation.confining_stress.has_value());
  const std::string text = c.toToml();
  std::istringstream lines(text);
  std::string line, section;
  std::set<std::string> seen;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const std::string key = section + "." + line.substr(0, line.find(' '));
    INFO(line);
    CHECK(seen.insert(key).second);
    const auto* info = gavel::host::findKey(key);
    REQUIRE(info != nullptr);
    CHECK(line.find("# [" + info->unit + "]") != std::string::npos);
  }
  CHECK(seen.size() == gavel::host::configKeys().size());
  CHECK(text.find("confining_stress = 1e5") != std::string::npos);
  CHECK(text.find("(= loading.confining_stress)") != std::string::npos);
  // Resolved in the text: reading it back gives an explicit sigma_0 of the same value.
  const Config back = Config::fromToml(text, "D5kSc5.toml");
  CHECK(back.preparation.confining_stress == 1e5);
}

TEST_CASE("random doubles round-trip through the TOML text bitwise") {
  std::mt19937_64 generator(20240611);
  std::uniform_real_distribution<double> exponent(-12.0, 12.0);
  std::uniform_real_distribution<double> mantissa(1.0, 10.0);
  for (int i = 0; i < 2000; ++i) {
    const double x = mantissa(generator) * std::pow(10.0, exponent(generator));
    const std::string text = gavel::host::formatReal(x, true);
    INFO(text);
    CHECK(std::strtod(text.c_str(), nullptr) == x);
    const Config c =
        Config::fromToml("[contact]\nnormal_stiffness = " + text + "\n", "random.toml");
    CHECK(gavel::host::test::bits(c.contact.normal_stiffness) == gavel::host::test::bits(x));
  }
}

TEST_CASE("a file that names a preset starts from it and overrides only its own keys") {
  const Config c = Config::fromToml("[run]\npreset = \"D2kSc5\"\n[loading]\nuntil_strain = 0.03\n"
                                    "[output]\ntraces = [7]\n",
                                    "override.toml");
  Config expected = gavel::host::preset("D2kSc5");
  expected.loading.until_strain = 0.03;
  expected.output.traces = {7};
  CHECK(fieldDifferences(c, expected).empty());
  CHECK(c.run.preset == "D2kSc5");
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("a file without a preset starts from the defaults") {
  const Config c = Config::fromToml("[sample]\nparticles = 300\nporosity = 0.17\n"
                                    "[loading]\nconfining_stress = 1e5\nstrain_rate = 1e-6\n"
                                    "until_strain = 0.01\n",
                                    "plain.toml");
  Config expected = Config::defaults();
  expected.sample.particles = 300;
  expected.sample.porosity = 0.17;
  expected.loading.confining_stress = 1e5;
  expected.loading.strain_rate = 1e-6;
  expected.loading.until_strain = 0.01;
  CHECK(fieldDifferences(c, expected).empty());
  CHECK(c.run.preset.empty());
  CHECK(c.calibratesFriction());
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("load() takes a preset name or a TOML file") {
  CHECK(fieldDifferences(Config::load("ci"), gavel::host::preset("ci")).empty());

  const auto path = std::filesystem::temp_directory_path() /
                    ("gavel_config_test_" + std::to_string(std::random_device{}()) + ".toml");
  {
    std::ofstream out(path);
    out << "[run]\npreset = \"demo\"\nseed = 42\n";
  }
  const Config c = Config::load(path.string());
  std::filesystem::remove(path);
  Config expected = gavel::host::preset("demo");
  expected.run.seed = 42;
  CHECK(fieldDifferences(c, expected).empty());

  // A file that has been written by toToml loads back to the same configuration.
  const auto stored = std::filesystem::temp_directory_path() /
                      ("gavel_config_stored_" + std::to_string(std::random_device{}()) + ".toml");
  {
    std::ofstream out(stored);
    out << gavel::host::preset("L5kSc5").toToml();
  }
  const Config reloaded = Config::load(stored.string());
  std::filesystem::remove(stored);
  CHECK(fieldDifferences(reloaded, gavel::host::preset("L5kSc5")).empty());
}
