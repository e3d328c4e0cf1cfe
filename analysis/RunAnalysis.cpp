#include "analysis/RunAnalysis.hpp"

#include "analysis/Autocorrelation.hpp"
#include "analysis/RunReader.hpp"
#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"
#include "core/RunFileSchema.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>

namespace gavel::analysis {

using detail::formatNumber;

const BiTest* RunReport::firstBiTest() const {
  if (interevents.empty() || !interevents.front().bi_test) return nullptr;
  return &*interevents.front().bi_test;
}

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// Runs one statistic; a gavel::Error (or any std::exception) becomes a Problem.
template <class Function>
void attempt(std::vector<Problem>& errors, const std::string& statistic, Function&& function) {
  try {
    function();
  } catch (const std::exception& error) {
    errors.push_back({statistic, error.what()});
  }
}
template <class Function>
void attempt(RunReport& report, const std::string& statistic, Function&& function) {
  attempt(report.errors, statistic, std::forward<Function>(function));
}

/// The run-file columns the analysis reads, from the schema (core/RunFileSchema.hpp): a name
/// that is not a column of its table does not compile.
constexpr const format::Column& kStrainY0 = format::kCatalog.column("strain_y0");
constexpr const format::Column& kStressYMinus = format::kCatalog.column("stress_y_minus");
constexpr const format::Column& kStressYPlus = format::kCatalog.column("stress_y_plus");
constexpr const format::Column& kStressX0 = format::kCatalog.column("stress_x0");
constexpr const format::Column& kEnergyDrop = format::kCatalog.column("energy_drop");
constexpr const format::Column& kKineticPeak = format::kCatalog.column("kinetic_peak");
constexpr const format::Column& kDuration = format::kCatalog.column("duration");
constexpr const format::Column& kStressDrop = format::kCatalog.column("stress_drop");
constexpr const format::Column& kDissipation = format::kCatalog.column("dissipation");
constexpr const format::Column& kEnergyDropSquared = format::kCatalog.column("energy_drop_squared");
constexpr const format::Column& kRestartArtefact = format::kCatalog.column("restart_artefact");
constexpr const format::Column& kSeriesStrainY = format::kTimeseries.column("strain_y");
constexpr const format::Column& kSeriesStressY = format::kTimeseries.column("stress_y");
constexpr const format::Column& kSeriesStressX = format::kTimeseries.column("stress_x");
constexpr const format::Column& kSeriesDriving = format::kTimeseries.column("driving");

std::string name(const format::Column& column) {
  return std::string(column.name);
}
std::string unit(const format::Column& column) {
  return std::string(column.unit);
}

/// The catalog columns the analysis reads, restricted to the selected events.
class Catalog {
public:
  /// Columns that may be read.
  static constexpr const format::Column* kRead[] = {
      &kStrainY0,    &kStressYMinus, &kStressYPlus, &kStressX0,    &kEnergyDrop,
      &kKineticPeak, &kDuration,     &kStressDrop,  &kDissipation, &kEnergyDropSquared};

  bool has(const format::Column& column) const { return _columns.count(name(column)) > 0; }

  /// The column, or a gavel::Error saying that it is missing.
  const std::vector<double>& operator[](const format::Column& column) const {
    const auto found = _columns.find(name(column));
    if (found == _columns.end()) {
      throw Error("column '/catalog/" + name(column) + "' is missing from " + _file);
    }
    return found->second;
  }

  std::map<std::string, std::vector<double>>& columns() { return _columns; }
  void setFile(const std::string& file) { _file = file; }

private:
  std::map<std::string, std::vector<double>> _columns;
  std::string _file;
};

/// Pairs (x_i, y_i) with both finite.
void finitePairs(const std::vector<double>& x, const std::vector<double>& y,
                 std::vector<double>& x_out, std::vector<double>& y_out) {
  x_out.clear();
  y_out.clear();
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      x_out.push_back(x[i]);
      y_out.push_back(y[i]);
    }
  }
}

std::vector<double> finiteValues(const std::vector<double>& x) {
  std::vector<double> out;
  out.reserve(x.size());
  for (double v : x) {
    if (std::isfinite(v)) out.push_back(v);
  }
  return out;
}

double median(std::vector<double> values) {
  if (values.empty()) return nan;
  const std::size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(middle), values.end());
  const double upper = values[middle];
  if (values.size() % 2 == 1) return upper;
  return 0.5 *
         (upper + *std::max_element(values.begin(), values.begin() + static_cast<long>(middle)));
}

std::string describeWindow(const LogWindow& window) {
  return "[" + formatNumber(window.log10_lower) + ", " + formatNumber(window.log10_upper) + "]";
}

std::string describeScaling(const std::string& column, const FiniteSizeScaling& scaling) {
  return column + " / (N^" + formatNumber(scaling.gamma_N) + " sigma_x^" +
         formatNumber(scaling.gamma_sigma) + ")";
}

/// Unit text of a rescaled variable, e.g. "J (N/m)^-1.85" (N is a pure number).
std::string rescaledUnit(const std::string& unit, const FiniteSizeScaling& scaling) {
  if (scaling.gamma_sigma == 0.0) return unit;
  return unit + " (N/m)^-" + formatNumber(scaling.gamma_sigma);
}

