#include "analysis/Report.hpp"

#include "analysis/WeibullRenewal.hpp"
#include "analysis/detail/JsonWriter.hpp"
#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace gavel::analysis {

using detail::JsonWriter;

ReportFormat parseReportFormat(const std::string& name) {
  if (name == "md" || name == "markdown") return ReportFormat::Markdown;
  if (name == "json") return ReportFormat::Json;
  if (name == "csv") return ReportFormat::Csv;
  throw Error("gavel analyze: --format must be md, json or csv, got '" + name + "'");
}

bool AnalysisReport::incomplete() const {
  for (const RunReport& run : runs) {
    if (!run.errors.empty()) return true;
  }
  for (const PooledGroup& group : pooled_exponents.groups) {
    if (!group.errors.empty()) return true;
  }
  return !pooled.errors.empty();
}

std::string formatWithError(double value, double error) {
  if (!std::isfinite(value)) return "—";
  char buffer[64];
  if (!std::isfinite(error) || !(error > 0.0)) {
    std::snprintf(buffer, sizeof buffer, "%.4g", value);
    return buffer;
  }
  // Decimals that leave one significant digit of error (two when it starts with 1).
  const int magnitude = static_cast<int>(std::floor(std::log10(error)));
  const double leading = error / std::pow(10.0, magnitude);
  int decimals = -magnitude + (leading < 1.95 ? 1 : 0);
  if (decimals < 0) decimals = 0;
  const double digits = std::round(error * std::pow(10.0, decimals));
  std::snprintf(buffer, sizeof buffer, "%.*f(%.0f)", decimals, value, digits);
  return buffer;
}

