/// \file ConfigDocsTest.cpp
/// docs/configuration.md holds the reference generated from the key table (regenerate with
/// `gavel_config_reference --update docs/configuration.md`), and the expectation texts and
/// number formatting that messages and the TOML output use.
#include "host/config/Config.hpp"
#include "host/config/ConfigKeys.hpp"
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

namespace {

std::string readDoc() {
  std::ifstream in(std::string(GAVEL_SOURCE_DIR) + "/docs/configuration.md");
  REQUIRE(in);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

} // namespace

TEST_CASE("docs/configuration.md is generated from the key table and up to date") {
  const std::string doc = readDoc();
  INFO("regenerate: build/host/config/gavel_config_reference --update docs/configuration.md");
  CHECK(gavel::host::replaceGeneratedReference(doc) == doc);
  for (const auto& info : gavel::host::configKeys()) {
    INFO(info.key);
    CHECK(doc.find("| `" + info.key + "` |") != std::string::npos);
    CHECK_FALSE(info.meaning.empty());
    CHECK_FALSE(info.unit.empty());
    CHECK_FALSE(info.default_text.empty());
  }
  for (const auto& name : gavel::host::presetNames())
    CHECK(doc.find("| " + name + " |") != std::string::npos);
  CHECK(doc.find("S = strain_rate * sqrt(<m>/k_n)") != std::string::npos);
}

TEST_CASE("expectation texts") {
  CHECK(gavel::host::findKey("sample.particles")->expectation() == "an integer >= 2");
  CHECK(gavel::host::findKey("timestep.safety")->expectation() == "a number in (0, 1]");
  CHECK(gavel::host::findKey("sample.porosity")->expectation() == "a number in [0, 1)");
  CHECK(gavel::host::findKey("sample.packing")->expectation() == "one of \"dense\", \"loose\"");
  CHECK(gavel::host::findKey("preparation.friction")->expectation() ==
        "a number >= 0 or \"calibrate\"");
  CHECK(gavel::host::findKey("neighbor.reorder")->expectation() == "true or false");
  CHECK(gavel::host::findKey("no.such_key") == nullptr);
}

TEST_CASE("formatReal: shortest text that reads back exactly") {
  using gavel::host::formatReal;
  CHECK(formatReal(1e9) == "1e9");
  CHECK(formatReal(1e5) == "1e5");
  CHECK(formatReal(0.15) == "0.15");
  CHECK(formatReal(2.4e-9) == "2.4e-9");
  CHECK(formatReal(3.0) == "3");
  CHECK(formatReal(3.0, true) == "3.0");
  CHECK(formatReal(-0.0, true) == "-0.0");
  CHECK(formatReal(0.1 + 0.2) == "0.30000000000000004");
  CHECK(formatReal(1.0 / 3.0) == "0.3333333333333333");
  CHECK(formatReal(6.25) == "6.25");
}
