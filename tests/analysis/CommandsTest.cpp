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

TEST_CASE("gavel analyze: the run file is only read unless --store asks", "[cli]") {
  const std::string path = scratch("cli_readonly_" + std::to_string(getpid()) + ".h5");
  std::filesystem::copy_file(goodRun(), path, std::filesystem::copy_options::overwrite_existing);
  const std::string sidecar = scratch("cli_readonly_" + std::to_string(getpid()) + ".analysis.h5");
  std::filesystem::remove(sidecar);
  const std::string before = read(path);
  CHECK(run({"analyze", path, "--out", scratch("readonly.md"), "--overwrite"}) == 0);
  CHECK(read(path) == before); // byte for byte: no /analysis group, no metadata touched
  CHECK_FALSE(std::filesystem::exists(sidecar));
  CHECK(run({"analyze", path, "--out", scratch("readonly.md"), "--store", "sidecar",
             "--overwrite"}) == 0);
  CHECK(read(path) == before);
  CHECK(std::filesystem::exists(sidecar));
  CHECK(run({"analyze", path, "--out", scratch("readonly.md"), "--store", "file", "--overwrite"}) ==
        0);
  CHECK(read(path) != before); // the /analysis group went in
  std::filesystem::remove(path);
  std::filesystem::remove(sidecar);
}

TEST_CASE("gavel analyze: a window with too few events says where the data lie", "[cli]") {
  // 60 events with log10 Delta U~ in [-16, -14], all below the paper's window [-13.05, -12.05]
  gavel::analysis::SyntheticRunSpec spec;
  spec.events = 60;
  spec.seed = 7;
  spec.energy_log10_min = -16.0;
  spec.energy_log10_max = -14.0;
  spec.energy_log10_pivot = -15.0;
  const std::string path = scratch("cli_thin_" + std::to_string(getpid()) + ".h5");
  gavel::analysis::writeSyntheticRun(path, spec);
  const std::string md = scratch("thin.md");
  CHECK(run({"analyze", path, "--out", md, "--overwrite"}) == 1);
  const std::string text = read(md);
  const std::string key = "a window that holds them: --energy-window ";
  const auto at = text.find(key);
  REQUIRE(at != std::string::npos);
  const std::string window =
      text.substr(at + key.size(), text.find_first_of(" \n", at + key.size()) - at - key.size());
  INFO("suggested window " << window);
  const double lower = std::stod(window.substr(0, window.find(',')));
  const double upper = std::stod(window.substr(window.find(',') + 1));
  CHECK(lower >= -16.05);
  CHECK(lower <= -15.9); // the range of 60 draws from [-16, -14] reaches near both ends
  CHECK(upper <= -13.95);
  CHECK(upper >= -14.1);
  // the suggested window fits
  const std::string json = scratch("thin.json");
  run({"analyze", path, "--energy-window", window, "--format", "json", "--out", json,
       "--overwrite"});
  const std::string report = read(json);
  CHECK(report.find("\"statistic\": \"kappa\"") == std::string::npos);
  CHECK(report.find("\"events_in_window\": 60") != std::string::npos);
  std::filesystem::remove(path);
}

TEST_CASE("gavel analyze: the ci and demo presets carry their own windows", "[cli]") {
  gavel::analysis::SyntheticRunSpec spec;
  spec.events = 300;
  spec.seed = 9;
  spec.preset = "ci";
  const std::string path = scratch("cli_preset_" + std::to_string(getpid()) + ".h5");
  gavel::analysis::writeSyntheticRun(path, spec);
  const std::string json = scratch("preset.json");
  run({"analyze", path, "--format", "json", "--out", json, "--overwrite"});
  std::string report = read(json);
  CHECK(report.find("\"windows_source\": \"preset ci\"") != std::string::npos);
  CHECK(report.find("\"window_log10\": [-15, -12.7]") != std::string::npos);
  CHECK(report.find("\"window_log10\": [-14.8, -11.3]") != std::string::npos);
  // a window on the command line wins
  run({"analyze", path, "--energy-window", "-14,-12", "--kinetic-window", "-12,-10", "--format",
       "json", "--out", json, "--overwrite"});
  report = read(json);
  CHECK(report.find("\"windows_source\": \"options\"") != std::string::npos);
  CHECK(report.find("\"window_log10\": [-14, -12]") != std::string::npos);
  std::filesystem::remove(path);
}

TEST_CASE("gavel analyze: --out never replaces a run file, nor an existing file without "
          "--overwrite",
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
