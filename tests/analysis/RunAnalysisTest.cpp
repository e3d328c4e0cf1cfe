// The analysis of whole run files (analysis/RunAnalysis.hpp) on synthetic runs with known
// statistics, the bad inputs of the issue, the report writers and the /analysis store.
#include "analysis/RunAnalysis.hpp"
#include "analysis/Report.hpp"
#include "analysis/ResultStore.hpp"
#include "analysis/detail/JsonWriter.hpp"
#include "analysis/synthetic/SyntheticRun.hpp"
#include "core/Error.hpp"
#include "core/Hdf5.hpp"
#include "core/QuotedString.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

using namespace gavel::analysis;
namespace hdf5 = gavel::hdf5;

namespace {

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "gavel_tests_analysis";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

bool hasProblem(const RunReport& report, const std::string& statistic, const std::string& text) {
  for (const Problem& problem : report.errors) {
    if (problem.statistic.rfind(statistic, 0) == 0 &&
        problem.message.find(text) != std::string::npos) {
      return true;
    }
  }
  return false;
}

bool hasWarning(const RunReport& report, const std::string& text) {
  for (const std::string& warning : report.warnings) {
    if (warning.find(text) != std::string::npos) return true;
  }
  return false;
}

/// The 4000-event synthetic run of the first test, written once per test process under a name
/// of its own (ctest runs the test cases as parallel processes).
const std::string& standardRun() {
  static const std::string file = [] {
    SyntheticRunSpec spec;
    spec.events = 4000;
    spec.seed = 42;
    spec.kappa = 1.6;
    spec.gamma = 1.8;
    spec.theta = 1.0;
    spec.mean_interval = 0.05 / 4000;
    const std::string path = scratch("run_synthetic_" + std::to_string(getpid()) + ".h5");
    writeSyntheticRun(path, spec);
    return path;
  }();
  return file;
}

std::string listProblems(const RunReport& report) {
  std::string text;
  for (const Problem& problem : report.errors)
    text += problem.statistic + ": " + problem.message + "\n";
  return text;
}

} // namespace

TEST_CASE("run analysis: a synthetic run gives back its exponents, interevents and SMFT curve",
          "[run]") {
  SyntheticRunSpec spec; // the parameters of standardRun()
  const RunReport report = analyzeRun(standardRun(), AnalysisOptions{});
  INFO(listProblems(report));
  CHECK(report.errors.empty());
  CHECK(report.events == 4000);
  CHECK(report.particles_source == "/sample attribute N");
  CHECK(report.confining_stress_source == "/sample attribute confining_stress");
  REQUIRE(report.kappa);
  REQUIRE(report.epsilon);
  REQUIRE(report.gamma);
  CHECK_FALSE(report.kappa->high_pressure);
  // kappa as drawn; epsilon = 1 + (kappa - 1)/gamma for K~ ~ Delta U~^gamma (times log-normal
  // noise, which leaves the exponent of the interior unchanged).
  CHECK(std::fabs(report.kappa->truncated.exponent - 1.6) < 3.0 * report.kappa->truncated.error);
  const double epsilon = 1.0 + 0.6 / 1.8;
  CHECK(std::fabs(report.epsilon->truncated.exponent - epsilon) <
        3.0 * report.epsilon->truncated.error);
  CHECK(std::fabs(report.gamma->exponent - 1.8) < 4.0 * report.gamma->error);
  REQUIRE(report.duration_exponent);
  CHECK(std::fabs(report.duration_exponent->exponent - 0.2) <
        4.0 * report.duration_exponent->error);
  REQUIRE(report.scaling_relation);
  CHECK(std::fabs(report.scaling_relation->z) < 3.0);
  // The untruncated estimator is biased upwards by the cut-off beyond the window.
  CHECK(report.kappa->untruncated->exponent > report.kappa->truncated.exponent);
  REQUIRE(report.energy_stress);
  CHECK(report.energy_stress->energy_coefficient ==
        Approx(spec.energy_stress_coefficient).epsilon(1e-9));
  // Interevent sets keep 100 %, 50 %, 10 % of the events; theta = 1 renewals give 'S'.
  REQUIRE(report.interevents.size() == 3);
  CHECK(report.interevents[0].set->events_kept == 4000);
  CHECK(report.interevents[1].set->fraction_kept == Approx(0.5).margin(1e-3));
  CHECK(report.interevents[2].set->fraction_kept == Approx(0.1).margin(1e-3));
  const BiTest* bi = report.firstBiTest();
  REQUIRE(bi);
  CHECK(bi->sign == 'S');
  CHECK(bi->critical_values.back().rejected);
  // All events: the unit-mean Weibull of shape 2, f/(1/4) = 4 (1 - exp(-(Gamma(1.5) ln 4/3)^2)).
  const double expected =
      4.0 * (1.0 - std::exp(-std::pow(std::tgamma(1.5) * std::log(4.0 / 3.0), 2)));
  CHECK(report.interevents[0].set->first_quartile_ratio ==
        Approx(expected).margin(4.0 * std::sqrt(0.063 * 0.937 / 4000) * 4.0));
  // Thinning a renewal process by an independent mark makes it more Poisson-like.
  CHECK(report.interevents[2].set->first_quartile_ratio >
        report.interevents[0].set->first_quartile_ratio);
  // SMFT: the deviatoric reloading rows follow sigma_c (1 - exp(-eps/eps0)) up to the sawtooth.
  REQUIRE(report.smft);
  CHECK(report.smft->critical_stress == Approx(spec.critical_stress).epsilon(0.01));
  CHECK(report.smft->strain_scale == Approx(spec.strain_scale).epsilon(0.03));
  CHECK(report.smft_source.find("driving = 1") != std::string::npos);
  // Correlations computed.
  REQUIRE(report.autocorrelations.size() == 2);
  CHECK(report.autocorrelations[0].literal);
  CHECK(report.autocorrelations[0].scaled);
  REQUIRE(report.macro);
  // Full windows of 0.005 from the first onset.
  CHECK(report.macro->windows.size() ==
        static_cast<std::size_t>(std::floor((report.strain_last - report.strain_first) / 0.005)));
  CHECK(report.macro_correlations.size() == 3);
  CHECK(report.time_predictability);
}

