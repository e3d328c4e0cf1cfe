/// \file ConfigSetTest.cpp
/// `--set key=value` for every value type, and its errors.
#include "ConfigTestHelpers.hpp"
#include "host/config/Config.hpp"
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

using gavel::host::Config;
using gavel::host::test::bits;
using gavel::host::test::errorOf;
using gavel::host::test::fieldDifferences;

namespace {

Config ci() {
  return gavel::host::preset("ci");
}

/// The one member a --set changes, and nothing else.
void checkOnlyChanged(const Config& before, const Config& after, const std::string& key) {
  const auto changed = fieldDifferences(before, after);
  REQUIRE(changed.size() == 1);
  CHECK(changed[0] == key);
}

} // namespace

TEST_CASE("set() with --set parses a real") {
  Config c = ci();
  c.set("loading.strain_rate=2.5e-9");
  CHECK(bits(c.loading.strain_rate) == bits(2.5e-9));
  checkOnlyChanged(ci(), c, "loading.strain_rate");

  c.set("loading.confining_stress=100000"); // an integer literal for a real key
  CHECK(c.loading.confining_stress == 1.0e5);
  c.set("contact.friction=.45"); // not TOML, but a number a command line may carry
  CHECK(bits(c.contact.friction) == bits(0.45));
  c.set("  loading.halt_factor =  4.5  ");
  CHECK(c.loading.halt_factor == 4.5);
  c.set("sample.radius_min=0.30000000000000004");
  CHECK(bits(c.sample.radius_min) == bits(0.1 + 0.2));
}

TEST_CASE("set() with --set parses an integer") {
  Config c = ci();
  c.set("sample.particles=1234");
  CHECK(c.sample.particles == 1234);
  checkOnlyChanged(ci(), c, "sample.particles");
  c.set("preparation.max_steps=1_000_000_000_000");
  CHECK(c.preparation.max_steps == 1000000000000LL);
  c.set("neighbor.capacity=32");
  CHECK(c.neighbor.capacity == 32);
}

TEST_CASE("set() with --set parses a bool") {
  Config c = ci();
  c.set("neighbor.reorder=false");
  CHECK_FALSE(c.neighbor.reorder);
  checkOnlyChanged(ci(), c, "neighbor.reorder");
  c.set("neighbor.reorder=true");
  CHECK(c.neighbor.reorder);
}

TEST_CASE("set() with --set parses a string, quoted or not") {
  Config c = ci();
  c.set("run.backend=cuda");
  CHECK(c.run.backend == "cuda");
  checkOnlyChanged(ci(), c, "run.backend");
  c.set("run.backend=\"serial\"");
  CHECK(c.run.backend == "serial");
  c.set("sample.packing='loose'");
  CHECK(c.sample.packing == "loose");
}

TEST_CASE("set() with --set parses arrays") {
  Config c = ci();
  c.set("output.traces=[0, 5, 7]");
  CHECK(c.output.traces == std::vector<std::int64_t>{0, 5, 7});
  checkOnlyChanged(ci(), c, "output.traces");
  c.set("output.traces=3");
  CHECK(c.output.traces == std::vector<std::int64_t>{3});
  c.set("output.traces=1,2");
  CHECK(c.output.traces == std::vector<std::int64_t>{1, 2});
  c.set("output.traces=[]");
  CHECK(c.output.traces.empty());
  c.set("output.snapshot_strains=[0, 0.001, 0.005]");
  REQUIRE(c.output.snapshot_strains.size() == 3);
  CHECK(c.output.snapshot_strains[0] == 0.0);
  CHECK(bits(c.output.snapshot_strains[1]) == bits(0.001));
  CHECK(bits(c.output.snapshot_strains[2]) == bits(0.005));
}

TEST_CASE("set() with --set parses the compaction friction: a number or calibrate") {
  Config c = ci();
  REQUIRE_FALSE(c.calibratesFriction());
  c.set("preparation.friction=calibrate");
  CHECK(c.calibratesFriction());
  c.set("preparation.friction=0.25");
  REQUIRE(c.preparation.friction.has_value());
  CHECK(*c.preparation.friction == 0.25);
  c.set("preparation.friction=\"calibrate\"");
  CHECK(c.calibratesFriction());
  c.set("preparation.friction=0");
  CHECK(*c.preparation.friction == 0.0);
}