/// Where the data lie and a window that holds them, for a window that holds too few events:
/// the log10 range of the positive values and that range widened to multiples of 0.05.
std::string whereTheDataLie(const std::vector<double>& rescaled, const std::string& option) {
  std::vector<double> logs;
  for (double v : rescaled)
    if (v > 0 && std::isfinite(v)) logs.push_back(std::log10(v));
  if (logs.empty()) return " (no event has a positive value)";
  const auto [lo, hi] = std::minmax_element(logs.begin(), logs.end());
  const double lower = std::floor(*lo / 0.05) * 0.05, upper = std::ceil(*hi / 0.05) * 0.05;
  return "; the " + std::to_string(logs.size()) + " positive values span log10 [" +
         formatNumber(*lo) + ", " + formatNumber(*hi) + "], a window that holds them: " + option +
         " " + formatNumber(lower) + "," + formatNumber(upper);
}

/// The truncated (and untruncated) power-law fit of the rescaled sizes x~ = `rescaled` in the
/// window; `scale` = N^gamma_N sigma_x^gamma_sigma of the sample, `where` names it in messages.
ExponentResult fitExponent(const std::string& column, const std::vector<double>& rescaled,
                           const FiniteSizeScaling& scaling, double scale, const LogWindow& window,
                           bool high_pressure, const AnalysisOptions& options,
                           const std::string& where, const std::string& option) {
  ExponentResult result;
  result.variable = column;
  result.scaling = scaling;
  result.window = window;
  result.high_pressure = high_pressure;
  result.scale = scale;
  const double lower = std::pow(10.0, window.log10_lower);
  const double upper = std::pow(10.0, window.log10_upper);
  if (!(upper > lower)) {
    throw Error("window " + describeWindow(window) + " of log10 " +
                describeScaling(column, scaling) + " is empty (lower >= upper)");
  }
  const std::size_t inside = static_cast<std::size_t>(
      std::count_if(rescaled.begin(), rescaled.end(),
                    [lower, upper](double v) { return v >= lower && v <= upper; }));
  if (inside < options.minimum_events) {
    throw Error(
        "window " + describeWindow(window) + " of log10 " + describeScaling(column, scaling) +
        " in " + where + " holds " + std::to_string(inside) + " events; at least " +
        std::to_string(options.minimum_events) + " are needed" + whereTheDataLie(rescaled, option));
  }
  result.truncated = fitTruncatedPowerLaw(rescaled, lower, upper, options.minimum_events);
  // The untruncated estimator on x~ >= the window's lower edge, for comparison only: it sees at
  // least the window's events, so it fails only where the truncated fit failed first.
  result.untruncated = fitUntruncatedPowerLaw(rescaled, lower, false, options.minimum_events);
  return result;
}

/// H grid and F_n(H) of the h values, for the KS plot.
void ecdfOnGrid(std::vector<double> h, std::size_t points, std::vector<double>& grid,
                std::vector<double>& value) {
  std::sort(h.begin(), h.end());
  grid.resize(points);
  value.resize(points);
  for (std::size_t i = 0; i < points; ++i) {
    const double x = static_cast<double>(i) / static_cast<double>(points - 1);
    grid[i] = x;
    value[i] = static_cast<double>(std::upper_bound(h.begin(), h.end(), x) - h.begin()) /
               static_cast<double>(h.size());
  }
}

void loadCatalog(const RunReader& run, const AnalysisOptions& options, RunReport& report,
                 Catalog& catalog) {
  catalog.setFile(run.path());
  if (!run.hasGroup("catalog")) {
    report.errors.push_back({"catalog", "the run file has no /catalog group"});
    return;
  }
  report.catalog_rows = run.rows("catalog");
  if (run.longestColumn("catalog") != report.catalog_rows) {
    report.warnings.push_back("/catalog has columns of unequal length (" +
                              std::to_string(report.catalog_rows) + " to " +
                              std::to_string(run.longestColumn("catalog")) + " rows): the first " +
                              std::to_string(report.catalog_rows) + " rows are read");
  }
  std::map<std::string, std::vector<double>> raw;
  for (const format::Column* column : Catalog::kRead) {
    if (run.hasColumn(format::kCatalog, *column)) {
      raw[name(*column)] = run.column(format::kCatalog, *column);
    }
  }
  // Selection: restart artefacts (docs/format.md section 6, docs/method.md section 8.2) and the
  // strain range.
  std::vector<char> keep(report.catalog_rows, 1);
  if (options.exclude_restart_artefacts && run.hasColumn(format::kCatalog, kRestartArtefact)) {
    const std::vector<double> artefact = run.column(format::kCatalog, kRestartArtefact);
    for (std::size_t i = 0; i < keep.size(); ++i) {
      if (artefact[i] == 1.0) {
        keep[i] = 0;
        ++report.excluded_artefacts;
      }
    }
  }
  if (options.strain_min || options.strain_max) {
    const auto strain = raw.find(name(kStrainY0));
    if (strain == raw.end()) {
      report.errors.push_back({"selection", "a strain range was asked for but column "
                                            "'/catalog/strain_y0' is missing"});
    } else {
      for (std::size_t i = 0; i < keep.size(); ++i) {
        const double eps = strain->second[i];
        const bool inside = (!options.strain_min || eps >= *options.strain_min) &&
                            (!options.strain_max || eps <= *options.strain_max);
        if (keep[i] && !inside) {
          keep[i] = 0;
          ++report.excluded_strain_range;
        }
      }
    }
  }
  for (auto& [name, values] : raw) {
    std::vector<double> selected;
    selected.reserve(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (keep[i]) selected.push_back(values[i]);
    }
    catalog.columns()[name] = std::move(selected);
  }
  report.events = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
  // Events in onset order (docs/format.md); repair and say so if the file is not.
  if (catalog.has(kStrainY0)) {
    const std::vector<double>& strain = catalog[kStrainY0];
    bool ordered = true;
    for (std::size_t i = 1; i < strain.size() && ordered; ++i) {
      ordered = !(strain[i] < strain[i - 1]);
    }
    if (!ordered) {
      std::vector<std::size_t> order(strain.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(),
                       [&strain](std::size_t a, std::size_t b) { return strain[a] < strain[b]; });
      for (auto& [name, values] : catalog.columns()) {
        std::vector<double> sorted(values.size());
        for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = values[order[i]];
        values = std::move(sorted);
      }
      report.warnings.push_back("/catalog is not in onset-strain order; events were sorted by "
                                "strain_y0");
    }
    const std::vector<double> finite = finiteValues(catalog[kStrainY0]);
    if (!finite.empty()) {
      report.strain_first = *std::min_element(finite.begin(), finite.end());
      report.strain_last = *std::max_element(finite.begin(), finite.end());
    }
  }
  for (const auto& [name, values] : catalog.columns()) {
    const std::size_t bad = detail::countNonFinite(values);
    if (bad > 0) {
      report.warnings.push_back("/catalog/" + name + " has " + std::to_string(bad) +
                                " non-finite entries (NaN or inf) among the analysed events; "
                                "they are left out of the statistics that use it");
    }
  }
}