TEST_CASE("run analysis: high-pressure windows, overrides and the source of sigma_x", "[run]") {
  SyntheticRunSpec spec;
  spec.events = 800;
  spec.confining_stress = 1e6;
  spec.write_confining_stress = false;
  const std::string file = scratch("run_high_pressure.h5");
  writeSyntheticRun(file, spec);
  RunReport report = analyzeRun(file, AnalysisOptions{});
  CHECK(report.confining_stress_source == "mean of /catalog/stress_x0");
  CHECK(*report.confining_stress == Approx(1e6).epsilon(1e-3));
  REQUIRE(report.kappa);
  CHECK(report.kappa->high_pressure);
  CHECK(report.kappa->window.log10_lower == -13.55);
  CHECK(report.epsilon->window.log10_lower == -11.8);
  AnalysisOptions options;
  options.confining_stress = 1e5;
  options.particles = 1000;
  report = analyzeRun(file, options);
  CHECK(report.confining_stress_source == "command line");
  CHECK(report.particles_source == "command line");
  // With the wrong sigma_x the sizes fall outside the low-pressure window, which is now used.
  CHECK(hasProblem(report, "kappa", "window [-13.05, -12.05]"));
}

TEST_CASE("run analysis: an empty catalog is reported, the time series is still fitted",
          "[run][bad-input]") {
  SyntheticRunSpec spec;
  spec.events = 0;
  const std::string file = scratch("run_empty.h5");
  writeSyntheticRun(file, spec);
  const RunReport report = analyzeRun(file, AnalysisOptions{});
  CHECK(hasProblem(report, "catalog", "the catalog is empty (0 events)"));
  CHECK_FALSE(report.kappa);
  CHECK(report.interevents.empty());
  // One time-series row only: the SMFT fit says why it cannot run.
  CHECK(hasProblem(report, "smft", "at least 10 are needed"));
}

TEST_CASE("run analysis: too few events and empty windows name the window and the count",
          "[run][bad-input]") {
  SyntheticRunSpec spec;
  spec.events = 20;
  const std::string file = scratch("run_few.h5");
  writeSyntheticRun(file, spec);
  RunReport report = analyzeRun(file, AnalysisOptions{});
  INFO(listProblems(report));
  CHECK(hasProblem(report, "kappa",
                   "window [-13.05, -12.05] of log10 energy_drop / (N^0.5 "
                   "sigma_x^1.85) in " +
                       file + " holds"));
  CHECK(hasProblem(report, "kappa", "events; at least 10 are needed"));
  CHECK(hasProblem(report, "interevent[10 %]", "keeps 2 events; at least 10 are needed"));
  CHECK(report.interevents[0].bi_test); // 20 events still give 16 h values
  AnalysisOptions options;
  options.energy_window = {-20.0, -19.0};
  options.kinetic_window = {-30.0, -29.0};
  report = analyzeRun(standardRun(), options);
  CHECK(hasProblem(report, "kappa", "window [-20, -19]"));
  CHECK(hasProblem(report, "kappa", "holds 0 events"));
  CHECK(hasProblem(report, "epsilon", "holds 0 events"));
  CHECK(hasProblem(report, "gamma", "0 usable bins"));
  CHECK(hasProblem(report, "scaling_relation", "needs kappa"));
  CHECK(report.firstBiTest()); // the rest of the report is still there
  CHECK(report.smft);
}

