// Pooling the size exponents of several runs of one configuration (analysis/PooledExponents.hpp):
// synthetic runs drawn from one power law give the known exponent when pooled, runs of another
// sigma_x form a group of their own, and the report writers show the pooled block.
#include "analysis/PooledExponents.hpp"
#include "analysis/PowerLawFit.hpp"
#include "analysis/Report.hpp"
#include "analysis/RunAnalysis.hpp"
#include "analysis/RunReader.hpp"
#include "analysis/synthetic/SyntheticRun.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <unistd.h>

using namespace gavel::analysis;

namespace {

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "gavel_tests_analysis";
  std::filesystem::create_directories(dir);
  return (dir / (name + "_" + std::to_string(getpid()) + ".h5")).string();
}

/// A small synthetic run: 100 events of kappa = 1.6 (about 40 in the Delta U~ window, a fit of
/// error about 0.25).
std::string smallRun(const std::string& name, std::uint64_t seed, double confining_stress) {
  SyntheticRunSpec spec;
  spec.events = 100;
  spec.seed = seed;
  spec.kappa = 1.6;
  spec.gamma = 1.8;
  spec.confining_stress = confining_stress;
  spec.mean_interval = 0.02 / 100;
  spec.traces = 0;
  const std::string path = scratch(name);
  writeSyntheticRun(path, spec);
  return path;
}

std::vector<RunReport> analyzeAll(const std::vector<std::string>& files,
                                  const AnalysisOptions& options) {
  std::vector<RunReport> reports;
  for (const std::string& file : files) reports.push_back(analyzeRun(file, options));
  return reports;
}

} // namespace

TEST_CASE("pooled exponents: three seeds of one power law give its exponent and sum the events",
          "[pooled]") {
  const AnalysisOptions options;
  const std::vector<std::string> files = {smallRun("pool_a", 11, 1e5), smallRun("pool_b", 12, 1e5),
                                          smallRun("pool_c", 13, 1e5)};
  const std::vector<RunReport> reports = analyzeAll(files, options);
  const PooledExponents pooled = poolExponents(reports, options);
  REQUIRE(pooled.groups.size() == 1);
  CHECK(pooled.not_pooled.empty());
  const PooledGroup& group = pooled.groups.front();
  CHECK(group.runs == std::vector<std::size_t>{0, 1, 2});
  CHECK(group.events == 300);
  CHECK(group.events_per_run == std::vector<std::size_t>{100, 100, 100});
  REQUIRE(group.fitted);
  INFO(group.errors.size());
  REQUIRE(group.exponents.kappa);
  REQUIRE(group.exponents.epsilon);
  REQUIRE(group.exponents.gamma);
  const PowerLawFit& kappa = group.exponents.kappa->truncated;

  // The events in the window are the runs' own, summed.
  std::size_t in_windows = 0;
  double largest_run_error = 0.0;
  for (const RunReport& run : reports) {
    REQUIRE(run.kappa);
    in_windows += run.kappa->truncated.events;
    largest_run_error = std::max(largest_run_error, run.kappa->truncated.error);
  }
  CHECK(kappa.events == in_windows);

  // Independent reference: the truncated MLE of the concatenated Delta U~ = Delta U/(N^0.5
  // sigma_x^1.85), read from the files and rescaled here.
  std::vector<double> rescaled;
  for (const std::string& file : files) {
    const RunReader run(file);
    const double scale = std::sqrt(*run.numberAttribute("sample", "N")) * std::pow(1e5, 1.85);
    for (double value : run.column("catalog", "energy_drop")) rescaled.push_back(value / scale);
  }
  const PowerLawFit direct =
      fitTruncatedPowerLaw(rescaled, std::pow(10.0, -13.05), std::pow(10.0, -12.05), 10);
  CHECK(direct.events == kappa.events);
  CHECK(kappa.exponent == Approx(direct.exponent).epsilon(1e-6));

  // The truth within 3 sigma, and the pooled error about 1/sqrt(3) of a run's.
  CHECK(std::fabs(kappa.exponent - 1.6) < 3.0 * kappa.error);
  CHECK(kappa.error < 0.75 * largest_run_error);
  const double epsilon = 1.0 + 0.6 / 1.8;
  CHECK(std::fabs(group.exponents.epsilon->truncated.exponent - epsilon) <
        3.0 * group.exponents.epsilon->truncated.error);
  CHECK(std::fabs(group.exponents.gamma->exponent - 1.8) < 4.0 * group.exponents.gamma->error);

  // The spread across seeds: mean, sample standard deviation and standard error of the runs'.
  REQUIRE(group.kappa_spread);
  const double k0 = reports[0].kappa->truncated.exponent, k1 = reports[1].kappa->truncated.exponent,
               k2 = reports[2].kappa->truncated.exponent;
  const double mean = (k0 + k1 + k2) / 3.0;
  const double sd = std::sqrt(
      ((k0 - mean) * (k0 - mean) + (k1 - mean) * (k1 - mean) + (k2 - mean) * (k2 - mean)) / 2.0);
  CHECK(group.kappa_spread->runs == 3);
  CHECK(group.kappa_spread->mean == Approx(mean).epsilon(1e-12));
  CHECK(group.kappa_spread->standard_deviation == Approx(sd).epsilon(1e-9));
  CHECK(group.kappa_spread->standard_error == Approx(sd / std::sqrt(3.0)).epsilon(1e-9));
  CHECK(group.epsilon_spread);
  CHECK(group.gamma_spread);

  // The minimum-events rule of the per-run fits applies to the pooled ones, naming the group.
  AnalysisOptions strict;
  strict.minimum_events = 1000;
  const PooledExponents refused = poolExponents(reports, strict);
  REQUIRE(refused.groups.size() == 1);
  CHECK_FALSE(refused.groups.front().exponents.kappa);
  bool named = false;
  for (const Problem& problem : refused.groups.front().errors) {
    named = named ||
            (problem.statistic == "kappa" &&
             problem.message.find("the pooled group (synthetic; N 6374") != std::string::npos &&
             problem.message.find("at least 1000 are needed") != std::string::npos);
  }
  CHECK(named);
}