namespace {

// ---------------------------------------------------------------------------------------------
// JSON

void writeEstimate(JsonWriter& json, const std::string& name, const Estimate& estimate) {
  json.field(name, estimate.value).field(name + "_error", estimate.error);
}

void writePowerLaw(JsonWriter& json, const PowerLawFit& fit) {
  json.beginObject()
      .field("method", toString(fit.method))
      .field("exponent", fit.exponent)
      .field("error", fit.error)
      .field("events", fit.events)
      .field("x_min", fit.x_min)
      .field("x_max", fit.x_max)
      .field("log_likelihood", fit.log_likelihood)
      .endObject();
}

void writeExponent(JsonWriter& json, const ExponentResult& result) {
  json.beginObject()
      .field("variable", result.variable)
      .key("scaling")
      .beginObject()
      .field("gamma_N", result.scaling.gamma_N)
      .field("gamma_sigma", result.scaling.gamma_sigma)
      .endObject()
      .field("scale", result.scale)
      .field("window_log10",
             std::vector<double>{result.window.log10_lower, result.window.log10_upper})
      .field("window", std::vector<double>{result.truncated.x_min * result.scale,
                                           result.truncated.x_max * result.scale})
      .field("high_pressure_window", result.high_pressure)
      .field("events_in_window", result.truncated.events)
      .field("exponent", result.truncated.exponent)
      .field("error", result.truncated.error)
      .field("log_likelihood", result.truncated.log_likelihood);
  json.key("untruncated");
  if (result.untruncated)
    writePowerLaw(json, *result.untruncated);
  else
    json.null();
  json.endObject();
}

void writeLeastSquares(JsonWriter& json, const LeastSquaresExponent& fit) {
  json.beginObject()
      .field("method", fit.weighted ? "weighted" : "ols")
      .field("exponent", fit.exponent)
      .field("error", fit.error)
      .field("intercept_log10", fit.intercept)
      .field("intercept_log10_error", fit.intercept_error)
      .field("reduced_chi_squared", fit.reduced_chi_squared)
      .field("bins", fit.points)
      .field("events", fit.events)
      .field("x_range", std::vector<double>{fit.x_lower, fit.x_upper})
      .endObject();
}

template <class T, class Writer>
void writeOptional(JsonWriter& json, const std::string& name, const std::optional<T>& value,
                   Writer&& writer) {
  json.key(name);
  if (value)
    writer(json, *value);
  else
    json.null();
}

void writePearson(JsonWriter& json, const PearsonCorrelation& pearson) {
  json.beginObject()
      .field("r", pearson.r)
      .field("n", pearson.n)
      .field("t_statistic", pearson.t_statistic)
      .field("p_value", pearson.p_value)
      .field("confidence", pearson.confidence)
      .field("interval", std::vector<double>{pearson.lower, pearson.upper})
      .endObject();
}

void writeBiTest(JsonWriter& json, const BiTest& test) {
  json.beginObject()
      .field("range", toString(test.range))
      .field("events", test.events)
      .field("n", test.ks.n)
      .field("skipped", test.skipped)
      .field("ks_statistic", test.ks.statistic)
      .field("d_plus", test.ks.d_plus)
      .field("d_minus", test.ks.d_minus)
      .field("signed_deviation", test.ks.signed_deviation)
      .field("deviation_location", test.ks.deviation_location)
      .field("sign", std::string(1, test.sign))
      .field("p_value", test.p_value);
  json.key("critical_values").beginArray();
  for (const BiTestCriticalValue& level : test.critical_values) {
    json.beginObject()
        .field("confidence", level.confidence)
        .field("critical_value", level.critical_value)
        .field("asymptotic_critical_value", level.asymptotic_critical_value)
        .field("rejected", level.rejected)
        .endObject();
  }
  json.endArray().endObject();
}

void writeStretched(JsonWriter& json, const StretchedExponentialFit& fit) {
  json.beginObject()
      .field("form", toString(fit.form))
      .field("amplitude", fit.amplitude)
      .field("amplitude_error", fit.amplitude_error)
      .field("exponent", fit.exponent)
      .field("exponent_error", fit.exponent_error)
      .field("scale", fit.scale)
      .field("scale_error", fit.scale_error)
      .field("residual_sum_of_squares", fit.residual_sum_of_squares)
      .field("lags", std::vector<double>{static_cast<double>(fit.lag_min),
                                         static_cast<double>(fit.lag_max)})
      .endObject();
}

void writeDensity(JsonWriter& json, const BinnedDensity& density) {
  json.beginObject()
      .field("normalisation", toString(density.normalisation))
      .field("normalisation_count", density.normalisation_count)
      .field("lower_edge", density.lower_edge)
      .field("upper_edge", density.upper_edge)
      .field("centre", density.centre)
      .field("count", density.count)
      .field("density", density.density)
      .field("error", density.error)
      .endObject();
}

void writeConditional(JsonWriter& json, const ConditionalAverage& average) {
  json.beginObject()
      .field("lower_edge", average.lower_edge)
      .field("upper_edge", average.upper_edge)
      .field("centre", average.centre)
      .field("count", average.count)
      .field("mean", average.mean)
      .field("standard_deviation", average.standard_deviation)
      .field("standard_error", average.standard_error)
      .endObject();
}

void writeMap(JsonWriter& json, const ExponentMap& map) {
  const auto rows = [](const Eigen::MatrixXd& matrix) {
    std::vector<std::vector<double>> out(static_cast<std::size_t>(matrix.rows()));
    for (Eigen::Index i = 0; i < matrix.rows(); ++i) {
      for (Eigen::Index j = 0; j < matrix.cols(); ++j) out[i].push_back(matrix(i, j));
    }
    return out;
  };
  json.beginObject().field("x_min", map.x_min).field("x_max", map.x_max);
  for (const auto& [name, matrix] :
       {std::pair<const char*, const Eigen::MatrixXd*>{"exponent", &map.exponent},
        {"error", &map.error},
        {"events", &map.events}}) {
    json.key(name).beginArray();
    for (const std::vector<double>& row : rows(*matrix)) json.value(row);
    json.endArray();
  }
  json.field("untruncated_exponent", map.untruncated_exponent)
      .field("untruncated_error", map.untruncated_error)
      .endObject();
}

void writeDetails(JsonWriter& json, const RunDetails& details, const RunReport& run) {
  json.beginObject();
  json.key("densities").beginObject();
  for (const NamedDensity& density : details.densities) {
    json.key(density.name);
    writeDensity(json, density.density);
  }
  json.endObject();
  json.key("density_units").beginObject();
  for (const NamedDensity& density : details.densities) json.field(density.name, density.unit);
  json.endObject();
  json.key("conditional_averages").beginObject();
  for (const NamedConditional& conditional : details.conditionals) {
    json.key(conditional.name);
    writeConditional(json, conditional.average);
  }
  json.endObject();
  writeOptional(json, "energy_map", details.energy_map, writeMap);
  writeOptional(json, "kinetic_map", details.kinetic_map, writeMap);
  json.key("interevent").beginArray();
  for (const IntereventDetails& curve : details.interevents) {
    json.beginObject().field("threshold", curve.threshold);
    json.key("log_density");
    writeDensity(json, curve.log_density);
    json.key("linear_density");
    writeDensity(json, curve.linear_density);
    json.field("ecdf_h", curve.ecdf_h).field("ecdf_value", curve.ecdf_value).endObject();
  }
  json.endArray();
  json.key("completeness")
      .beginObject()
      .field("fraction_kept", details.completeness)
      .field("first_quartile_ratio", details.completeness_ratio)
      .endObject();
  json.field("stage_split", details.stage_split);
  json.key("windows").beginObject();
  std::vector<double> begin, end, rate, modulus, reloading, change;
  std::vector<std::size_t> events;
  for (const StrainWindow& window : details.windows) {
    begin.push_back(window.strain_begin);
    end.push_back(window.strain_end);
    events.push_back(window.events);
    rate.push_back(window.rate);
    modulus.push_back(window.effective_modulus);
    reloading.push_back(window.mean_reloading);
    change.push_back(window.mean_stress_change);
  }
  json.field("strain_begin", begin)
      .field("strain_end", end)
      .field("events", events)
      .field("rate", rate)
      .field("effective_modulus", modulus)
      .field("mean_reloading", reloading)
      .field("mean_stress_change", change)
      .endObject();
  json.key("autocorrelation").beginObject();
  for (const AutocorrelationResult& acf : run.autocorrelations) json.field(acf.series, acf.acf);
  json.endObject();
  json.endObject();
}

void writeProblems(JsonWriter& json, const std::vector<Problem>& problems) {
  json.beginArray();
  for (const Problem& problem : problems) {
    json.beginObject()
        .field("statistic", problem.statistic)
        .field("message", problem.message)
        .endObject();
  }
  json.endArray();
}

void writeScalingRelation(JsonWriter& out, const ScalingRelationCheck& check) {
  out.beginObject();
  writeEstimate(out, "gamma_measured", check.gamma_measured);
  writeEstimate(out, "gamma_predicted", check.gamma_predicted);
  out.field("difference", check.difference)
      .field("difference_error", check.difference_error)
      .field("z", check.z);
  writeEstimate(out, "kappa_from_scaling", check.kappa_from_scaling);
  writeEstimate(out, "epsilon_from_scaling", check.epsilon_from_scaling);
  out.endObject();
}

void writeRun(JsonWriter& json, const RunReport& run, const AnalysisOptions& options) {
  const auto& gamma = run.mainGamma(options);
  const BiTest* bi = run.firstBiTest();
  json.beginObject()
      .field("file", run.file)
      .field("name", run.name)
      .field("preset", run.preset)
      .field("format_version", run.format_version)
      .field("particles", run.particles)
      .field("particles_source", run.particles_source)
      .field("confining_stress", run.confining_stress)
      .field("confining_stress_source", run.confining_stress_source)
      .field("windows_source", run.windows_source)
      .field("catalog_rows", run.catalog_rows)
      .field("events", run.events)
      .key("excluded")
      .beginObject()
      .field("restart_artefact", run.excluded_artefacts)
      .field("strain_range", run.excluded_strain_range)
      .endObject()
      .field("strain_interval", std::vector<double>{run.strain_first, run.strain_last});
  // The flat keys scripts read (docs/analysis.md); null where not computed.
  json.field("kappa", run.kappa ? run.kappa->truncated.exponent : NAN)
      .field("kappa_error", run.kappa ? run.kappa->truncated.error : NAN)
      .field("epsilon", run.epsilon ? run.epsilon->truncated.exponent : NAN)
      .field("epsilon_error", run.epsilon ? run.epsilon->truncated.error : NAN)
      .field("gamma", gamma ? gamma->exponent : NAN)
      .field("gamma_error", gamma ? gamma->error : NAN)
      .field("gamma_predicted",
             run.scaling_relation ? run.scaling_relation->gamma_predicted.value : NAN)
      .field("gamma_predicted_error",
             run.scaling_relation ? run.scaling_relation->gamma_predicted.error : NAN)
      .field("ks_statistic", bi ? bi->ks.statistic : NAN)
      .field("p_value", bi ? bi->p_value : NAN);
  json.key("bi_sign");
  if (bi)
    json.value(std::string(1, bi->sign));
  else
    json.null();
  writeOptional(json, "energy_exponent", run.kappa, writeExponent);
  writeOptional(json, "kinetic_exponent", run.epsilon, writeExponent);
  writeOptional(json, "gamma_fit", run.gamma, writeLeastSquares);
  writeOptional(json, "gamma_weighted_fit", run.gamma_weighted, writeLeastSquares);
  writeOptional(json, "duration_exponent", run.duration_exponent, writeLeastSquares);
  writeOptional(json, "scaling_relation", run.scaling_relation, writeScalingRelation);
  writeOptional(json, "energy_stress", run.energy_stress,
                [](JsonWriter& out, const EnergyStressResult& result) {
                  out.beginObject()
                      .field("energy_per_stress_drop", result.energy_per_stress_drop)
                      .field("dissipation_per_stress_drop", result.dissipation_per_stress_drop)
                      .field("energy_coefficient", result.energy_coefficient)
                      .field("dissipation_coefficient", result.dissipation_coefficient)
                      .field("events", result.events)
                      .endObject();
                });
  json.key("interevent").beginArray();
  for (const IntereventResult& result : run.interevents) {
    json.beginObject().field("target_fraction", result.target_fraction);
    if (result.set) {
      const IntereventSet& set = *result.set;
      json.field("threshold", set.threshold)
          .field("events_kept", set.events_kept)
          .field("fraction_kept", set.fraction_kept)
          .field("mean_interval", set.mean_interval)
          .field("first_quartile_fraction", set.first_quartile_fraction)
          .field("first_quartile_ratio", set.first_quartile_ratio);
    }
    writeOptional(json, "bi_test", result.bi_test, writeBiTest);
    json.endObject();
  }
  json.endArray();
  json.field("first_quartile_ratio_mean", run.first_quartile_ratio_mean);
  json.key("autocorrelation")
      .beginObject()
      .field("estimator", toString(options.acf_estimator))
      .field("lags", std::vector<double>{static_cast<double>(options.acf_lag_min),
                                         static_cast<double>(options.acf_lag_max)});
  for (const AutocorrelationResult& acf : run.autocorrelations) {
    json.key(acf.series).beginObject();
    if (acf.acf.size() > options.acf_lag_min) {
      json.field("c_lag_min", acf.acf[options.acf_lag_min]).field("c_lag_max", acf.acf.back());
    }
    writeOptional(json, "literal", acf.literal, writeStretched);
    writeOptional(json, "scaled", acf.scaled, writeStretched);
    json.endObject();
  }
  json.endObject();
  json.key("windowed_macro").beginObject().field("width", options.macro_window);
  json.field("windows", run.macro ? run.macro->windows.size() : std::size_t{0});
  json.key("correlations").beginObject();
  for (const NamedCorrelation& correlation : run.macro_correlations) {
    writeOptional(json, correlation.name, correlation.value, writePearson);
  }
  json.endObject().endObject();
  writeOptional(json, "time_predictability", run.time_predictability,
                [](JsonWriter& out, const TimePredictability& result) {
                  out.beginObject();
                  writeOptional(out, "previous_log_pearson", result.previous_log, writePearson);
                  writeOptional(out, "next_log_pearson", result.next_log, writePearson);
                  writeOptional(out, "previous_exponent", result.previous_exponent,
                                writeLeastSquares);
                  writeOptional(out, "next_exponent", result.next_exponent, writeLeastSquares);
                  out.endObject();
                });
  json.key("smft");
  if (run.smft) {
    json.beginObject()
        .field("source", run.smft_source)
        .field("critical_stress", run.smft->critical_stress)
        .field("critical_stress_error", run.smft->critical_stress_error)
        .field("strain_scale", run.smft->strain_scale)
        .field("strain_scale_error", run.smft->strain_scale_error)
        .field("strain_origin", run.smft->strain_origin)
        .field("strain_origin_error", run.smft->strain_origin_error)
        .field("origin_fitted", run.smft->origin_fitted)
        .field("points", run.smft->points)
        .field("residual_sum_of_squares", run.smft->residual_sum_of_squares)
        .endObject();
  } else {
    json.null();
  }
  json.key("warnings").beginArray();
  for (const std::string& warning : run.warnings) json.value(warning);
  json.endArray();
  json.key("errors");
  writeProblems(json, run.errors);
  if (run.details) {
    json.key("details");
    writeDetails(json, *run.details, run);
  }
  json.endObject();
}

void writeSpread(JsonWriter& json, const ExponentSpread& spread) {
  json.beginObject()
      .field("runs", spread.runs)
      .field("mean", spread.mean)
      .field("standard_deviation", spread.standard_deviation)
      .field("standard_error", spread.standard_error)
      .endObject();
}

/// One pooled group (docs/analysis.md, "pooled.groups").
void writeGroup(JsonWriter& json, const PooledGroup& group, const std::vector<RunReport>& runs,
                const AnalysisOptions& options) {
  const SizeExponents& fit = group.exponents;
  const auto& gamma = fit.mainGamma(options);
  std::vector<std::string> names, files;
  for (std::size_t index : group.runs) {
    names.push_back(runs[index].name);
    files.push_back(runs[index].file);
  }
  json.beginObject()
      .field("label", group.label)
      .field("preset", group.preset)
      .field("particles", group.particles)
      .field("confining_stress", group.confining_stress)
      .field("strain_rate", group.strain_rate);
  for (const auto& [key, texts] : {std::pair{"runs", &names}, std::pair{"files", &files}}) {
    json.key(key).beginArray();
    for (const std::string& text : *texts) json.value(text);
    json.endArray();
  }
  json.field("events", group.events)
      .field("events_per_run", group.events_per_run)
      .field("windows_source", group.windows.source)
      .field("fitted", group.fitted)
      .field("kappa", fit.kappa ? fit.kappa->truncated.exponent : NAN)
      .field("kappa_error", fit.kappa ? fit.kappa->truncated.error : NAN)
      .field("epsilon", fit.epsilon ? fit.epsilon->truncated.exponent : NAN)
      .field("epsilon_error", fit.epsilon ? fit.epsilon->truncated.error : NAN)
      .field("gamma", gamma ? gamma->exponent : NAN)
      .field("gamma_error", gamma ? gamma->error : NAN)
      .field("gamma_predicted",
             fit.scaling_relation ? fit.scaling_relation->gamma_predicted.value : NAN)
      .field("gamma_predicted_error",
             fit.scaling_relation ? fit.scaling_relation->gamma_predicted.error : NAN);
  writeOptional(json, "energy_exponent", fit.kappa, writeExponent);
  writeOptional(json, "kinetic_exponent", fit.epsilon, writeExponent);
  writeOptional(json, "gamma_fit", fit.gamma, writeLeastSquares);
  writeOptional(json, "gamma_weighted_fit", fit.gamma_weighted, writeLeastSquares);
  writeOptional(json, "duration_exponent", fit.duration_exponent, writeLeastSquares);
  writeOptional(json, "scaling_relation", fit.scaling_relation, writeScalingRelation);
  json.key("spread").beginObject();
  writeOptional(json, "kappa", group.kappa_spread, writeSpread);
  writeOptional(json, "epsilon", group.epsilon_spread, writeSpread);
  writeOptional(json, "gamma", group.gamma_spread, writeSpread);
  json.endObject().key("errors");
  writeProblems(json, group.errors);
  if (!group.densities.empty()) {
    json.key("details").beginObject().key("densities").beginObject();
    for (const NamedDensity& density : group.densities) {
      json.key(density.name);
      writeDensity(json, density.density);
    }
    json.endObject().key("density_units").beginObject();
    for (const NamedDensity& density : group.densities) json.field(density.name, density.unit);
    json.endObject().endObject();
  }
  json.endObject();
}

void writeOptions(JsonWriter& json, const AnalysisOptions& options) {
  const auto window = [](const LogWindow& w) {
    return std::vector<double>{w.log10_lower, w.log10_upper};
  };
  json.beginObject()
      .field("energy_window", window(options.energy_window))
      .field("energy_window_high_pressure", window(options.energy_window_high_pressure))
      .field("kinetic_window", window(options.kinetic_window))
      .field("kinetic_window_high_pressure", window(options.kinetic_window_high_pressure))
      .field("high_pressure_from", options.high_pressure_from)
      .field("energy_scaling", std::vector<double>{options.energy_scaling.gamma_N,
                                                   options.energy_scaling.gamma_sigma})
      .field("kinetic_scaling", std::vector<double>{options.kinetic_scaling.gamma_N,
                                                    options.kinetic_scaling.gamma_sigma})
      .field("bins_per_decade", options.bins_per_decade)
      .field("minimum_events", options.minimum_events)
      .field("weighted_gamma", options.weighted_gamma)
      .field("interevent_fractions", options.interevent_fractions)
      .field("interevent_thresholds", options.interevent_thresholds)
      .field("bi_range", toString(options.bi_range))
      .field("confidence_levels", options.confidence_levels)
      .field("acf_estimator", toString(options.acf_estimator))
      .field("acf_lags", std::vector<double>{static_cast<double>(options.acf_lag_min),
                                             static_cast<double>(options.acf_lag_max)})
      .field("macro_window", options.macro_window)
      .field("pearson_confidence", options.pearson_confidence)
      .field("smft_stress", options.smft_stress == SmftStress::Deviatoric ? "deviatoric" : "axial")
      .field("smft_origin", options.smft_origin)
      .field("exclude_restart_artefacts", options.exclude_restart_artefacts)
      .field("strain_min", options.strain_min)
      .field("strain_max", options.strain_max)
      .field("confining_stress", options.confining_stress)
      .field("particles", options.particles)
      .endObject();
}

// ---------------------------------------------------------------------------------------------
// Markdown

std::string number(double value, const char* format = "%.4g") {
  if (!std::isfinite(value)) return "—";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string pearsonCell(const std::optional<PearsonCorrelation>& pearson) {
  if (!pearson) return "—";
  return number(pearson->r, "%.3f") + " [" + number(pearson->lower, "%.2f") + ", " +
         number(pearson->upper, "%.2f") + "], p = " + number(pearson->p_value, "%.2g") +
         ", n = " + std::to_string(pearson->n);
}

std::string fractionLabel(const IntereventResult& result) {
  if (std::isnan(result.target_fraction)) return "K_th given";
  return number(100.0 * result.target_fraction, "%.0f") + " %";
}

} // namespace

void writeJson(std::ostream& out, const AnalysisReport& report) {
  JsonWriter json(out);
  json.beginObject()
      .key("gavel_analysis")
      .beginObject()
      .field("schema_version", report_schema_version)
      .field("command", "gavel analyze")
      .endObject();
  json.key("options");
  writeOptions(json, report.options);
  json.key("runs").beginArray();
  for (const RunReport& run : report.runs) writeRun(json, run, report.options);
  json.endArray();
  json.key("pooled")
      .beginObject()
      .field("runs", report.pooled.runs)
      .field("windows", report.pooled.windows)
      .key("correlations")
      .beginObject();
  for (const NamedCorrelation& correlation : report.pooled.correlations) {
    writeOptional(json, correlation.name, correlation.value, writePearson);
  }
  json.endObject().key("errors");
  writeProblems(json, report.pooled.errors);
  json.key("groups").beginArray();
  for (const PooledGroup& group : report.pooled_exponents.groups)
    writeGroup(json, group, report.runs, report.options);
  json.endArray().key("not_pooled");
  writeProblems(json, report.pooled_exponents.not_pooled);
  json.endObject();
  bool details = false;
  for (const RunReport& run : report.runs) details = details || run.details.has_value();
  if (details) {
    // The Weibull renewal curves of Fig. 9 in both forms (docs/statistics.md section 4).
    std::vector<double> x;
    for (int i = 1; i <= 400; ++i) x.push_back(std::pow(10.0, -3.0 + 4.0 * i / 400.0));
    json.key("curves").beginObject().field("x", x).field("theta",
                                                         std::vector<double>{0.0, 0.5, 1.0});
    for (const WeibullForm form : {WeibullForm::Paper, WeibullForm::UnitMean}) {
      json.key("weibull_" + toString(form)).beginArray();
      for (const double theta : {0.0, 0.5, 1.0}) {
        const WeibullRenewal model(theta, form);
        std::vector<double> density;
        for (double value : x) density.push_back(model.density(value));
        json.value(density);
      }
      json.endArray();
    }
    json.endObject();
  }
  json.endObject();
}

std::string runJson(const RunReport& run, const AnalysisOptions& options) {
  std::ostringstream out;
  JsonWriter json(out);
  writeRun(json, run, options);
  return out.str();
}

std::string optionsJson(const AnalysisOptions& options) {
  std::ostringstream out;
  JsonWriter json(out);
  writeOptions(json, options);
  return out.str();
}

void writeMarkdown(std::ostream& out, const AnalysisReport& report) {
  const AnalysisOptions& options = report.options;
  out << "# gavel analysis\n\n";
  out << "Windows (log10 of the rescaled sizes): Delta U~ " << options.energy_window.log10_lower
      << " to " << options.energy_window.log10_upper
      << " (sigma_x >= " << number(options.high_pressure_from, "%.3g")
      << " N/m: " << options.energy_window_high_pressure.log10_lower << " to "
      << options.energy_window_high_pressure.log10_upper << "), K~ "
      << options.kinetic_window.log10_lower << " to " << options.kinetic_window.log10_upper << " ("
      << options.kinetic_window_high_pressure.log10_lower << " to "
      << options.kinetic_window_high_pressure.log10_upper << "). Rescaling Delta U~ = Delta U / "
      << "(N^" << options.energy_scaling.gamma_N << " sigma_x^"
      << options.energy_scaling.gamma_sigma << "), K~ = K / (N^" << options.kinetic_scaling.gamma_N
      << " sigma_x^" << options.kinetic_scaling.gamma_sigma
      << "). Errors in brackets: one standard deviation "
      << "(curvature of the likelihood for kappa and epsilon, OLS for gamma).\n\n";

  out << "## Exponents (Table II)\n\n";
  out << "| run | N | sigma_x (N/m) | events | in windows (Delta U, K) | kappa | epsilon | gamma "
         "(LS) "
         "| (1-kappa)/(1-epsilon) | z | <T|Delta U~> exponent |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RunReport& run : report.runs) {
    const auto& gamma = run.mainGamma(options);
    out << "| " << run.name << " | " << (run.particles ? number(*run.particles, "%.0f") : "—")
        << " | " << (run.confining_stress ? number(*run.confining_stress, "%.3g") : "—") << " | "
        << run.events << " | " << (run.kappa ? std::to_string(run.kappa->truncated.events) : "—")
        << ", " << (run.epsilon ? std::to_string(run.epsilon->truncated.events) : "—") << " | "
        << (run.kappa ? formatWithError(run.kappa->truncated.exponent, run.kappa->truncated.error)
                      : "—")
        << " | "
        << (run.epsilon
                ? formatWithError(run.epsilon->truncated.exponent, run.epsilon->truncated.error)
                : "—")
        << " | " << (gamma ? formatWithError(gamma->exponent, gamma->error) : "—") << " | "
        << (run.scaling_relation ? formatWithError(run.scaling_relation->gamma_predicted.value,
                                                   run.scaling_relation->gamma_predicted.error)
                                 : "—")
        << " | " << (run.scaling_relation ? number(run.scaling_relation->z, "%+.2f") : "—") << " | "
        << (run.duration_exponent
                ? formatWithError(run.duration_exponent->exponent, run.duration_exponent->error)
                : "—")
        << " |\n";
  }
  out << "\nz = (gamma_LS - (1-kappa)/(1-epsilon)) / (errors in quadrature). Untruncated "
         "estimator above the lower window edge, for comparison: ";
  bool first = true;
  for (const RunReport& run : report.runs) {
    if (!run.kappa || !run.epsilon || !run.kappa->untruncated || !run.epsilon->untruncated)
      continue;
    out << (first ? "" : "; ") << run.name << " kappa "
        << formatWithError(run.kappa->untruncated->exponent, run.kappa->untruncated->error)
        << ", epsilon "
        << formatWithError(run.epsilon->untruncated->exponent, run.epsilon->untruncated->error);
    first = false;
  }
  out << (first ? "none computed" : "") << ".\n\n";

