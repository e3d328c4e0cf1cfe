// The `analyze` command through CLI11 as the gavel main runs it: exit statuses, report files,
// option parsing (negative window edges) and partial reports for bad input.
#include "analysis/cli/Commands.hpp"
#include "analysis/synthetic/SyntheticRun.hpp"

#include <CLI/CLI.hpp>
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace {

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "gavel_tests_analysis";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

/// Parses and runs like `CLI11_PARSE` in a main; returns the exit status.
int run(std::vector<std::string> arguments) {
  CLI::App app{"gavel (test)"};
  app.require_subcommand(1);
  gavel::analysis::addCommands(app);
  arguments.insert(arguments.begin(), "gavel");
  std::vector<const char*> argv;
  for (const std::string& argument : arguments) argv.push_back(argument.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& error) {
    return app.exit(error);
  }
  return 0;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

const std::string& goodRun() {
  static const std::string file = [] {
    gavel::analysis::SyntheticRunSpec spec;
    spec.events = 1500;
    spec.seed = 5;
    const std::string path = scratch("cli_good_" + std::to_string(getpid()) + ".h5");
    gavel::analysis::writeSyntheticRun(path, spec);
    return path;
  }();
  return file;
}

} // namespace

TEST_CASE("gavel analyze: a good run gives exit 0 and every report format", "[cli]") {
  const std::string json = scratch("cli_report.json");
  CHECK(run({"analyze", goodRun(), "--format", "json", "--out", json, "--overwrite", "--store",
             "none"}) == 0);
  const std::string text = read(json);
  CHECK(text.find("\"runs\": [") != std::string::npos);
  CHECK(text.find("\"kappa_error\": 0.") != std::string::npos);
  const std::string csv = scratch("cli_report.csv");
  CHECK(run({"analyze", goodRun(), "--format", "csv", "--out", csv, "--overwrite", "--store",
             "none"}) == 0);
  CHECK(read(csv).rfind("file,name,preset", 0) == 0);
  const std::string md = scratch("cli_report.md");
  CHECK(run({"analyze", goodRun(), "--out", md, "--overwrite", "--store", "sidecar"}) == 0);
  CHECK(read(md).find("## Interevent strains and Bi test") != std::string::npos);
  CHECK(std::filesystem::exists(scratch("cli_good_" + std::to_string(getpid()) + ".analysis.h5")));
}

TEST_CASE("gavel analyze: options with negative numbers and the settable defaults", "[cli]") {
  const std::string out = scratch("cli_options.json");
  CHECK(run({"analyze",
             goodRun(),
             "--energy-window",
             "-13.2",
             "-12.2",
             "--kinetic-window=-11.5,-9.9",
             "--energy-scaling",
             "0.5,1.85",
             "--fractions",
             "1,0.3",
             "--confidence",
             "0.9,0.99",
             "--acf-estimator",
             "pearson",
             "--acf-lags",
             "1",
             "20",
             "--macro-window",
             "0.01",
             "--bi-range",
             "available",
             "--smft-origin",
             "free",
             "--format",
             "json",
             "--out",
             out,
             "--overwrite",
             "--store",
             "none"}) == 0);
  const std::string text = read(out);
  CHECK(text.find("\"energy_window\": [-13.2, -12.2]") != std::string::npos);
  CHECK(text.find("\"kinetic_window\": [-11.5, -9.9]") != std::string::npos);
  CHECK(text.find("\"interevent_fractions\": [1, 0.3]") != std::string::npos);
  CHECK(text.find("\"acf_estimator\": \"pearson\"") != std::string::npos);
  CHECK(text.find("\"origin_fitted\": true") != std::string::npos);
  CHECK(text.find("\"range\": \"available\"") != std::string::npos);
  CHECK(run({"analyze", goodRun(), "--format", "xml", "--store", "none"}) == 2);
  CHECK(run({"analyze", goodRun(), "--energy-window", "-12", "-13", "--store", "none"}) == 2);
  CHECK(run({"analyze", goodRun(), "--bi-range", "loose", "--store", "none"}) == 2);
  CHECK(run({"analyze", "--help"}) == 0);
  CHECK(run({"analyze", scratch("missing_file.h5"), "--store", "none"}) == 2);
  CHECK(run({"analyze"}) != 0); // no file at all: CLI11's usage error
}

TEST_CASE("gavel analyze: partial reports exit 1, unreadable input exits 2", "[cli]") {
  const std::string bad = scratch("cli_bad.txt");
  std::ofstream(bad) << "not a run file\n";
  gavel::analysis::SyntheticRunSpec empty;
  empty.events = 0;
  const std::string empty_run = scratch("cli_empty.h5");
  gavel::analysis::writeSyntheticRun(empty_run, empty);
  const std::string out = scratch("cli_partial.md");
  CHECK(run({"analyze", goodRun(), bad, "--out", out, "--overwrite", "--store", "none"}) == 1);
  const std::string text = read(out);
  CHECK(text.find("| cli_good_" + std::to_string(getpid()) + " | 6374 |") != std::string::npos);
  CHECK(text.find("cli_bad: file not computed") != std::string::npos);
  CHECK(run({"analyze", bad, "--out", out, "--overwrite", "--store", "none"}) == 2);
  CHECK(run({"analyze", empty_run, "--out", out, "--overwrite", "--store", "none"}) == 1);
  CHECK(read(out).find("the catalog is empty") != std::string::npos);
  CHECK(run({"analyze", goodRun(), "--out", "/nonexistent-dir/report.md", "--store", "none"}) == 2);
}

TEST_CASE("gavel analyze: --out never replaces a run file, nor an existing file without "
          "--overwrite (issue 14)",
          "[cli]") {
  const std::string out = scratch("cli_existing_" + std::to_string(getpid()) + ".md");
  std::ofstream(out) << "precious\n";
  CHECK(run({"analyze", goodRun(), "--out", out, "--store", "none"}) == 2);
  CHECK(read(out) == "precious\n");
  CHECK(run({"analyze", goodRun(), "--out", goodRun(), "--store", "none", "--overwrite"}) == 2);
  CHECK(run({"analyze", goodRun(), "--out", out, "--store", "none", "--overwrite"}) == 0);
  CHECK(read(out).find("precious") == std::string::npos);
  std::filesystem::remove(out);
}
