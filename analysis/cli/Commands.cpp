#include "analysis/cli/Commands.hpp"

#include "analysis/Report.hpp"
#include "analysis/ResultStore.hpp"
#include "analysis/RunAnalysis.hpp"
#include "analysis/cli/Process.hpp"
#include "core/Error.hpp"

#include <CLI/CLI.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace gavel::analysis {

namespace {

/// Values as typed on the command line, turned into AnalysisOptions after parsing.
struct CommandLine {
  std::vector<std::string> files;
  std::string format = "md";
  std::string out;
  std::string store = "none"; ///< the input is read only unless asked (docs/analysis.md)
  std::string formats = "png,pdf";
  std::string python;
  std::string script;

  std::vector<double> energy_window, energy_window_high, kinetic_window, kinetic_window_high;
  std::vector<double> energy_scaling, kinetic_scaling, acf_lags, strain_range;
  std::vector<double> fractions, thresholds, confidences;
  std::string bi_range = "strict";
  std::string acf_estimator = "standard";
  std::string smft_stress = "deviatoric";
  std::string smft_origin = "0";
  bool keep_artefacts = false;
  bool details = false;
  bool overwrite = false;
  AnalysisOptions options;
};

LogWindow windowFrom(const std::vector<double>& values, const char* option, LogWindow fallback) {
  if (values.empty()) return fallback;
  if (values.size() != 2 || !(values[0] < values[1])) {
    throw Error(std::string("gavel: ") + option +
                " takes two numbers LOWER UPPER (log10 of the "
                "rescaled size), lower < upper");
  }
  return {values[0], values[1]};
}

FiniteSizeScaling scalingFrom(const std::vector<double>& values, const char* option,
                              FiniteSizeScaling fallback) {
  if (values.empty()) return fallback;
  if (values.size() != 2) {
    throw Error(std::string("gavel: ") + option + " takes two numbers GAMMA_N GAMMA_SIGMA");
  }
  return {values[0], values[1]};
}

/// Checks the values and fills line.options.
void finishOptions(CommandLine& line) {
  AnalysisOptions& options = line.options;
  // a window on the command line replaces the small presets' too (AnalysisOptions)
  options.preset_energy_window = line.energy_window.empty() && line.energy_window_high.empty();
  options.preset_kinetic_window = line.kinetic_window.empty() && line.kinetic_window_high.empty();
  options.energy_window = windowFrom(line.energy_window, "--energy-window", options.energy_window);
  options.energy_window_high_pressure = windowFrom(line.energy_window_high, "--energy-window-high",
                                                   options.energy_window_high_pressure);
  options.kinetic_window =
      windowFrom(line.kinetic_window, "--kinetic-window", options.kinetic_window);
  options.kinetic_window_high_pressure = windowFrom(
      line.kinetic_window_high, "--kinetic-window-high", options.kinetic_window_high_pressure);
  options.energy_scaling =
      scalingFrom(line.energy_scaling, "--energy-scaling", options.energy_scaling);
  options.kinetic_scaling =
      scalingFrom(line.kinetic_scaling, "--kinetic-scaling", options.kinetic_scaling);
  if (!line.fractions.empty()) options.interevent_fractions = line.fractions;
  for (double fraction : options.interevent_fractions) {
    if (!(fraction > 0.0 && fraction <= 1.0)) {
      throw Error("gavel: --fractions must lie in (0, 1], got " + std::to_string(fraction));
    }
  }
  options.interevent_thresholds = line.thresholds;
  if (!line.confidences.empty()) options.confidence_levels = line.confidences;
  for (double confidence : options.confidence_levels) {
    if (!(confidence > 0.0 && confidence < 1.0)) {
      throw Error("gavel: --confidence must lie in (0, 1), got " + std::to_string(confidence));
    }
  }
  if (line.bi_range == "strict")
    options.bi_range = BiTestRange::Strict;
  else if (line.bi_range == "available")
    options.bi_range = BiTestRange::Available;
  else
    throw Error("gavel: --bi-range must be strict or available, got '" + line.bi_range + "'");
  options.acf_estimator = parseAutocorrelationEstimator(line.acf_estimator);
  if (!line.acf_lags.empty()) {
    if (line.acf_lags.size() != 2 || !(line.acf_lags[0] >= 1) ||
        !(line.acf_lags[1] >= line.acf_lags[0])) {
      throw Error("gavel: --acf-lags takes two integers 1 <= MIN <= MAX");
    }
    options.acf_lag_min = static_cast<std::size_t>(line.acf_lags[0]);
    options.acf_lag_max = static_cast<std::size_t>(line.acf_lags[1]);
  }
  if (line.smft_stress == "deviatoric")
    options.smft_stress = SmftStress::Deviatoric;
  else if (line.smft_stress == "axial")
    options.smft_stress = SmftStress::Axial;
  else
    throw Error("gavel: --smft-stress must be deviatoric or axial, got '" + line.smft_stress + "'");
  if (line.smft_origin == "free") {
    options.smft_origin = std::nullopt;
  } else {
    try {
      std::size_t used = 0;
      options.smft_origin = std::stod(line.smft_origin, &used);
      if (used != line.smft_origin.size()) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw Error("gavel: --smft-origin must be a strain or 'free', got '" + line.smft_origin +
                  "'");
    }
  }
  if (!line.strain_range.empty()) {
    if (line.strain_range.size() != 2 || !(line.strain_range[0] <= line.strain_range[1])) {
      throw Error("gavel: --strain-range takes two numbers MIN <= MAX");
    }
    options.strain_min = line.strain_range[0];
    options.strain_max = line.strain_range[1];
  }
  options.exclude_restart_artefacts = !line.keep_artefacts;
  options.details = options.details || line.details;
  if (!(options.bins_per_decade > 0.0)) throw Error("gavel: --bins-per-decade must be positive");
  if (!(options.macro_window > 0.0)) throw Error("gavel: --macro-window must be positive");
  if (options.minimum_events < 2) throw Error("gavel: --minimum-events must be at least 2");
}

void addAnalysisOptions(CLI::App* command, CommandLine& line) {
  // No CLI11 existence check: a missing file is reported like any unreadable one and the other
  // files are still analysed.
  command->add_option("files", line.files, "Run files (docs/format.md)")->required();
  const auto pair = [&](const std::string& name, std::vector<double>& target,
                        const std::string& help) {
    command->add_option(name, target, help)->expected(2)->delimiter(',')->allow_extra_args(false);
  };
  pair("--energy-window", line.energy_window,
       "log10 window of Delta U~ for kappa and gamma [default -13.05,-12.05]");
  pair("--energy-window-high", line.energy_window_high,
       "the same for sigma_x >= --high-pressure-from [default -13.55,-12.05]");
  pair("--kinetic-window", line.kinetic_window,
       "log10 window of K~ for epsilon [default -11.3,-9.8]");
  pair("--kinetic-window-high", line.kinetic_window_high,
       "the same for sigma_x >= --high-pressure-from [default -11.8,-9.8]");
  command->add_option("--high-pressure-from", line.options.high_pressure_from,
                      "sigma_x [N/m] from which the high-pressure windows apply [default 10^5.5]");
  pair("--energy-scaling", line.energy_scaling,
       "gamma_N,gamma_sigma of Delta U~ = Delta U/(N^gamma_N sigma_x^gamma_sigma) [default "
       "0.5,1.85]");
  pair("--kinetic-scaling", line.kinetic_scaling, "gamma_N,gamma_sigma of K~ [default 0,1.5]");
  command->add_option("--bins-per-decade", line.options.bins_per_decade,
                      "log bins per decade for densities and conditional averages [default 10]");
  command->add_option("--minimum-events", line.options.minimum_events,
                      "fewest events a window or set needs to be fitted [default 10]");
  command->add_flag("--weighted-gamma", line.options.weighted_gamma,
                    "report the weighted least-squares gamma (default: unweighted OLS)");
  command
      ->add_option("--fractions", line.fractions,
                   "fractions of events kept by the interevent thresholds [default 1,0.5,0.1]")
      ->delimiter(',');
  command
      ->add_option("--thresholds", line.thresholds,
                   "absolute kinetic-energy thresholds K_th [J] instead of --fractions")
      ->delimiter(',');
  command->add_option("--bi-range", line.bi_range, "h values: strict (i = 2..N-3) or available")
      ->capture_default_str();
  command
      ->add_option("--confidence", line.confidences,
                   "confidence levels of the Bi-test bands [default 0.95,0.9995]")
      ->delimiter(',');
  command->add_option("--acf-estimator", line.acf_estimator, "standard, unbiased or pearson")
      ->capture_default_str();
  pair("--acf-lags", line.acf_lags, "lags MIN,MAX of the stretched-exponential fit [default 1,30]");
  command->add_option("--macro-window", line.options.macro_window,
                      "strain width of the windows for the Pearson correlations [default 0.005]");
  command->add_option("--pearson-confidence", line.options.pearson_confidence,
                      "confidence of the Fisher intervals [default 0.95]");
  command
      ->add_option("--smft-stress", line.smft_stress,
                   "stress of the SMFT fit: deviatoric (sigma_y - sigma_x) or axial (sigma_y)")
      ->capture_default_str();
  command
      ->add_option("--smft-origin", line.smft_origin,
                   "strain origin of the SMFT fit, or 'free' to fit it")
      ->capture_default_str();
  pair("--strain-range", line.strain_range,
       "analyse only events with MIN <= strain_y0 <= MAX (also limits the SMFT fit)");
  command->add_option("--stage-split", line.options.stage_split,
                      "strain between stages A and B of the split distributions (Fig. 5) "
                      "[default: median onset strain]");
  command->add_flag("--keep-artefacts", line.keep_artefacts,
                    "keep catalog rows flagged restart_artefact = 1");
  command->add_option("--confining-stress", line.options.confining_stress,
                      "sigma_x [N/m] for the rescaling, overriding the run file");
  command->add_option("--particles", line.options.particles,
                      "N for the rescaling, overriding the run file");
}

/// Analyses every file, printing what could not be computed to stderr.
AnalysisReport analyzeAll(const CommandLine& line, const char* command) {
  AnalysisReport report;
  report.options = line.options;
  for (const std::string& file : line.files) {
    RunReport run = analyzeRun(file, line.options);
    for (const std::string& warning : run.warnings) {
      std::cerr << "gavel " << command << ": " << file << ": warning: " << warning << "\n";
    }
    for (const Problem& problem : run.errors) {
      std::cerr << "gavel " << command << ": " << file << ": " << problem.statistic << ": "
                << problem.message << "\n";
    }
    report.runs.push_back(std::move(run));
  }
  if (report.runs.size() > 1) {
    report.pooled = poolMacroCorrelations(report.runs, line.options);
    for (const Problem& problem : report.pooled.errors) {
      std::cerr << "gavel " << command << ": pooled: " << problem.statistic << ": "
                << problem.message << "\n";
    }
    report.pooled_exponents = poolExponents(report.runs, line.options);
    for (const PooledGroup& group : report.pooled_exponents.groups) {
      for (const Problem& problem : group.errors) {
        std::cerr << "gavel " << command << ": pooled (" << group.label
                  << "): " << problem.statistic << ": " << problem.message << "\n";
      }
    }
  }
  return report;
}

bool noRunReadable(const AnalysisReport& report) {
  for (const RunReport& run : report.runs) {
    if (run.errors.empty() || run.errors.front().statistic != "file") return false;
  }
  return true;
}

/// A report file that is none of the run files, and replaces an existing file only when asked
/// to (devices such as /dev/null are written as they are).
void checkReportTarget(const CommandLine& line) {
  if (line.out.empty() || line.out == "-") return;
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_directory(line.out, error))
    throw Error("gavel analyze: --out " + line.out + " is a folder; give a file name");
  if (!fs::exists(line.out, error)) return;
  for (const std::string& file : line.files)
    if (fs::equivalent(file, line.out, error))
      throw Error("gavel analyze: --out " + line.out +
                  " is one of the run files analysed; give "
                  "another file for the report");
  if (fs::is_regular_file(line.out, error) && !line.overwrite)
    throw Error("gavel analyze: " + line.out + " exists; pass --overwrite to replace it");
}