  const PooledExponents& pooled = report.pooled_exponents;
  if (!pooled.groups.empty()) {
    out << "## Pooled exponents\n\n";
    out << "Runs of one preset, N, sigma_x and strain rate form a group; the exponents of a group "
           "of two or more runs are fitted on the union of their events (each rescaled with its "
           "own run's N and sigma_x), in the same windows with the same estimators. Runs of "
           "different groups are never pooled together.\n\n";
    out << "| group | runs | events (sum) | in windows (Delta U, K) | kappa | epsilon | gamma (LS) "
           "| (1-kappa)/(1-epsilon) | z |\n";
    out << "|---|---|---|---|---|---|---|---|---|\n";
    for (const PooledGroup& group : pooled.groups) {
      std::string names;
      for (std::size_t index : group.runs) {
        names += (names.empty() ? "" : ", ") + report.runs[index].name + " (" +
                 std::to_string(report.runs[index].events) + ")";
      }
      const SizeExponents& fit = group.exponents;
      const auto& gamma = fit.mainGamma(options);
      out << "| " << group.label << " | " << names << " | " << group.events << " | ";
      if (!group.fitted) {
        out << "one run: its own row above | — | — | — | — | — |\n";
        continue;
      }
      out << (fit.kappa ? std::to_string(fit.kappa->truncated.events) : "—") << ", "
          << (fit.epsilon ? std::to_string(fit.epsilon->truncated.events) : "—") << " | "
          << (fit.kappa ? formatWithError(fit.kappa->truncated.exponent, fit.kappa->truncated.error)
                        : "—")
          << " | "
          << (fit.epsilon
                  ? formatWithError(fit.epsilon->truncated.exponent, fit.epsilon->truncated.error)
                  : "—")
          << " | " << (gamma ? formatWithError(gamma->exponent, gamma->error) : "—") << " | "
          << (fit.scaling_relation ? formatWithError(fit.scaling_relation->gamma_predicted.value,
                                                     fit.scaling_relation->gamma_predicted.error)
                                   : "—")
          << " | " << (fit.scaling_relation ? number(fit.scaling_relation->z, "%+.2f") : "—")
          << " |\n";
    }
    out << "\nSpread of the per-run exponents across the runs of a group that have them: mean, "
           "sample standard deviation, standard error (sd/sqrt(n)), n runs.\n\n";
    out << "| group | kappa | epsilon | gamma |\n|---|---|---|---|\n";
    for (const PooledGroup& group : pooled.groups) {
      if (!group.fitted) continue;
      const auto cell = [](const std::optional<ExponentSpread>& spread) {
        if (!spread) return std::string("— (fewer than 2 runs with a fit)");
        return number(spread->mean, "%.4g") + ", sd " + number(spread->standard_deviation, "%.2g") +
               ", se " + number(spread->standard_error, "%.2g") + ", n " +
               std::to_string(spread->runs);
      };
      out << "| " << group.label << " | " << cell(group.kappa_spread) << " | "
          << cell(group.epsilon_spread) << " | " << cell(group.gamma_spread) << " |\n";
    }
    for (const Problem& problem : pooled.not_pooled) {
      out << "\n- " << problem.statistic << " not pooled: " << problem.message;
    }
    out << "\n\n";
  }