TEST_CASE("pooled exponents: runs of another sigma_x are a group of their own", "[pooled]") {
  AnalysisOptions options;
  options.details = true;
  const std::vector<std::string> files = {smallRun("pool_low_a", 21, 1e5),
                                          smallRun("pool_high", 22, 1e6),
                                          smallRun("pool_low_b", 23, 1e5)};
  AnalysisReport report;
  report.options = options;
  report.runs = analyzeAll(files, options);
  report.pooled_exponents = poolExponents(report.runs, options);
  const PooledExponents& pooled = report.pooled_exponents;
  REQUIRE(pooled.groups.size() == 2);
  const PooledGroup& low = pooled.groups[0];
  const PooledGroup& high = pooled.groups[1];
  CHECK(low.runs == std::vector<std::size_t>{0, 2});
  CHECK(high.runs == std::vector<std::size_t>{1});
  CHECK(low.confining_stress == 1e5);
  CHECK(high.confining_stress == 1e6);
  CHECK(low.label != high.label);
  CHECK(low.events == 200);
  CHECK(low.fitted);
  CHECK_FALSE(high.fitted); // one run: its own fit is in the runs
  CHECK_FALSE(high.exponents.kappa);
  CHECK_FALSE(high.kappa_spread);
  CHECK(high.windows.high_pressure);
  CHECK_FALSE(low.windows.high_pressure);
  REQUIRE(low.exponents.kappa);
  std::size_t in_windows = 0;
  for (std::size_t index : low.runs) in_windows += report.runs[index].kappa->truncated.events;
  CHECK(low.exponents.kappa->truncated.events == in_windows);
  // The pooled densities hold the union of the members' events (figures).
  bool density = false;
  for (const NamedDensity& named : low.densities) {
    if (named.name == "energy_drop_rescaled") {
      density = true;
      CHECK(named.density.normalisation_count == 200);
    }
  }
  CHECK(density);

  // A strain rate that differs also separates groups; identical values are the same group.
  CHECK(sameConfigurationValue(1e5, 1e5 * (1 + 1e-12)));
  CHECK_FALSE(sameConfigurationValue(1e5, 1e5 * (1 + 1e-6)));

  // The report keys of docs/analysis.md.
  std::ostringstream md, json, csv;
  writeMarkdown(md, report);
  writeJson(json, report);
  writeCsv(csv, report);
  CHECK(md.str().find("## Pooled exponents") != std::string::npos);
  CHECK(md.str().find("| " + low.label + " | ") != std::string::npos);
  CHECK(md.str().find("one run: its own row above") != std::string::npos);
  for (const char* key :
       {"\"groups\": [", "\"not_pooled\": [", "\"label\": \"synthetic; N 6374; sigma_x 100000 N/m",
        "\"events\": 200", "\"events_per_run\": [", "\"fitted\": true", "\"fitted\": false",
        "\"spread\": {", "\"standard_deviation\": ", "\"standard_error\": ", "\"kappa\": {",
        "\"energy_exponent\": {", "\"windows_source\": \"options\"", "\"strain_rate\": 2.4"}) {
    INFO(key);
    CHECK(json.str().find(key) != std::string::npos);
  }
  std::istringstream lines(csv.str());
  std::string header, line;
  std::getline(lines, header);
  CHECK(header.find(",errors,row,group,group_runs,kappa_mean,kappa_sd,kappa_se,") !=
        std::string::npos);
  std::size_t rows = 0, pooled_rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    CHECK(std::count(line.begin(), line.end(), ',') ==
          std::count(header.begin(), header.end(), ','));
    if (line.find(",pooled,") != std::string::npos) {
      ++pooled_rows;
      CHECK(line.find(",200,") != std::string::npos);
    }
  }
  CHECK(rows == 4); // three runs and one pooled group
  CHECK(pooled_rows == 1);
}