TEST_CASE("run analysis: NaN entries, unequal columns, artefacts and a strain range",
          "[run][bad-input]") {
  SyntheticRunSpec spec;
  spec.events = 1000;
  spec.nan_energy_drops = 5;
  spec.extra_rows_one_column = 3;
  spec.restart_artefacts = 7;
  const std::string file = scratch("run_defects.h5");
  writeSyntheticRun(file, spec);
  RunReport report = analyzeRun(file, AnalysisOptions{});
  INFO(listProblems(report));
  CHECK(report.catalog_rows == 1000); // the common length, not 1003
  CHECK(hasWarning(report, "unequal length (1000 to 1003 rows)"));
  CHECK(report.excluded_artefacts == 7);
  CHECK(report.events == 993);
  CHECK(hasWarning(report, "/catalog/energy_drop has"));
  CHECK(hasWarning(report, "non-finite"));
  CHECK(report.kappa); // computed from the finite values
  AnalysisOptions options;
  options.strain_min = 0.01;
  options.strain_max = 0.03;
  options.exclude_restart_artefacts = false;
  report = analyzeRun(file, options);
  CHECK(report.excluded_artefacts == 0);
  CHECK(report.excluded_strain_range > 0);
  CHECK(report.strain_first >= 0.01);
  CHECK(report.strain_last <= 0.03);
  CHECK(report.events + report.excluded_strain_range == 1000);
}

TEST_CASE("run analysis: constant stresses and missing columns are reported per statistic",
          "[run][bad-input]") {
  const std::string file = scratch("run_constant.h5");
  {
    hdf5::File out = hdf5::File::create(file);
    out.writeAttribute("format", "gavel-run");
    out.writeAttribute("format_version", 1);
    out.createGroup("sample").writeAttribute("N", 1000);
    hdf5::Group catalog = out.createGroup("catalog");
    // 300 events over a strain of 0.05, all at the same stress: ten windows of 30 events.
    std::vector<double> strain(300), constant(300, 2e5);
    for (std::size_t i = 0; i < 300; ++i) strain[i] = 0.05 * static_cast<double>(i) / 299.0;
    catalog.createColumn<double>("strain_y0", "1", "onset strain").append(strain);
    catalog.createColumn<double>("stress_y_minus", "N/m", "constant").append(constant);
    catalog.createColumn<double>("stress_y_plus", "N/m", "constant").append(constant);
  }
  const RunReport report = analyzeRun(file, AnalysisOptions{});
  INFO(listProblems(report));
  CHECK(hasProblem(report, "acf[stress_y_minus]", "the series is constant (200000)"));
  CHECK(hasProblem(report, "kappa", "sigma_x is unknown")); // no stress_x anywhere
  CHECK(hasProblem(report, "duration_exponent", "column '/catalog/duration' is missing"));
  CHECK(hasProblem(report, "interevent", "column '/catalog/kinetic_peak' is missing"));
  // Constant stresses give E_y = 0 in every window: the correlation is undefined.
  CHECK(hasProblem(report, "pearson[modulus_rate]", "x is constant"));
  CHECK(hasProblem(report, "smft", "column '/catalog/stress_x0' is missing"));
  CHECK(report.macro); // the windows themselves exist
}

TEST_CASE("run analysis: files of another format", "[run][bad-input]") {
  const std::string text = scratch("not_hdf5_" + std::to_string(getpid()) + ".h5");
  std::ofstream(text) << "x,y\n1,2\n";
  RunReport report = analyzeRun(text, AnalysisOptions{});
  CHECK(hasProblem(report, "file", "not an HDF5 file"));
  const std::string other = scratch("other_format.h5");
  {
    hdf5::File out = hdf5::File::create(other);
    out.writeAttribute("format", "something-else");
  }
  report = analyzeRun(other, AnalysisOptions{});
  CHECK(hasProblem(report, "file",
                   "not a gavel run file (root attribute format = \"something-else\""));
  const std::string bare = scratch("bare.h5");
  hdf5::File::create(bare);
  report = analyzeRun(bare, AnalysisOptions{});
  CHECK(hasProblem(report, "file", "root attribute 'format' is missing"));
  report = analyzeRun(scratch("does_not_exist.h5"), AnalysisOptions{});
  CHECK(hasProblem(report, "file", "no such file"));
}