  out << "## Interevent strains and Bi test\n\n";
  out << "Interevent strains Delta eps_y between events with K >= K_th, rescaled by their mean; "
         "f/(1/4) is the fraction below ln(4/3) over its Poisson value. Bi test ("
      << toString(options.bi_range) << " h values) against Uniform(0,1), exact Kolmogorov "
      << "p-value; S = regular, Z = clustered.\n\n";
  out << "| run | kept | K_th (J) | events | <Delta eps> | f/(1/4) | n(h) | D | p | sign |";
  for (double confidence : options.confidence_levels) {
    out << " D_crit " << number(100.0 * confidence, "%.4g") << " % |";
  }
  out << "\n|---|---|---|---|---|---|---|---|---|---|";
  for (std::size_t i = 0; i < options.confidence_levels.size(); ++i) out << "---|";
  out << "\n";
  for (const RunReport& run : report.runs) {
    for (const IntereventResult& result : run.interevents) {
      out << "| " << run.name << " | " << fractionLabel(result) << " | ";
      if (result.set) {
        out << number(result.set->threshold, "%.3g") << " | " << result.set->events_kept << " | "
            << number(result.set->mean_interval, "%.3g") << " | "
            << number(result.set->first_quartile_ratio, "%.3f") << " | ";
      } else {
        out << "— | — | — | — | ";
      }
      if (result.bi_test) {
        const BiTest& test = *result.bi_test;
        out << test.ks.n << " | " << number(test.ks.statistic, "%.4f") << " | "
            << number(test.p_value, "%.3g") << " | " << test.sign << " |";
        for (const BiTestCriticalValue& level : test.critical_values) {
          out << " " << number(level.critical_value, "%.4f")
              << (level.rejected ? " rejected" : " not rejected") << " |";
        }
      } else {
        out << "— | — | — | — |";
        for (std::size_t i = 0; i < options.confidence_levels.size(); ++i) out << " — |";
      }
      out << "\n";
    }
  }
  out << "\nMean f/(1/4) over the thresholds (Fig. S6b): ";
  first = true;
  for (const RunReport& run : report.runs) {
    out << (first ? "" : "; ") << run.name << " "
        << (run.first_quartile_ratio_mean ? number(*run.first_quartile_ratio_mean, "%.3f") : "—");
    first = false;
  }
  out << ".\n\n";