/// A value given on the command line, else the attribute of the root, else of /sample.
bool fromOptionOrAttribute(const RunReader& run, const std::optional<double>& option,
                           const std::string& attribute, std::optional<double>& value,
                           std::string& source) {
  if (option) {
    value = option;
    source = "command line";
  } else if ((value = run.numberAttribute("/", attribute))) {
    source = "root attribute " + attribute;
  } else if ((value = run.numberAttribute("sample", attribute))) {
    source = "/sample attribute " + attribute;
  }
  return value.has_value();
}

void determineSample(const RunReader& run, const AnalysisOptions& options, const Catalog& catalog,
                     RunReport& report) {
  fromOptionOrAttribute(run, options.particles, "N", report.particles, report.particles_source);
  // The strain rate only identifies the configuration (pooling); it rescales nothing.
  if (!(report.strain_rate = run.numberAttribute("sample", "strain_rate")))
    report.strain_rate = run.numberAttribute("/", "strain_rate");
  if (fromOptionOrAttribute(run, options.confining_stress, "confining_stress",
                            report.confining_stress, report.confining_stress_source)) {
    return;
  }
  // No attribute: the mean measured confining stress, at the onsets or over the time series.
  std::vector<double> stress_x;
  if (catalog.has(kStressX0)) {
    stress_x = finiteValues(catalog[kStressX0]);
    report.confining_stress_source = "mean of /catalog/stress_x0";
  }
  if (stress_x.empty() && run.hasColumn(format::kTimeseries, kSeriesStressX)) {
    stress_x = finiteValues(run.column(format::kTimeseries, kSeriesStressX));
    report.confining_stress_source = "mean of /timeseries/stress_x";
  }
  if (stress_x.empty()) {
    report.confining_stress_source.clear();
    return;
  }
  report.confining_stress = detail::mean(stress_x);
}

/// N and sigma_x for the rescaling, or a gavel::Error saying what is missing.
std::pair<double, double> sampleScales(const RunReport& report) {
  if (!report.particles) {
    throw Error("the particle number N is unknown (no attribute N on / or /sample); give "
                "--particles");
  }
  if (!report.confining_stress) {
    throw Error("the confining stress sigma_x is unknown (no attribute confining_stress, no "
                "/catalog/stress_x0 or /timeseries/stress_x); give --confining-stress");
  }
  return {*report.particles, *report.confining_stress};
}

/// The sizes the exponents are fitted on (EventSizes), rescaled with the run's N and sigma_x.
EventSizes eventSizes(const Catalog& catalog, const AnalysisOptions& options, double particles,
                      double stress) {
  EventSizes sizes;
  sizes.rescaled = true;
  sizes.energy_scale = options.energy_scaling.scale(particles, stress);
  sizes.kinetic_scale = options.kinetic_scaling.scale(particles, stress);
  if ((sizes.has_energy = catalog.has(kEnergyDrop)))
    sizes.energy = options.energy_scaling.rescale(catalog[kEnergyDrop], particles, stress);
  if ((sizes.has_kinetic = catalog.has(kKineticPeak)))
    sizes.kinetic = options.kinetic_scaling.rescale(catalog[kKineticPeak], particles, stress);
  if ((sizes.has_duration = catalog.has(kDuration))) sizes.duration = catalog[kDuration];
  if ((sizes.has_strain = catalog.has(kStrainY0))) sizes.strain = catalog[kStrainY0];
  return sizes;
}