void runAnalyze(CommandLine& line) {
  int status = 0;
  try {
    finishOptions(line);
    const ReportFormat format = parseReportFormat(line.format);
    const StoreTarget store = parseStoreTarget(line.store);
    checkReportTarget(line);
    const AnalysisReport report = analyzeAll(line, "analyze");
    if (line.out.empty() || line.out == "-") {
      writeReport(std::cout, report, format);
    } else {
      std::ofstream out(line.out);
      if (!out) throw Error("gavel analyze: cannot write the report to " + line.out);
      writeReport(out, report, format);
      if (!out.flush()) throw Error("gavel analyze: writing the report to " + line.out + " failed");
    }
    for (const RunReport& run : report.runs) {
      if (!run.errors.empty() && run.errors.front().statistic == "file") continue;
      try {
        storeResults(run, line.options, store);
      } catch (const Error& error) {
        std::cerr << error.what() << "\n";
        status = 1;
      }
    }
    if (noRunReadable(report))
      status = 2;
    else if (report.incomplete())
      status = std::max(status, 1);
  } catch (const std::exception& error) {
    std::cerr << error.what() << "\n";
    status = 2;
  }
  if (status != 0) throw CLI::RuntimeError(status);
}

// ---------------------------------------------------------------------------------------------
// gavel plot

