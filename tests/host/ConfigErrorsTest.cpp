/// \file ConfigErrorsTest.cpp
/// Bad input stops the run before it starts, with a message that names the key, the value and
/// what was expected: unknown keys, wrong types, out-of-range values (every bounded key),
/// inconsistent values, unknown presets, unreadable files, malformed TOML.
#include "ConfigTestHelpers.hpp"
#include "host/config/Config.hpp"
#include "host/config/ConfigKeys.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>

using gavel::host::Config;
using gavel::host::KeyInfo;
using gavel::host::KeyKind;
using gavel::host::test::errorOf;

namespace {

Config ci() {
  return gavel::host::preset("ci");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

const std::string all_presets = "D20kSc5, L20kSc5, D5kSc5, L5kSc5, D2kSc5, D5kSc6, D5kFc5, D5kFc6, "
                                "D5kFc7, D2kFc5, D2kFc6, D2kFc7, L2kFc5, "
                                "demo, ci";

/// A value just outside the key's lower or upper bound, as --set text.
std::string outside(const KeyInfo& info, bool lower) {
  const auto& bound = lower ? *info.lower : *info.upper;
  const bool integer = info.kind == KeyKind::Integer || info.kind == KeyKind::IntegerList;
  std::string text;
  if (integer) {
    const auto v = static_cast<long long>(bound.value);
    text = std::to_string(bound.inclusive ? (lower ? v - 1 : v + 1) : v);
  } else {
    const double step = 0.5 * std::max(1.0, std::fabs(bound.value));
    text = gavel::host::formatReal(
        bound.inclusive ? (lower ? bound.value - step : bound.value + step) : bound.value, true);
  }
  if (info.kind == KeyKind::IntegerList || info.kind == KeyKind::RealList) return "[" + text + "]";
  return text;
}

/// The bound itself when it is allowed, as --set text.
std::string onBound(const KeyInfo& info, bool lower) {
  const auto& bound = lower ? *info.lower : *info.upper;
  const bool integer = info.kind == KeyKind::Integer || info.kind == KeyKind::IntegerList;
  std::string text = integer ? std::to_string(static_cast<long long>(bound.value))
                             : gavel::host::formatReal(bound.value, true);
  if (info.kind == KeyKind::IntegerList || info.kind == KeyKind::RealList) return "[" + text + "]";
  return text;
}

} // namespace

TEST_CASE("every bounded key rejects a value just outside each bound (table-driven)") {
  int tested = 0;
  for (const auto& info : gavel::host::configKeys()) {
    for (const bool lower : {true, false}) {
      if (lower ? !info.lower : !info.upper) continue;
      const std::string value = outside(info, lower);
      INFO(info.key << " = " << value);
      // By --set
      Config c = ci();
      const std::string via_set = errorOf([&] { c.set(info.key + "=" + value); });
      CHECK(contains(via_set, "gavel::Config: key '" + info.key + "' must be " +
                                  info.expectation() + ", got " + value));
      CHECK(contains(via_set, "(in --set " + info.key + "=" + value + ")"));
      // In a file
      const bool in_run = info.section() == "run";
      const std::string toml = "[run]\npreset = \"ci\"\n" +
                               (in_run ? "" : "[" + info.section() + "]\n") + info.name() + " = " +
                               value + "\n";
      const std::string via_file = errorOf([&] { Config::fromToml(toml, "bad.toml"); });
      CHECK(contains(via_file, "key '" + info.key + "' must be " + info.expectation() + ", got " +
                                   value + " (in file bad.toml, line " + (in_run ? "3" : "4") +
                                   ")"));
      // The bound itself, where allowed, passes the key's own check.
      if ((lower ? info.lower : info.upper)->inclusive) {
        Config d = ci();
        CHECK_NOTHROW(d.set(info.key + "=" + onBound(info, lower)));
      }
      ++tested;
    }
  }
  CHECK(tested >= 50); // every key of the schema but the unbounded ones
}

TEST_CASE("validate() checks each key's range on a programmatically built configuration") {
  Config c = ci();
  c.damping.alpha = 1.0;
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'damping.alpha' must be a number in [0, 1), got 1.0");
  c = ci();
  c.output.snapshot_strains = {0.005, 0.001};
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'output.snapshot_strains' must be an array of increasing numbers "
        ">= 0, got [0.005, 0.001]");
  c = ci();
  c.run.backend = "CUDA";
  CHECK(contains(errorOf([&] { c.validate(); }), "key 'run.backend' must be one of"));
  CHECK(errorOf([&] { c.set("run.step_kernel=fused"); }) ==
        "gavel::Config: key 'run.step_kernel' must be one of \"auto\", \"launches\", "
        "\"resident\", got \"fused\" (in --set run.step_kernel=fused)");
}