TEST_CASE("set() with --set of preparation.confining_stress detaches sigma_0 from sigma_x") {
  Config c = ci();
  CHECK(c.preparationConfiningStress() == c.loading.confining_stress);
  c.set("loading.confining_stress=2e5");
  CHECK(c.preparationConfiningStress() == 2.0e5); // follows sigma_x while not given
  c.set("preparation.confining_stress=5e4");
  c.set("loading.confining_stress=3e5");
  CHECK(c.preparationConfiningStress() == 5.0e4);
}

TEST_CASE(
    "set() with --set errors: unknown key with a suggestion, no '=', run.preset, wrong types") {
  Config c = ci();
  CHECK(errorOf([&] { c.set("loading.strain_rat=1e-9"); }) ==
        "gavel::Config: unknown key 'loading.strain_rat' in --set loading.strain_rat=1e-9 (did "
        "you mean 'loading.strain_rate'?)");
  CHECK(errorOf([&] { c.set("friction=0.3"); }) ==
        "gavel::Config: unknown key 'friction' in --set friction=0.3 (did you mean "
        "'contact.friction' or 'preparation.friction'?)");
  CHECK(errorOf([&] { c.set("nonsense.entirely_unrelated=1"); }) ==
        "gavel::Config: unknown key 'nonsense.entirely_unrelated' in --set "
        "nonsense.entirely_unrelated=1");
  CHECK(errorOf([&] { c.set("sample.particles"); }) ==
        "gavel::Config: --set expects key=value, got \"sample.particles\"");
  CHECK(errorOf([&] { c.set("run.preset=D5kSc5"); }).find("key 'run.preset' cannot be set") !=
        std::string::npos);

  CHECK(errorOf([&] { c.set("sample.particles=abc"); }) ==
        "gavel::Config: key 'sample.particles' must be an integer >= 2, got \"abc\" (in --set "
        "sample.particles=abc)");
  CHECK(errorOf([&] { c.set("sample.particles=2.5"); }) ==
        "gavel::Config: key 'sample.particles' must be an integer >= 2, got 2.5 (in --set "
        "sample.particles=2.5)");
  CHECK(errorOf([&] { c.set("sample.particles=3000000000"); }) ==
        "gavel::Config: key 'sample.particles' must be an integer >= 2 and <= 2147483647, got "
        "3000000000 (in --set sample.particles=3000000000)");
  CHECK(errorOf([&] { c.set("neighbor.reorder=1"); }) ==
        "gavel::Config: key 'neighbor.reorder' must be true or false, got 1 (in --set "
        "neighbor.reorder=1)");
  CHECK(errorOf([&] { c.set("loading.strain_rate=fast"); }) ==
        "gavel::Config: key 'loading.strain_rate' must be a number > 0, got \"fast\" (in --set "
        "loading.strain_rate=fast)");
  CHECK(errorOf([&] { c.set("run.backend=hip"); }) ==
        "gavel::Config: key 'run.backend' must be one of \"default\", \"serial\", \"openmp\", "
        "\"cuda\", got \"hip\" (in --set run.backend=hip)");
  CHECK(errorOf([&] { c.set("output.traces=[0, 1.5]"); }) ==
        "gavel::Config: key 'output.traces' must be an array of increasing integers >= 0, got "
        "[0, 1.5] (in --set output.traces=[0, 1.5])");
  CHECK(errorOf([&] { c.set("output.traces=[3, 1]"); }) ==
        "gavel::Config: key 'output.traces' must be an array of increasing integers >= 0, got "
        "[3, 1] (in --set output.traces=[3, 1])");
  CHECK(errorOf([&] { c.set("preparation.friction=calibrated"); }) ==
        "gavel::Config: key 'preparation.friction' must be a number >= 0 or \"calibrate\", got "
        "\"calibrated\" (in --set preparation.friction=calibrated)");
  CHECK(errorOf([&] { c.set("contact.friction=nan"); }) ==
        "gavel::Config: key 'contact.friction' must be a number >= 0, got nan (in --set "
        "contact.friction=nan)");
  CHECK(errorOf([&] { c.set("contact.normal_stiffness=inf"); }) ==
        "gavel::Config: key 'contact.normal_stiffness' must be a number > 0, got inf (in --set "
        "contact.normal_stiffness=inf)");
  // A failed --set leaves the configuration as it was.
  CHECK(fieldDifferences(c, ci()).empty());
}