bool pythonHasPlottingModules(const std::string& python) {
  return detail::runProcess({python, "-c", "import h5py, matplotlib, numpy"}, true) == 0;
}

std::string findPython(const std::string& requested) {
  std::vector<std::string> candidates;
  if (!requested.empty()) {
    candidates.push_back(requested);
  } else {
    if (const char* env = std::getenv("GAVEL_PYTHON")) candidates.emplace_back(env);
#ifdef GAVEL_ANALYSIS_PYTHON
    candidates.emplace_back(GAVEL_ANALYSIS_PYTHON);
#endif
    candidates.emplace_back("/usr/bin/python3");
    candidates.emplace_back("python3");
  }
  std::string tried;
  for (const std::string& candidate : candidates) {
    if (pythonHasPlottingModules(candidate)) return candidate;
    tried += (tried.empty() ? "" : ", ") + candidate;
  }
  throw Error("gavel plot: no Python that imports h5py, matplotlib and numpy (tried " + tried +
              "); on Debian install python3-h5py and python3-matplotlib, or give --python");
}

std::string findScript(const std::string& requested) {
  std::vector<std::string> candidates;
  if (!requested.empty()) {
    candidates.push_back(requested);
  } else {
    if (const char* env = std::getenv("GAVEL_PLOT_SCRIPT")) candidates.emplace_back(env);
#ifdef GAVEL_PLOT_SCRIPT_SOURCE
    candidates.emplace_back(GAVEL_PLOT_SCRIPT_SOURCE);
#endif
    std::error_code error;
    const auto executable = std::filesystem::read_symlink("/proc/self/exe", error);
    if (!error) {
      candidates.push_back(
          (executable.parent_path().parent_path() / "share" / "gavel" / "gavel_plot.py").string());
    }
  }
  for (const std::string& candidate : candidates) {
    if (std::filesystem::is_regular_file(candidate)) return candidate;
  }
  std::string tried;
  for (const std::string& candidate : candidates) tried += (tried.empty() ? "" : ", ") + candidate;
  throw Error("gavel plot: the plotting script gavel_plot.py was not found (tried " + tried +
              "); give --script");
}