TEST_CASE("porosity 1.0 or -0.1 and N = 1 are rejected") {
  Config c = ci();
  CHECK(errorOf([&] { c.set("sample.porosity=1.0"); }) ==
        "gavel::Config: key 'sample.porosity' must be a number in [0, 1), got 1.0 (in --set "
        "sample.porosity=1.0)");
  CHECK(errorOf([&] { c.set("sample.porosity=-0.1"); }) ==
        "gavel::Config: key 'sample.porosity' must be a number in [0, 1), got -0.1 (in --set "
        "sample.porosity=-0.1)");
  CHECK(errorOf([&] { c.set("sample.particles=1"); }) ==
        "gavel::Config: key 'sample.particles' must be an integer >= 2, got 1 (in --set "
        "sample.particles=1)");
  c.sample.particles = 1;
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'sample.particles' must be an integer >= 2, got 1");
}

TEST_CASE("K_r >= K_h is rejected") {
  Config c = ci();
  c.set("loading.resume_factor=3.5"); // in range on its own
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'loading.resume_factor' must be < loading.halt_factor = 3, got 3.5");
  c.set("loading.resume_factor=3");
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'loading.resume_factor' must be < loading.halt_factor = 3, got 3.0");
  c.set("loading.halt_factor=4");
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("inconsistent radii and snapshot strains are rejected") {
  Config c = ci();
  c.set("sample.radius_max=0.7e-3");
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'sample.radius_max' must be >= sample.radius_min = 8e-4, got 7e-4");
  c = ci();
  c.set("sample.mean_radius=1.3e-3");
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'sample.mean_radius' must be in [sample.radius_min, "
        "sample.radius_max] = [8e-4, 0.0012], got 0.0013");
  c = ci();
  c.set("loading.until_strain=0.01");
  c.set("output.snapshot_strains=[0.005, 0.02]");
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: key 'output.snapshot_strains' must hold strains in [0, "
        "loading.until_strain] = [0, 0.01], got [0.005, 0.02]");
  c.set("output.snapshot_strains=[0, 0.005, 0.01]");
  CHECK_NOTHROW(c.validate());
}

TEST_CASE("a box too small for its disks is rejected") {
  Config c = ci();
  c.set("sample.particles=2");
  const std::string message = errorOf([&] { c.validate(); });
  CHECK(contains(message, "gavel::Config: box too small for its disks: width 0.001958 m"));
  CHECK(contains(message, "sample.particles = 2, sample.porosity = 0.17"));
  CHECK(contains(message, "both sides must be >= 4 sample.radius_max = 0.0048 m"));

  // N pi <r^2> / (1 - phi) / aspect >= (4 r_max)^2 needs N >= 16 * 1.44e-6 * 2 * 0.83 /
  // (pi * 1.01333e-6) = 12.0 at the ci porosity: 12 is too few, 13 enough.
  c.set("sample.particles=12");
  CHECK(contains(errorOf([&] { c.validate(); }), "box too small for its disks"));
  c.set("sample.particles=13");
  CHECK_NOTHROW(c.validate());

  // A slender box: N = 200 with aspect 100 is 1.96 mm wide.
  c = ci();
  c.set("sample.aspect_ratio=100");
  CHECK(contains(errorOf([&] { c.validate(); }), "box too small for its disks"));
}

TEST_CASE("an impossible initial placement is rejected") {
  Config c = ci();
  // (1 - 0.17) / 1.28^2 = 0.5066 > 0.5; (1 - 0.17) / 1.3^2 = 0.4911.
  c.set("preparation.initial_scale=1.28");
  CHECK(errorOf([&] { c.validate(); }) ==
        "gavel::Config: initial placement impossible: solid fraction (1 - sample.porosity) / "
        "preparation.initial_scale^2 = (1 - 0.17) / 1.28^2 = 0.5066 must be <= 0.5 (random "
        "sequential addition saturates near 0.547); raise preparation.initial_scale or "
        "sample.porosity");
  c.set("preparation.initial_scale=1.3");
  CHECK_NOTHROW(c.validate());
  c.set("sample.porosity=0");
  CHECK(contains(errorOf([&] { c.validate(); }), "initial placement impossible"));
}

TEST_CASE("keys without default must be given") {
  CHECK(contains(errorOf([] { Config::defaults().validate(); }),
                 "gavel::Config: key 'sample.particles' has no default and is not set"));
  const Config c = Config::fromToml("[sample]\nparticles = 300\n", "partial.toml");
  CHECK(contains(errorOf([&] { c.validate(); }),
                 "gavel::Config: key 'sample.porosity' has no default and is not set"));
}

TEST_CASE("unknown keys in a file are rejected with a suggestion and the line") {
  CHECK(errorOf([] { Config::fromToml("[loading]\nstrain_rat = 2.4e-9\n", "run.toml"); }) ==
        "gavel::Config: unknown key 'loading.strain_rat' in file run.toml, line 2 (did you mean "
        "'loading.strain_rate'?)");
  CHECK(errorOf([] { Config::fromToml("[loadin]\nstrain_rate = 2.4e-9\n", "run.toml"); }) ==
        "gavel::Config: unknown key 'loadin.strain_rate' in file run.toml, line 2 (did you mean "
        "'loading.strain_rate'?)");
  CHECK(errorOf([] { Config::fromToml("particles = 5\n", "run.toml"); }) ==
        "gavel::Config: unknown key 'particles' in file run.toml, line 1 (did you mean "
        "'sample.particles'?)");
  CHECK(errorOf([] { Config::fromToml("[extra]\n", "run.toml"); }) ==
        "gavel::Config: unknown key 'extra' in file run.toml, line 1");
  CHECK(errorOf([] {
          Config::fromToml("[sample]\nparticles = 5\nfriction = 0.1\n[output]\nflush = 3\n",
                           "run.toml");
        }) == "gavel::Config: unknown key 'sample.friction' in file run.toml, line 3 (did you "
              "mean 'contact.friction' or 'preparation.friction'?); also unknown: "
              "'output.flush'");
  CHECK(errorOf([] { Config::fromToml("[loading.gate]\nhalt = 3\n", "run.toml"); }) ==
        "gavel::Config: unknown key 'loading.gate' in file run.toml, line 1");
  CHECK(errorOf([] { Config::fromToml("sample = 3\n", "run.toml"); }) ==
        "gavel::Config: 'sample' must be a table ([sample]), got 3 (in file run.toml, line 1)");
}

TEST_CASE("wrong types in a file are rejected with the key, the value and the line") {
  CHECK(errorOf([] { Config::fromToml("[sample]\nparticles = \"abc\"\n", "run.toml"); }) ==
        "gavel::Config: key 'sample.particles' must be an integer >= 2, got \"abc\" (in file "
        "run.toml, line 2)");
  CHECK(errorOf([] { Config::fromToml("[sample]\nparticles = 6374.0\n", "run.toml"); }) ==
        "gavel::Config: key 'sample.particles' must be an integer >= 2, got 6374.0 (in file "
        "run.toml, line 2)");
  CHECK(errorOf([] { Config::fromToml("\n[neighbor]\nreorder = 1\n", "run.toml"); }) ==
        "gavel::Config: key 'neighbor.reorder' must be true or false, got 1 (in file run.toml, "
        "line 3)");
  CHECK(errorOf([] { Config::fromToml("[output]\ntraces = [0, \"1\"]\n", "run.toml"); }) ==
        "gavel::Config: key 'output.traces' must be an array of increasing integers >= 0, got "
        "[0, \"1\"] (in file run.toml, line 2)");
  CHECK(errorOf([] { Config::fromToml("[output]\nsnapshot_strains = 0.01\n", "run.toml"); }) ==
        "gavel::Config: key 'output.snapshot_strains' must be an array of increasing numbers >= "
        "0, got 0.01 (in file run.toml, line 2)");
  CHECK(errorOf([] { Config::fromToml("[contact]\nfriction = [0.5]\n", "run.toml"); }) ==
        "gavel::Config: key 'contact.friction' must be a number >= 0, got [0.5] (in file "
        "run.toml, line 2)");
  CHECK(errorOf([] { Config::fromToml("[run]\nseed = 1979-05-27\n", "run.toml"); }) ==
        "gavel::Config: key 'run.seed' must be an integer >= 0, got a date/time (in file "
        "run.toml, line 2)");
  // toml11 saturates integers beyond 64 bits; they are reported, not clipped.
  CHECK(errorOf([] {
          Config::fromToml("[preparation]\nmax_steps = 99999999999999999999\n", "run.toml");
        }) == "gavel::Config: key 'preparation.max_steps' must be an integer >= 1, got an "
              "integer outside the 64-bit range (in file run.toml, line 2)");
  // An integer too large for a double to hold exactly is no real.
  CHECK(contains(errorOf([] {
                   Config::fromToml("[contact]\nnormal_stiffness = 9007199254740993\n", "r.toml");
                 }),
                 "key 'contact.normal_stiffness' must be a number > 0, got 9007199254740993"));
}

TEST_CASE("malformed TOML names the file and the line") {
  const std::string message =
      errorOf([] { Config::fromToml("[sample]\nparticles = 5\nporosity = = 0.2\n", "run.toml"); });
  CHECK(contains(message, "gavel::Config: malformed TOML in file run.toml at line 3: "));
  CHECK(contains(message, "porosity = = 0.2")); // toml11's excerpt of the line
  CHECK(contains(errorOf([] { Config::fromToml("[a]\nx = 1\n[a]\n", "dup.toml"); }),
                 "gavel::Config: malformed TOML in file dup.toml at line 3"));
  CHECK(contains(
      errorOf([] { Config::fromToml("[sample]\nparticles = 5\nparticles = 6\n", "d.toml"); }),
      "gavel::Config: malformed TOML in file d.toml at line"));
}

TEST_CASE("unknown presets and unreadable files are rejected, naming the presets") {
  CHECK(errorOf([] { Config::load("D5kSC5"); }) ==
        "gavel::Config: 'D5kSC5' is neither a preset nor a readable file (did you mean "
        "'D5kSc5'?) (presets: " +
            all_presets + ")");
  CHECK(errorOf([] { Config::load("/nonexistent/dir/run.toml"); }) ==
        "gavel::Config: '/nonexistent/dir/run.toml' is neither a preset nor a readable file "
        "(presets: " +
            all_presets + ")");
  const std::string directory = std::filesystem::temp_directory_path().string();
  CHECK(contains(errorOf([&] { Config::load(directory); }), "is neither a preset nor a readable"));
  CHECK(errorOf([] { gavel::host::preset("fast"); }) ==
        "gavel::Config: unknown preset 'fast' (presets: " + all_presets + ")");
  CHECK(errorOf([] { Config::fromToml("[run]\npreset = \"D2kSC5\"\n", "run.toml"); }) ==
        "gavel::Config: key 'run.preset' must name a preset, got \"D2kSC5\" (in file run.toml, "
        "line 2) (did you mean 'D2kSc5'?) (presets: " +
            all_presets + ")");
  CHECK(contains(errorOf([] { Config::fromToml("[run]\npreset = 5\n", "run.toml"); }),
                 "key 'run.preset' must be a preset name (a string), got 5"));
}

TEST_CASE("the 64-bit limits themselves are integers, not an overflow") {
  // toml11 saturates a literal beyond 64 bits to the limit; the limit written out is kept
  Config c = Config::fromToml("[run]\nseed = 9223372036854775807\n", "run.toml");
  CHECK(c.run.seed == 9223372036854775807LL);
  c = Config::fromToml("[run]\nseed = 9_223_372_036_854_775_807\n", "run.toml");
  CHECK(c.run.seed == 9223372036854775807LL);
  c = Config::fromToml("[run]\nseed = 0x7fffffffffffffff\n", "run.toml");
  CHECK(c.run.seed == 9223372036854775807LL);
  Config s = ci();
  s.set("run.seed=9223372036854775807");
  CHECK(s.run.seed == 9223372036854775807LL);
  // one beyond is still reported
  CHECK(contains(errorOf([] { Config::fromToml("[run]\nseed = 9223372036854775808\n", "r.toml"); }),
                 "got an integer outside the 64-bit range"));
  CHECK(contains(errorOf([] { ci().set("run.seed=9223372036854775808"); }),
                 "got an integer outside the 64-bit range"));
}

TEST_CASE("values echoed in messages are cut to a readable length") {
  const std::string huge(1000000, 'x');
  const std::string from_file =
      errorOf([&] { Config::fromToml("[run]\nbackend = \"" + huge + "\"\n", "run.toml"); });
  CHECK(contains(from_file, "key 'run.backend' must be one of"));
  CHECK(contains(from_file, "(1000002 characters in all)"));
  CHECK(from_file.size() < 1000);
  const std::string from_set = errorOf([&] { ci().set("run.backend=" + huge); });
  CHECK(contains(from_set, "key 'run.backend'"));
  CHECK(from_set.size() < 1500);
  const std::string unknown = errorOf([&] { ci().set(huge + "=1"); });
  CHECK(contains(unknown, "unknown key"));
  CHECK(unknown.size() < 1500);
  // an array of many elements is described by its start and its length
  std::string list = "[";
  for (int i = 0; i < 100000; ++i) list += std::to_string(100000 - i) + ", ";
  list += "1]";
  const std::string decreasing =
      errorOf([&] { Config::fromToml("[output]\ntraces = " + list + "\n", "run.toml"); });
  CHECK(contains(decreasing, "key 'output.traces' must be"));
  CHECK(decreasing.size() < 1000);
  const std::string malformed =
      errorOf([&] { Config::fromToml("[run]\nbackend = \"" + huge + "\n", "run.toml"); });
  CHECK(contains(malformed, "malformed TOML"));
  CHECK(malformed.size() < 3000);
}

TEST_CASE("a long array is read in one pass") {
  // 300k trace indices: quadratic parsing took minutes at this length, linear takes well under a
  // second; the test asserts the values, the ctest timeout catches a regression to quadratic
  std::string list = "[";
  for (int i = 0; i < 300000; ++i) list += (i ? ", " : "") + std::to_string(i);
  list += "]";
  const Config c = Config::fromToml("[output]\ntraces = " + list + "\n", "run.toml");
  REQUIRE(c.output.traces.size() == 300000);
  CHECK(c.output.traces.back() == 299999);
}