void analyzeSizes(const Catalog& catalog, const AnalysisOptions& options, RunReport& report) {
  const SizeWindows windows = sizeWindows(report.preset, report.confining_stress, options);
  report.windows_source = windows.source;
  try {
    const auto [particles, stress] = sampleScales(report);
    report.sizes = eventSizes(catalog, options, particles, stress);
    static_cast<SizeExponents&>(report) =
        fitSizeExponents(report.sizes, windows, options, report.file, report.errors);
  } catch (const Error& error) {
    // Without N or sigma_x nothing is rescaled; a statistic whose own column (K for gamma, T for
    // its exponent) is missing says that first, as it would with the scales known.
    const auto missingOr = [&](const format::Column& column) -> std::string {
      if (catalog.has(column)) return error.what();
      return "column '/catalog/" + name(column) + "' is missing from " + report.file;
    };
    report.errors.push_back({"kappa", error.what()});
    report.errors.push_back({"epsilon", error.what()});
    report.errors.push_back({"gamma", missingOr(kKineticPeak)});
    report.errors.push_back({"duration_exponent", missingOr(kDuration)});
    report.errors.push_back(
        {"scaling_relation", "needs kappa, epsilon and gamma, and kappa could not be computed"});
  }
  // Fig. 4: Delta U ~ c N sigma_x^0.85 Delta sigma_y (paper section "Energy partition").
  attempt(report, "energy_stress", [&] {
    const auto [particles, stress] = sampleScales(report);
    const std::vector<double>& drop = catalog[kStressDrop];
    const std::vector<double>& energy = catalog[kEnergyDrop];
    const std::vector<double>& dissipation = catalog[kDissipation];
    std::vector<double> positive_drops;
    for (double value : drop) {
      if (value > 0.0 && std::isfinite(value)) positive_drops.push_back(value);
    }
    if (positive_drops.size() < options.minimum_events) {
      throw Error(std::to_string(positive_drops.size()) +
                  " events with a positive stress drop; at least " +
                  std::to_string(options.minimum_events) + " are needed");
    }
    const double drop_median = median(positive_drops);
    std::vector<double> energy_ratio, dissipation_ratio;
    for (std::size_t i = 0; i < drop.size(); ++i) {
      if (!(drop[i] >= drop_median) || !std::isfinite(drop[i])) continue;
      if (std::isfinite(energy[i])) energy_ratio.push_back(energy[i] / drop[i]);
      if (std::isfinite(dissipation[i])) dissipation_ratio.push_back(dissipation[i] / drop[i]);
    }
    EnergyStressResult result;
    result.events = energy_ratio.size();
    result.energy_per_stress_drop = median(energy_ratio);
    result.dissipation_per_stress_drop = median(dissipation_ratio);
    const double scale = particles * std::pow(stress, 0.85);
    result.energy_coefficient = result.energy_per_stress_drop / scale;
    result.dissipation_coefficient = result.dissipation_per_stress_drop / scale;
    report.energy_stress = result;
  });
}

void analyzeInterevents(const Catalog& catalog, const AnalysisOptions& options, RunReport& report) {
  std::vector<double> strain, energy;
  try {
    finitePairs(catalog[kStrainY0], catalog[kKineticPeak], strain, energy);
  } catch (const Error& error) {
    report.errors.push_back({"interevent", error.what()});
    return;
  }
  std::vector<double> thresholds;
  std::vector<double> fractions;
  if (!options.interevent_thresholds.empty()) {
    thresholds = options.interevent_thresholds;
    fractions.assign(thresholds.size(), nan);
  } else {
    try {
      thresholds = thresholdsForFractions(energy, options.interevent_fractions);
      fractions = options.interevent_fractions;
    } catch (const Error& error) {
      report.errors.push_back({"interevent", error.what()});
      return;
    }
  }
  std::vector<double> ratios;
  for (std::size_t t = 0; t < thresholds.size(); ++t) {
    IntereventResult result;
    result.target_fraction = fractions[t];
    const std::string label = std::isnan(fractions[t])
                                  ? "K >= " + formatNumber(thresholds[t]) + " J"
                                  : formatNumber(100.0 * fractions[t]) + " %";
    attempt(report, "interevent[" + label + "]", [&] {
      result.set = intereventSet(strain, energy, thresholds[t], options.minimum_events);
      result.set->target_fraction = fractions[t];
      ratios.push_back(result.set->first_quartile_ratio);
    });
    if (result.set) {
      attempt(report, "bi_test[" + label + "]", [&] {
        result.bi_test = biTest(result.set->onset_strain, options.bi_range,
                                options.confidence_levels, options.minimum_events);
      });
    }
    report.interevents.push_back(std::move(result));
  }
  if (!ratios.empty()) report.first_quartile_ratio_mean = detail::mean(ratios);
}