  out << "## Correlations\n\n";
  out << "Autocorrelation of sigma_y(t-) and sigma_y(t+) (" << toString(options.acf_estimator)
      << " estimator), fitted on j = " << options.acf_lag_min << " ... " << options.acf_lag_max
      << ": literal A exp(-j^xi) and scaled A exp(-(j/tau)^xi).\n\n";
  out << "| run | series | C(" << options.acf_lag_min << ") | C(" << options.acf_lag_max
      << ") | A (literal) | xi (literal) | A (scaled) | tau (scaled) | xi (scaled) |\n";
  out << "|---|---|---|---|---|---|---|---|---|\n";
  for (const RunReport& run : report.runs) {
    for (const AutocorrelationResult& acf : run.autocorrelations) {
      out << "| " << run.name << " | " << acf.series << " | "
          << (acf.acf.size() > options.acf_lag_min ? number(acf.acf[options.acf_lag_min], "%.3f")
                                                   : "—")
          << " | " << (acf.acf.empty() ? "—" : number(acf.acf.back(), "%.3f")) << " | ";
      if (acf.literal) {
        out << formatWithError(acf.literal->amplitude, acf.literal->amplitude_error) << " | "
            << formatWithError(acf.literal->exponent, acf.literal->exponent_error) << " | ";
      } else {
        out << "— | — | ";
      }
      if (acf.scaled) {
        out << formatWithError(acf.scaled->amplitude, acf.scaled->amplitude_error) << " | "
            << formatWithError(acf.scaled->scale, acf.scaled->scale_error) << " | "
            << formatWithError(acf.scaled->exponent, acf.scaled->exponent_error) << " |\n";
      } else {
        out << "— | — | — |\n";
      }
    }
  }
  out << "\nPearson correlations with the effective modulus E_y over strain windows of "
      << options.macro_window << " (windows with at least " << options.minimum_events
      << " events; r [" << number(100.0 * options.pearson_confidence, "%.0f")
      << " % Fisher interval], two-sided p):\n\n";
  out << "| run | windows | rho(E_y, r) | rho(E_y, <Delta sigma_y^r>) | rho(E_y, <Delta sigma_y>) "
         "|\n";
  out << "|---|---|---|---|---|\n";
  const auto correlationRow = [&out](const std::string& name, std::size_t windows,
                                     const std::vector<NamedCorrelation>& correlations) {
    out << "| " << name << " | " << windows << " |";
    for (const char* key : {"modulus_rate", "modulus_reloading", "modulus_stress_change"}) {
      std::optional<PearsonCorrelation> value;
      for (const NamedCorrelation& correlation : correlations) {
        if (correlation.name == key) value = correlation.value;
      }
      out << " " << pearsonCell(value) << " |";
    }
    out << "\n";
  };
  for (const RunReport& run : report.runs) {
    correlationRow(run.name, run.macro ? run.macro->windows.size() : 0, run.macro_correlations);
  }
  if (report.runs.size() > 1) {
    correlationRow("pooled (" + std::to_string(report.pooled.runs) + " runs)",
                   report.pooled.windows, report.pooled.correlations);
  }
  out << "\nTime predictability (Fig. 10 c, d): Pearson r of log Delta eps_k with the log stress "
         "drop of the previous avalanche k and of the next one k+1, and the exponent of "
         "<Delta eps | Delta sigma_y>:\n\n";
  out << "| run | r (previous) | exponent (previous) | r (next) | exponent (next) |\n";
  out << "|---|---|---|---|---|\n";
  for (const RunReport& run : report.runs) {
    out << "| " << run.name << " | ";
    if (run.time_predictability) {
      const TimePredictability& tp = *run.time_predictability;
      out << pearsonCell(tp.previous_log) << " | "
          << (tp.previous_exponent
                  ? formatWithError(tp.previous_exponent->exponent, tp.previous_exponent->error)
                  : "—")
          << " | " << pearsonCell(tp.next_log) << " | "
          << (tp.next_exponent
                  ? formatWithError(tp.next_exponent->exponent, tp.next_exponent->error)
                  : "—")
          << " |\n";
    } else {
      out << "— | — | — | — |\n";
    }
  }