void runPlot(CommandLine& line) {
  int status = 0;
  try {
    line.options.details = true;
    finishOptions(line);
    std::error_code error;
    std::filesystem::create_directories(line.out, error);
    if (error) {
      throw Error("gavel plot: cannot create the output folder " + line.out + ": " +
                  error.message());
    }
    const std::string python = findPython(line.python);
    const std::string script = findScript(line.script);
    const AnalysisReport report = analyzeAll(line, "plot");
    if (noRunReadable(report)) throw Error("gavel plot: no run file could be read");
    const std::string json = (std::filesystem::path(line.out) / "analysis.json").string();
    {
      std::ofstream out(json);
      if (!out) throw Error("gavel plot: cannot write " + json);
      writeJson(out, report);
      if (!out.flush()) throw Error("gavel plot: writing " + json + " failed");
    }
    const int plotted = detail::runProcess(
        {python, script, "--analysis", json, "--out", line.out, "--formats", line.formats});
    if (plotted != 0) {
      std::cerr << "gavel plot: " << python << " " << script << " failed (exit status " << plotted
                << ")\n";
      status = 3;
    } else if (report.incomplete()) {
      status = 1;
    }
  } catch (const std::exception& error) {
    std::cerr << error.what() << "\n";
    status = 2;
  }
  if (status != 0) throw CLI::RuntimeError(status);
}

} // namespace