TEST_CASE("report: paper notation of errors and the JSON writer", "[report]") {
  CHECK(formatWithError(1.7134, 0.0812) == "1.71(8)");
  CHECK(formatWithError(1.77, 0.16) == "1.77(16)");
  CHECK(formatWithError(1.62, 0.096) == "1.62(10)");
  CHECK(formatWithError(4.0, 16.0) == "4(16)");
  CHECK(formatWithError(NAN, 0.1) == "—");
  // one quoting for JSON and TOML (core/QuotedString.hpp), the escapes RFC 8259 defines
  CHECK(gavel::quotedString("a\"b\\c\n\x01") == "\"a\\\"b\\\\c\\n\\u0001\"");
  CHECK(gavel::quotedString("\b\f\t\r\x7f") == "\"\\b\\f\\t\\r\\u007f\"");
  CHECK(gavel::quotedString("sigma_x \xcf\x83") == "\"sigma_x \xcf\x83\""); // UTF-8 as is
  CHECK(detail::JsonWriter::number(NAN) == "null");
  CHECK(detail::JsonWriter::number(0.1) == "0.1");
  CHECK(std::stod(detail::JsonWriter::number(1.0 / 3.0)) == 1.0 / 3.0);
  std::ostringstream out;
  detail::JsonWriter json(out);
  json.beginObject().field("a", 1).key("b").beginArray().value(2.5).null().endArray().endObject();
  CHECK(out.str() == "{\n  \"a\": 1,\n  \"b\": [\n    2.5,\n    null\n  ]\n}\n");
}

TEST_CASE("report: md, json and csv of a good and a bad run", "[report]") {
  AnalysisReport report;
  report.runs.push_back(analyzeRun(standardRun(), report.options));
  const std::string text = scratch("not_hdf5_report.h5");
  std::ofstream(text) << "x,y\n1,2\n";
  report.runs.push_back(analyzeRun(text, report.options));
  CHECK(report.incomplete());
  std::ostringstream md, json, csv;
  writeMarkdown(md, report);
  writeJson(json, report);
  writeCsv(csv, report);
  CHECK(md.str().find("## Exponents (Table II)") != std::string::npos);
  CHECK(md.str().find("| run_synthetic_" + std::to_string(getpid()) + " | 6374 | 1e+05 | 4000 |") !=
        std::string::npos);
  CHECK(md.str().find("not_hdf5_report: file not computed: ") != std::string::npos);
  for (const char* key :
       {"\"events\": 4000", "\"kappa\": 1.", "\"kappa_error\": 0.0", "\"epsilon\": 1.",
        "\"gamma\": 1.", "\"gamma_error\": 0.0", "\"ks_statistic\": 0.",
        "\"p_value\": ", "\"bi_sign\": \"S\"", "\"kappa\": null", "\"schema_version\": 1"}) {
    INFO(key);
    CHECK(json.str().find(key) != std::string::npos);
  }
  std::istringstream lines(csv.str());
  std::string header, first, second;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  CHECK(std::count(header.begin(), header.end(), ',') ==
        std::count(first.begin(), first.end(), ','));
  CHECK(std::count(header.begin(), header.end(), ',') ==
        std::count(second.begin(), second.end(), ','));
  CHECK(header.rfind("file,name,preset,particles", 0) == 0);
}

TEST_CASE("store: /analysis in the run file or a sidecar, replaced on the next run", "[report]") {
  const std::string file = scratch("run_store.h5");
  std::filesystem::copy_file(standardRun(), file,
                             std::filesystem::copy_options::overwrite_existing);
  const AnalysisOptions options;
  const RunReport report = analyzeRun(file, options);
  storeResults(report, options, StoreTarget::RunFile);
  storeResults(report, options, StoreTarget::RunFile); // replaces the group
  {
    hdf5::File stored = hdf5::File::open(file, hdf5::Access::ReadOnly);
    hdf5::Group group = stored.openGroup("analysis");
    CHECK(group.readAttribute<double>("kappa") == report.kappa->truncated.exponent);
    CHECK(group.readAttribute<std::int64_t>("events") == 4000);
    CHECK(group.openDataset("report_json").readString().find("\"kappa\"") != std::string::npos);
    CHECK(stored.isGroup("catalog")); // the run data is untouched
  }
  CHECK(analyzeRun(file, options).errors.empty()); // the store does not disturb the reader
  storeResults(report, options, StoreTarget::Sidecar);
  const std::string sidecar = storePath(file, StoreTarget::Sidecar);
  CHECK(sidecar == scratch("run_store.analysis.h5"));
  hdf5::File stored = hdf5::File::open(sidecar, hdf5::Access::ReadOnly);
  CHECK(stored.readAttribute<std::string>("format") == "gavel-analysis");
  CHECK(stored.openGroup("analysis").readAttribute<double>("gamma") == report.gamma->exponent);
  const std::string text = scratch("not_hdf5_store.h5");
  std::ofstream(text) << "x,y\n1,2\n";
  CHECK_THROWS_WITH(storeResults(analyzeRun(text, options), options, StoreTarget::RunFile),
                    Catch::Contains("cannot store the results in") && Catch::Contains("--store"));
}