  out << "\n## SMFT stress-strain fit\n\n";
  out << "sigma(eps) = sigma_c [1 - exp(-(eps - eps_origin)/eps0)] (paper Eq. critSMFT), "
         "unweighted least squares.\n\n";
  out << "| run | data | sigma_c (N/m) | eps0 | eps_origin | points |\n|---|---|---|---|---|---|\n";
  for (const RunReport& run : report.runs) {
    out << "| " << run.name << " | ";
    if (run.smft) {
      out << run.smft_source << " | "
          << formatWithError(run.smft->critical_stress, run.smft->critical_stress_error) << " | "
          << formatWithError(run.smft->strain_scale, run.smft->strain_scale_error) << " | "
          << (run.smft->origin_fitted
                  ? formatWithError(run.smft->strain_origin, run.smft->strain_origin_error)
                  : number(run.smft->strain_origin) + " (fixed)")
          << " | " << run.smft->points << " |\n";
    } else {
      out << "— | — | — | — | — |\n";
    }
  }

  out << "\n## Runs\n\n";
  for (const RunReport& run : report.runs) {
    out << "- " << run.name << " (" << run.file << ")"
        << (run.preset.empty() ? "" : ", preset " + run.preset) << ": " << run.catalog_rows
        << " catalog rows, " << run.events << " analysed";
    if (run.excluded_artefacts + run.excluded_strain_range > 0) {
      out << " (" << run.excluded_artefacts << " restart artefacts and "
          << run.excluded_strain_range << " outside the strain range left out)";
    }
    if (run.events > 0) {
      out << ", onset strains " << number(run.strain_first) << " to " << number(run.strain_last);
    }
    if (run.particles) out << "; N from " << run.particles_source;
    if (run.confining_stress) out << "; sigma_x from " << run.confining_stress_source;
    if (run.windows_source.rfind("preset ", 0) == 0)
      out << "; power-law windows of the " << run.windows_source.substr(7)
          << " preset (the paper's hold too few of its events)";
    out << ".\n";
  }