void analyzeCorrelations(const Catalog& catalog, const AnalysisOptions& options,
                         RunReport& report) {
  // Autocorrelations of sigma_y(t-) and sigma_y(t+) with stretched-exponential fits (section 6).
  for (const format::Column* column : {&kStressYMinus, &kStressYPlus}) {
    const std::string series = name(*column);
    AutocorrelationResult result;
    result.series = series;
    attempt(report, "acf[" + series + "]", [&] {
      const std::vector<double> values = finiteValues(catalog[*column]);
      result.acf = autocorrelation(values, options.acf_lag_max, options.acf_estimator);
    });
    if (!result.acf.empty()) {
      attempt(report, "acf_fit_literal[" + series + "]", [&] {
        result.literal =
            fitStretchedExponential(result.acf, options.acf_lag_min, options.acf_lag_max,
                                    StretchedExponentialForm::Literal);
      });
      attempt(report, "acf_fit_scaled[" + series + "]", [&] {
        result.scaled = fitStretchedExponential(
            result.acf, options.acf_lag_min, options.acf_lag_max, StretchedExponentialForm::Scaled);
      });
    }
    report.autocorrelations.push_back(std::move(result));
  }
  // Windowed macro quantities and their Pearson correlations with E_y (section 7).
  attempt(report, "windowed_macro", [&] {
    const std::vector<double>& strain = catalog[kStrainY0];
    const std::vector<double>& minus = catalog[kStressYMinus];
    const std::vector<double>& plus = catalog[kStressYPlus];
    std::vector<double> e, m, p;
    for (std::size_t i = 0; i < strain.size(); ++i) {
      if (std::isfinite(strain[i]) && std::isfinite(minus[i]) && std::isfinite(plus[i])) {
        e.push_back(strain[i]);
        m.push_back(minus[i]);
        p.push_back(plus[i]);
      }
    }
    report.macro = windowedMacro(e, m, p, options.macro_window, options.minimum_events);
  });
  if (report.macro) {
    const auto correlate = [&](const std::string& name, double StrainWindow::*quantity) {
      NamedCorrelation correlation;
      correlation.name = name;
      attempt(report, "pearson[" + name + "]", [&] {
        std::vector<double> modulus, other;
        for (const StrainWindow& window : report.macro->windows) {
          if (std::isfinite(window.effective_modulus) && std::isfinite(window.*quantity)) {
            modulus.push_back(window.effective_modulus);
            other.push_back(window.*quantity);
          }
        }
        try {
          correlation.value = pearsonCorrelation(modulus, other, options.pearson_confidence);
        } catch (const Error& error) {
          throw Error("over " + std::to_string(modulus.size()) + " strain windows of " +
                      formatNumber(options.macro_window) + " with at least " +
                      std::to_string(options.minimum_events) + " events: " + error.what());
        }
      });
      report.macro_correlations.push_back(std::move(correlation));
    };
    correlate("modulus_rate", &StrainWindow::rate);
    correlate("modulus_reloading", &StrainWindow::mean_reloading);
    correlate("modulus_stress_change", &StrainWindow::mean_stress_change);
  }
  // Time predictability (Fig. 10 c, d).
  attempt(report, "time_predictability", [&] {
    const std::vector<double>& strain = catalog[kStrainY0];
    const std::vector<double>& drop = catalog[kStressDrop];
    std::vector<double> interval, previous, next;
    for (std::size_t k = 0; k + 1 < strain.size(); ++k) {
      const double delta = strain[k + 1] - strain[k];
      if (delta > 0.0 && drop[k] > 0.0 && drop[k + 1] > 0.0 && std::isfinite(delta) &&
          std::isfinite(drop[k]) && std::isfinite(drop[k + 1])) {
        interval.push_back(delta);
        previous.push_back(drop[k]);
        next.push_back(drop[k + 1]);
      }
    }
    if (interval.size() < options.minimum_events) {
      throw Error(std::to_string(interval.size()) +
                  " consecutive pairs with positive interval and stress drops; at least " +
                  std::to_string(options.minimum_events) + " are needed");
    }
    TimePredictability result;
    std::vector<double> log_interval(interval.size()), log_previous(interval.size()),
        log_next(interval.size());
    for (std::size_t i = 0; i < interval.size(); ++i) {
      log_interval[i] = std::log10(interval[i]);
      log_previous[i] = std::log10(previous[i]);
      log_next[i] = std::log10(next[i]);
    }
    attempt(report, "time_predictability[previous]", [&] {
      result.previous_log =
          pearsonCorrelation(log_previous, log_interval, options.pearson_confidence);
      const LogBins bins = LogBins::coveringValues(previous, options.bins_per_decade);
      result.previous_exponent = fitConditionalExponent(
          conditionalAverage(previous, interval, bins), 0.0, INFINITY, false, 3, 5);
    });
    attempt(report, "time_predictability[next]", [&] {
      result.next_log = pearsonCorrelation(log_next, log_interval, options.pearson_confidence);
      const LogBins bins = LogBins::coveringValues(next, options.bins_per_decade);
      result.next_exponent = fitConditionalExponent(conditionalAverage(next, interval, bins), 0.0,
                                                    INFINITY, false, 3, 5);
    });
    report.time_predictability = result;
  });
}