void addCommands(CLI::App& app) {
  // The command lines must outlive parsing: the callbacks run after app.parse returns to them.
  auto analyze_line = std::make_shared<CommandLine>();
  CLI::App* analyze = app.add_subcommand(
      "analyze", "Avalanche statistics of run files: exponents (Table II), interevent strains, "
                 "Bi test, correlations; see docs/analysis.md");
  addAnalysisOptions(analyze, *analyze_line);
  analyze->add_option("--format", analyze_line->format, "report format: md, json or csv")
      ->capture_default_str();
  analyze->add_option("--out", analyze_line->out, "report file (default: standard output)");
  analyze->add_flag("--overwrite", analyze_line->overwrite, "replace an existing report file");
  analyze
      ->add_option("--store", analyze_line->store,
                   "where the results also go: none (the default: the run files are only read), "
                   "sidecar (<run>.analysis.h5 beside each) or file (an /analysis group in each "
                   "run file)")
      ->capture_default_str();
  analyze->add_flag("--details", analyze_line->details,
                    "add the binned curves of the figures to the JSON report");
  analyze->callback([analyze_line] { runAnalyze(*analyze_line); });

  auto plot_line = std::make_shared<CommandLine>();
  CLI::App* plot = app.add_subcommand(
      "plot", "Figures in the manner of the paper (PNG and PDF) from run files; see "
              "docs/analysis.md");
  addAnalysisOptions(plot, *plot_line);
  plot->add_option("--out", plot_line->out, "folder for the figures and analysis.json")->required();
  plot->add_option("--python", plot_line->python,
                   "Python with h5py and matplotlib (default: $GAVEL_PYTHON, /usr/bin/python3, "
                   "python3)");
  plot->add_option("--script", plot_line->script,
                   "plotting script (default: $GAVEL_PLOT_SCRIPT or analysis/plot/gavel_plot.py)");
  plot->add_option("--formats", plot_line->formats,
                   "figure formats, comma-separated: png, pdf, svg")
      ->capture_default_str();
  plot->callback([plot_line] { runPlot(*plot_line); });
}

} // namespace gavel::analysis