  bool any_problem = !report.pooled.errors.empty();
  for (const PooledGroup& group : report.pooled_exponents.groups)
    any_problem |= !group.errors.empty();
  for (const RunReport& run : report.runs)
    any_problem |= !run.errors.empty() || !run.warnings.empty();
  if (any_problem) {
    out << "\n## Problems\n\n";
    for (const RunReport& run : report.runs) {
      for (const Problem& problem : run.errors) {
        out << "- " << run.name << ": " << problem.statistic << " not computed: " << problem.message
            << "\n";
      }
      for (const std::string& warning : run.warnings) {
        out << "- " << run.name << ": warning: " << warning << "\n";
      }
    }
    for (const Problem& problem : report.pooled.errors) {
      out << "- pooled: " << problem.statistic << " not computed: " << problem.message << "\n";
    }
    for (const PooledGroup& group : report.pooled_exponents.groups) {
      for (const Problem& problem : group.errors) {
        out << "- pooled (" << group.label << "): " << problem.statistic
            << " not computed: " << problem.message << "\n";
      }
    }
  }
}

void writeCsv(std::ostream& out, const AnalysisReport& report) {
  const AnalysisOptions& options = report.options;
  const auto cell = [](double value) {
    return std::isfinite(value) ? JsonWriter::number(value) : std::string();
  };
  const auto quoted = [](const std::string& text) {
    std::string escaped = "\"";
    for (char c : text) escaped += c == '"' ? std::string("\"\"") : std::string(1, c);
    return escaped + "\"";
  };
  out << "file,name,preset,particles,confining_stress,catalog_rows,events,kappa,kappa_error,"
         "kappa_events,epsilon,epsilon_error,epsilon_events,gamma,gamma_error,gamma_predicted,"
         "gamma_predicted_error,scaling_z,duration_exponent,duration_exponent_error,ks_statistic,"
         "p_value,bi_sign,first_quartile_ratio_mean,xi_minus_literal,xi_minus_literal_error,"
         "xi_plus_literal,xi_plus_literal_error,rho_modulus_rate,rho_modulus_reloading,"
         "rho_modulus_stress_change,smft_critical_stress,smft_critical_stress_error,"
         "smft_strain_scale,smft_strain_scale_error,errors,row,group,group_runs,kappa_mean,"
         "kappa_sd,kappa_se,epsilon_mean,epsilon_sd,epsilon_se,gamma_mean,gamma_sd,gamma_se\n";
  // The group of each run (pooled exponents), for the group columns.
  std::vector<const PooledGroup*> group_of(report.runs.size(), nullptr);
  for (const PooledGroup& group : report.pooled_exponents.groups) {
    for (std::size_t index : group.runs) group_of[index] = &group;
  }
  const auto spreadCells = [&cell](const std::optional<ExponentSpread>& spread) {
    if (!spread) return std::string(",,");
    return cell(spread->mean) + ',' + cell(spread->standard_deviation) + ',' +
           cell(spread->standard_error);
  };
  const auto groupCells = [&](const PooledGroup* group, bool pooled_row) {
    if (!group) return std::string(",,,,,,,,,,");
    return quoted(group->label) + ',' + std::to_string(group->runs.size()) + ',' +
           (pooled_row
                ? spreadCells(group->kappa_spread) + ',' + spreadCells(group->epsilon_spread) +
                      ',' + spreadCells(group->gamma_spread)
                : std::string(",,,,,,,,"));
  };
  std::size_t run_index = 0;
  for (const RunReport& run : report.runs) {
    const auto& gamma = run.mainGamma(options);
    const BiTest* bi = run.firstBiTest();
    const auto acfExponent = [&run](const char* series, bool error) {
      for (const AutocorrelationResult& acf : run.autocorrelations) {
        if (acf.series == series && acf.literal) {
          return error ? acf.literal->exponent_error : acf.literal->exponent;
        }
      }
      return static_cast<double>(NAN);
    };
    const auto correlation = [&run](const char* name) {
      for (const NamedCorrelation& c : run.macro_correlations) {
        if (c.name == name && c.value) return c.value->r;
      }
      return static_cast<double>(NAN);
    };
    out << quoted(run.file) << ',' << quoted(run.name) << ',' << quoted(run.preset) << ','
        << (run.particles ? cell(*run.particles) : "") << ','
        << (run.confining_stress ? cell(*run.confining_stress) : "") << ',' << run.catalog_rows
        << ',' << run.events << ',' << cell(run.kappa ? run.kappa->truncated.exponent : NAN) << ','
        << cell(run.kappa ? run.kappa->truncated.error : NAN) << ','
        << (run.kappa ? std::to_string(run.kappa->truncated.events) : "") << ','
        << cell(run.epsilon ? run.epsilon->truncated.exponent : NAN) << ','
        << cell(run.epsilon ? run.epsilon->truncated.error : NAN) << ','
        << (run.epsilon ? std::to_string(run.epsilon->truncated.events) : "") << ','
        << cell(gamma ? gamma->exponent : NAN) << ',' << cell(gamma ? gamma->error : NAN) << ','
        << cell(run.scaling_relation ? run.scaling_relation->gamma_predicted.value : NAN) << ','
        << cell(run.scaling_relation ? run.scaling_relation->gamma_predicted.error : NAN) << ','
        << cell(run.scaling_relation ? run.scaling_relation->z : NAN) << ','
        << cell(run.duration_exponent ? run.duration_exponent->exponent : NAN) << ','
        << cell(run.duration_exponent ? run.duration_exponent->error : NAN) << ','
        << cell(bi ? bi->ks.statistic : NAN) << ',' << cell(bi ? bi->p_value : NAN) << ','
        << (bi ? std::string(1, bi->sign) : "") << ','
        << (run.first_quartile_ratio_mean ? cell(*run.first_quartile_ratio_mean) : "") << ','
        << cell(acfExponent("stress_y_minus", false)) << ','
        << cell(acfExponent("stress_y_minus", true)) << ','
        << cell(acfExponent("stress_y_plus", false)) << ','
        << cell(acfExponent("stress_y_plus", true)) << ',' << cell(correlation("modulus_rate"))
        << ',' << cell(correlation("modulus_reloading")) << ','
        << cell(correlation("modulus_stress_change")) << ','
        << cell(run.smft ? run.smft->critical_stress : NAN) << ','
        << cell(run.smft ? run.smft->critical_stress_error : NAN) << ','
        << cell(run.smft ? run.smft->strain_scale : NAN) << ','
        << cell(run.smft ? run.smft->strain_scale_error : NAN) << ',' << run.errors.size()
        << ",run," << groupCells(group_of[run_index], false) << '\n';
    ++run_index;
  }
  // One row per pooled group of two or more runs: its exponents in the run columns.
  for (const PooledGroup& group : report.pooled_exponents.groups) {
    if (!group.fitted) continue;
    const SizeExponents& fit = group.exponents;
    const auto& gamma = fit.mainGamma(options);
    std::string files;
    std::size_t rows = 0;
    for (std::size_t index : group.runs) {
      files += (files.empty() ? "" : ";") + report.runs[index].file;
      rows += report.runs[index].catalog_rows;
    }
    out << quoted(files) << ',' << quoted("pooled") << ',' << quoted(group.preset) << ','
        << cell(group.particles) << ',' << cell(group.confining_stress) << ',' << rows << ','
        << group.events << ',' << cell(fit.kappa ? fit.kappa->truncated.exponent : NAN) << ','
        << cell(fit.kappa ? fit.kappa->truncated.error : NAN) << ','
        << (fit.kappa ? std::to_string(fit.kappa->truncated.events) : "") << ','
        << cell(fit.epsilon ? fit.epsilon->truncated.exponent : NAN) << ','
        << cell(fit.epsilon ? fit.epsilon->truncated.error : NAN) << ','
        << (fit.epsilon ? std::to_string(fit.epsilon->truncated.events) : "") << ','
        << cell(gamma ? gamma->exponent : NAN) << ',' << cell(gamma ? gamma->error : NAN) << ','
        << cell(fit.scaling_relation ? fit.scaling_relation->gamma_predicted.value : NAN) << ','
        << cell(fit.scaling_relation ? fit.scaling_relation->gamma_predicted.error : NAN) << ','
        << cell(fit.scaling_relation ? fit.scaling_relation->z : NAN) << ','
        << cell(fit.duration_exponent ? fit.duration_exponent->exponent : NAN) << ','
        << cell(fit.duration_exponent ? fit.duration_exponent->error : NAN) << ",,,,,,,,,,,,,,,,"
        << group.errors.size() << ",pooled," << groupCells(&group, true) << '\n';
  }
}

void writeReport(std::ostream& out, const AnalysisReport& report, ReportFormat format) {
  switch (format) {
  case ReportFormat::Markdown:
    writeMarkdown(out, report);
    break;
  case ReportFormat::Json:
    writeJson(out, report);
    break;
  case ReportFormat::Csv:
    writeCsv(out, report);
    break;
  }
}

} // namespace gavel::analysis