void analyzeSmft(const RunReader& run, const Catalog& catalog, const AnalysisOptions& options,
                 RunReport& report) {
  attempt(report, "smft", [&] {
    std::vector<double> strain, stress;
    const bool deviatoric = options.smft_stress == SmftStress::Deviatoric;
    if (run.hasColumn(format::kTimeseries, kSeriesStrainY) &&
        run.hasColumn(format::kTimeseries, kSeriesStressY) && run.rows("timeseries") >= 10 &&
        (!deviatoric || run.hasColumn(format::kTimeseries, kSeriesStressX))) {
      const std::vector<double> eps = run.column(format::kTimeseries, kSeriesStrainY);
      const std::vector<double> sigma_y = run.column(format::kTimeseries, kSeriesStressY);
      const std::vector<double> sigma_x = deviatoric
                                              ? run.column(format::kTimeseries, kSeriesStressX)
                                              : std::vector<double>(eps.size(), 0.0);
      std::vector<double> driving;
      if (run.hasColumn(format::kTimeseries, kSeriesDriving))
        driving = run.column(format::kTimeseries, kSeriesDriving);
      const bool use_driving = !driving.empty() && std::any_of(driving.begin(), driving.end(),
                                                               [](double v) { return v == 1.0; });
      for (std::size_t i = 0; i < eps.size(); ++i) {
        if (use_driving && driving[i] != 1.0) continue;
        if ((options.strain_min && eps[i] < *options.strain_min) ||
            (options.strain_max && eps[i] > *options.strain_max)) {
          continue;
        }
        strain.push_back(eps[i]);
        stress.push_back(sigma_y[i] - sigma_x[i]);
      }
      report.smft_source =
          std::string("/timeseries") + (use_driving ? " rows with driving = 1" : "");
    } else {
      const std::vector<double>& eps = catalog[kStrainY0];
      const std::vector<double>& sigma_y = catalog[kStressYMinus];
      const std::vector<double> sigma_x =
          deviatoric ? catalog[kStressX0] : std::vector<double>(eps.size(), 0.0);
      for (std::size_t i = 0; i < eps.size(); ++i) {
        strain.push_back(eps[i]);
        stress.push_back(sigma_y[i] - sigma_x[i]);
      }
      report.smft_source = "/catalog onsets (strain_y0, stress_y_minus)";
    }
    report.smft_source += deviatoric ? ", sigma_y - sigma_x" : ", sigma_y";
    report.smft = fitSmft(strain, stress, options.smft_origin);
  });
}

void collectDetails(const Catalog& catalog, const AnalysisOptions& options, RunReport& report) {
  RunDetails details;
  const double m = options.bins_per_decade;
  const auto addDensity = [&](const std::string& name, const std::string& unit,
                              const std::vector<double>& x) {
    attempt(report, "details[" + name + "]", [&] {
      details.densities.push_back({name, unit, logBinnedDensity(x, m)});
    });
  };
  const auto addConditional = [&](const std::string& name, const std::string& x_unit,
                                  const std::string& y_unit, const std::vector<double>& x,
                                  const std::vector<double>& y, double anchor) {
    attempt(report, "details[" + name + "]", [&] {
      const LogBins bins = LogBins::coveringValues(x, m, anchor);
      details.conditionals.push_back({name, x_unit, y_unit, conditionalAverage(x, y, bins)});
    });
  };
  const bool have_scales = report.particles && report.confining_stress;
  const double particles = have_scales ? *report.particles : nan;
  const double stress = have_scales ? *report.confining_stress : nan;
  const std::string energy_unit = rescaledUnit(unit(kEnergyDrop), options.energy_scaling);
  const std::string kinetic_unit = rescaledUnit(unit(kKineticPeak), options.kinetic_scaling);
  for (const format::Column* column : {&kEnergyDrop, &kKineticPeak, &kDuration}) {
    if (catalog.has(*column)) addDensity(name(*column), unit(*column), catalog[*column]);
  }
  if (have_scales && catalog.has(kEnergyDrop)) {
    addDensity("energy_drop_rescaled", energy_unit,
               options.energy_scaling.rescale(catalog[kEnergyDrop], particles, stress));
  }
  if (have_scales && catalog.has(kKineticPeak)) {
    addDensity("kinetic_peak_rescaled", kinetic_unit,
               options.kinetic_scaling.rescale(catalog[kKineticPeak], particles, stress));
  }
  // Stages A and B (Fig. 5): before and after a strain split (default: the median onset).
  if (catalog.has(kStrainY0)) {
    const std::vector<double>& strain = catalog[kStrainY0];
    details.stage_split = options.stage_split ? *options.stage_split : median(finiteValues(strain));
    for (const format::Column* column : {&kEnergyDrop, &kKineticPeak}) {
      if (!catalog.has(*column)) continue;
      std::vector<double> stage_a, stage_b;
      for (std::size_t i = 0; i < strain.size(); ++i) {
        (strain[i] < details.stage_split ? stage_a : stage_b).push_back(catalog[*column][i]);
      }
      addDensity(name(*column) + "_stage_A", unit(*column), stage_a);
      addDensity(name(*column) + "_stage_B", unit(*column), stage_b);
    }
  }
  if (have_scales && catalog.has(kEnergyDrop)) {
    const std::vector<double> energy =
        options.energy_scaling.rescale(catalog[kEnergyDrop], particles, stress);
    const double anchor =
        std::pow(10.0, sizeWindows(report.preset, stress, options).energy.log10_lower);
    if (catalog.has(kKineticPeak)) {
      addConditional("kinetic_rescaled_given_energy_rescaled", energy_unit, kinetic_unit, energy,
                     options.kinetic_scaling.rescale(catalog[kKineticPeak], particles, stress),
                     anchor);
    }
    if (catalog.has(kDuration)) {
      addConditional("duration_given_energy_rescaled", energy_unit, unit(kDuration), energy,
                     catalog[kDuration], anchor);
    }
    attempt(report, "details[energy_map]", [&] {
      details.energy_map = exponentMap(energy, options.map_points, options.minimum_events);
    });
  }
  if (have_scales && catalog.has(kKineticPeak)) {
    attempt(report, "details[kinetic_map]", [&] {
      details.kinetic_map =
          exponentMap(options.kinetic_scaling.rescale(catalog[kKineticPeak], particles, stress),
                      options.map_points, options.minimum_events);
    });
  }
  if (report.confining_stress && catalog.has(kStressDrop)) {
    std::vector<double> normalised = catalog[kStressDrop];
    for (double& value : normalised) value /= *report.confining_stress;
    addDensity("stress_drop_normalised", "1", normalised);
    if (catalog.has(kEnergyDrop)) {
      addConditional("energy_given_stress_drop", "1", unit(kEnergyDrop), normalised,
                     catalog[kEnergyDrop], 1.0);
    }
    if (catalog.has(kDissipation)) {
      addConditional("dissipation_given_stress_drop", "1", unit(kDissipation), normalised,
                     catalog[kDissipation], 1.0);
    }
  }
  if (catalog.has(kKineticPeak) && catalog.has(kEnergyDropSquared)) {
    addConditional("energy_squared_given_kinetic", unit(kKineticPeak), unit(kEnergyDropSquared),
                   catalog[kKineticPeak], catalog[kEnergyDropSquared], 1.0);
  }
  if (catalog.has(kStrainY0) && catalog.has(kStressDrop)) {
    const std::vector<double>& strain = catalog[kStrainY0];
    const std::vector<double>& drop = catalog[kStressDrop];
    std::vector<double> interval, previous, next;
    for (std::size_t k = 0; k + 1 < strain.size(); ++k) {
      interval.push_back(strain[k + 1] - strain[k]);
      previous.push_back(drop[k]);
      next.push_back(drop[k + 1]);
    }
    addConditional("interval_given_previous_drop", unit(kStressDrop), unit(kStrainY0), previous,
                   interval, 1.0);
    addConditional("interval_given_next_drop", unit(kStressDrop), unit(kStrainY0), next, interval,
                   1.0);
  }
  // Interevent curves and the KS plot per threshold; the completeness curve of Fig. S6a.
  for (const IntereventResult& result : report.interevents) {
    if (!result.set) continue;
    IntereventDetails curve;
    curve.threshold = result.set->threshold;
    attempt(report, "details[interevent]", [&] {
      curve.log_density = logBinnedDensity(result.set->rescaled, 0.5 * m);
      curve.linear_density =
          linearBinnedDensity(result.set->rescaled, options.interevent_bin_width);
      if (result.bi_test) ecdfOnGrid(result.bi_test->h, 201, curve.ecdf_h, curve.ecdf_value);
    });
    details.interevents.push_back(std::move(curve));
  }
  if (catalog.has(kStrainY0) && catalog.has(kKineticPeak)) {
    std::vector<double> strain, energy;
    finitePairs(catalog[kStrainY0], catalog[kKineticPeak], strain, energy);
    for (int tenth = 10; tenth >= 1; --tenth) {
      try {
        const double fraction = 0.1 * tenth;
        const double threshold = thresholdsForFractions(energy, {fraction}).front();
        const IntereventSet set = intereventSet(strain, energy, threshold, options.minimum_events);
        details.completeness.push_back(set.fraction_kept);
        details.completeness_ratio.push_back(set.first_quartile_ratio);
      } catch (const Error&) {
        // Too few events at this completeness: the curve ends here.
        break;
      }
    }
  }
  if (report.macro) details.windows = report.macro->windows;
  report.details = std::move(details);
}

} // namespace

SizeWindows sizeWindows(const std::string& preset, std::optional<double> confining_stress,
                        const AnalysisOptions& options) {
  SizeWindows windows;
  windows.high_pressure = confining_stress && *confining_stress >= options.high_pressure_from;
  windows.energy =
      windows.high_pressure ? options.energy_window_high_pressure : options.energy_window;
  windows.kinetic =
      windows.high_pressure ? options.kinetic_window_high_pressure : options.kinetic_window;
  windows.source = "options";
  if (const auto table = presetWindows(preset)) {
    if (options.preset_energy_window) windows.energy = table->energy;
    if (options.preset_kinetic_window) windows.kinetic = table->kinetic;
    if (options.preset_energy_window || options.preset_kinetic_window)
      windows.source = "preset " + preset;
  }
  return windows;
}

SizeExponents fitSizeExponents(const EventSizes& sizes, const SizeWindows& windows,
                               const AnalysisOptions& options, const std::string& where,
                               std::vector<Problem>& errors) {
  SizeExponents result;
  const auto need = [&where](bool has, const format::Column& column) {
    if (!has) throw Error("column '/catalog/" + name(column) + "' is missing from " + where);
  };
  const std::string energy_option =
      windows.high_pressure ? "--energy-window-high" : "--energy-window";
  const std::string kinetic_option =
      windows.high_pressure ? "--kinetic-window-high" : "--kinetic-window";
  attempt(errors, "kappa", [&] {
    need(sizes.has_energy, kEnergyDrop);
    result.kappa =
        fitExponent(name(kEnergyDrop), sizes.energy, options.energy_scaling, sizes.energy_scale,
                    windows.energy, windows.high_pressure, options, where, energy_option);
  });
  attempt(errors, "epsilon", [&] {
    need(sizes.has_kinetic, kKineticPeak);
    result.epsilon =
        fitExponent(name(kKineticPeak), sizes.kinetic, options.kinetic_scaling, sizes.kinetic_scale,
                    windows.kinetic, windows.high_pressure, options, where, kinetic_option);
  });
  // <K~ | Delta U~> and <T | Delta U~> in log bins tiling the Delta U~ window (section 3).
  const double lower = std::pow(10.0, windows.energy.log10_lower);
  const double upper = std::pow(10.0, windows.energy.log10_upper);
  const auto conditionalOnEnergy = [&](const std::vector<double>& value) {
    need(sizes.has_energy, kEnergyDrop);
    return conditionalAverage(
        sizes.energy, value, LogBins::coveringValues(sizes.energy, options.bins_per_decade, lower));
  };
  const auto inWindow = [&](const std::string& y) {
    return "<" + y + " | Delta U~> in log10 Delta U~ window " + describeWindow(windows.energy) +
           ": ";
  };
  attempt(errors, "gamma", [&] {
    need(sizes.has_kinetic, kKineticPeak);
    const ConditionalAverage average = conditionalOnEnergy(sizes.kinetic);
    attempt(errors, "gamma_weighted", [&] {
      try {
        result.gamma_weighted = fitConditionalExponent(average, lower, upper, true);
      } catch (const Error& error) {
        throw Error(inWindow("K~") + error.what());
      }
    });
    try {
      result.gamma = fitConditionalExponent(average, lower, upper, false);
    } catch (const Error& error) {
      throw Error(inWindow("K~") + error.what());
    }
  });
  attempt(errors, "duration_exponent", [&] {
    need(sizes.has_duration, kDuration);
    const ConditionalAverage average = conditionalOnEnergy(sizes.duration);
    try {
      result.duration_exponent = fitConditionalExponent(average, lower, upper, false);
    } catch (const Error& error) {
      throw Error(inWindow("T") + error.what());
    }
  });
  const auto& gamma = result.mainGamma(options);
  if (result.kappa && result.epsilon && gamma) {
    attempt(errors, "scaling_relation", [&] {
      result.scaling_relation = checkScalingRelation(
          {result.kappa->truncated.exponent, result.kappa->truncated.error},
          {result.epsilon->truncated.exponent, result.epsilon->truncated.error},
          {gamma->exponent, gamma->error});
    });
  } else {
    errors.push_back({"scaling_relation", "needs kappa, epsilon and gamma, and " +
                                              std::string(!result.kappa     ? "kappa"
                                                          : !result.epsilon ? "epsilon"
                                                                            : "gamma") +
                                              " could not be computed"});
  }
  return result;
}

RunReport analyzeRun(const std::string& path, const AnalysisOptions& options) {
  RunReport report;
  report.file = path;
  report.name = std::filesystem::path(path).stem().string();
  std::unique_ptr<RunReader> run;
  try {
    run = std::make_unique<RunReader>(path);
    report.preset = run->preset();
    report.format_version = run->formatVersion();
    if (report.format_version > RunReader::supported_format_version) {
      report.warnings.push_back("format_version " + std::to_string(report.format_version) +
                                " is newer than this reader (" +
                                std::to_string(RunReader::supported_format_version) +
                                "); columns are read by their docs/format.md names");
    }
  } catch (const std::exception& error) {
    report.errors.push_back({"file", error.what()});
    return report;
  }
  Catalog catalog;
  try {
    loadCatalog(*run, options, report, catalog);
    determineSample(*run, options, catalog, report);
  } catch (const std::exception& error) {
    report.errors.push_back({"file", error.what()});
    return report;
  }
  if (report.events == 0) {
    if (run->hasGroup("catalog")) {
      report.errors.push_back({"catalog", report.catalog_rows == 0
                                              ? "the catalog is empty (0 events)"
                                              : "no events are left after the selection (" +
                                                    std::to_string(report.catalog_rows) +
                                                    " rows)"});
    }
  } else {
    analyzeSizes(catalog, options, report);
    analyzeInterevents(catalog, options, report);
    analyzeCorrelations(catalog, options, report);
  }
  analyzeSmft(*run, catalog, options, report);
  if (options.details && report.events > 0) collectDetails(catalog, options, report);
  return report;
}

PooledCorrelations poolMacroCorrelations(const std::vector<RunReport>& reports,
                                         const AnalysisOptions& options) {
  PooledCorrelations pooled;
  std::vector<StrainWindow> windows;
  for (const RunReport& report : reports) {
    if (!report.macro) continue;
    ++pooled.runs;
    windows.insert(windows.end(), report.macro->windows.begin(), report.macro->windows.end());
  }
  pooled.windows = windows.size();
  const auto correlate = [&](const std::string& name, double StrainWindow::*quantity) {
    NamedCorrelation correlation;
    correlation.name = name;
    std::vector<double> modulus, other;
    for (const StrainWindow& window : windows) {
      if (std::isfinite(window.effective_modulus) && std::isfinite(window.*quantity)) {
        modulus.push_back(window.effective_modulus);
        other.push_back(window.*quantity);
      }
    }
    try {
      correlation.value = pearsonCorrelation(modulus, other, options.pearson_confidence);
    } catch (const std::exception& error) {
      pooled.errors.push_back(
          {"pooled_pearson[" + name + "]",
           "over " + std::to_string(modulus.size()) + " pooled windows: " + error.what()});
    }
    pooled.correlations.push_back(std::move(correlation));
  };
  correlate("modulus_rate", &StrainWindow::rate);
  correlate("modulus_reloading", &StrainWindow::mean_reloading);
  correlate("modulus_stress_change", &StrainWindow::mean_stress_change);
  return pooled;
}

} // namespace gavel::analysis
