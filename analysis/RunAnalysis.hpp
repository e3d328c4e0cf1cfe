#pragma once
/// \file RunAnalysis.hpp
/// The analysis of one run file: every statistic of the report, each computed on its own so that
/// one that cannot be computed (too few events, a missing column, a constant series) leaves an
/// error message and the others are still produced.
#include "analysis/AnalysisOptions.hpp"
#include "analysis/BiTest.hpp"
#include "analysis/BinnedDensity.hpp"
#include "analysis/ConditionalAverage.hpp"
#include "analysis/ExponentMap.hpp"
#include "analysis/Interevent.hpp"
#include "analysis/LeastSquaresExponent.hpp"
#include "analysis/PearsonCorrelation.hpp"
#include "analysis/PowerLawFit.hpp"
#include "analysis/ScalingRelation.hpp"
#include "analysis/SmftFit.hpp"
#include "analysis/StretchedExponentialFit.hpp"
#include "analysis/WindowedMacro.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace gavel::analysis {

/// What could not be computed and why.
struct Problem {
  std::string statistic; ///< e.g. "kappa", "bi_test[0.1]", "file"
  std::string message;
};

/// A power-law exponent of a rescaled avalanche size in its window.
struct ExponentResult {
  std::string variable; ///< catalog column, e.g. "energy_drop"
  FiniteSizeScaling scaling;
  double scale = 0.0;         ///< N^gamma_N sigma_x^gamma_sigma [unit of x / unit of x~]
  LogWindow window;           ///< log10 of x~
  bool high_pressure = false; ///< the sigma_x >= switch window was used
  PowerLawFit truncated;      ///< on x~ in the window (the paper's estimator)
  std::optional<PowerLawFit> untruncated; ///< on x~ >= the window's lower edge
};

struct IntereventResult {
  double target_fraction = 0.0; ///< NaN when an absolute threshold was given
  std::optional<IntereventSet> set;
  std::optional<BiTest> bi_test;
};

struct AutocorrelationResult {
  std::string series;      ///< "stress_y_minus" or "stress_y_plus"
  std::vector<double> acf; ///< C(0) ... C(lag_max)
  std::optional<StretchedExponentialFit> literal;
  std::optional<StretchedExponentialFit> scaled;
};

/// A Pearson correlation between two quantities (names as in the report).
struct NamedCorrelation {
  std::string name;
  std::optional<PearsonCorrelation> value;
};

/// Fig. 10 c, d: the interevent strain after an avalanche against its stress drop (previous) and
/// against the stress drop of the avalanche that ends it (next).
struct TimePredictability {
  std::optional<PearsonCorrelation> previous_log; ///< corr(log Delta sigma_k, log Delta eps_k)
  std::optional<PearsonCorrelation> next_log;     ///< corr(log Delta sigma_{k+1}, log Delta eps_k)
  std::optional<LeastSquaresExponent> previous_exponent; ///< <Delta eps | Delta sigma_k>
  std::optional<LeastSquaresExponent> next_exponent;     ///< <Delta eps | Delta sigma_{k+1}>
};

/// Fig. 4: Delta U and D against Delta sigma_y; the coefficients c with
/// Delta U ~ c N sigma_x^0.85 Delta sigma_y for the larger half of the avalanches.
struct EnergyStressResult {
  double energy_per_stress_drop = 0.0;      ///< median Delta U/Delta sigma_y [J/(N/m)]
  double dissipation_per_stress_drop = 0.0; ///< median D/Delta sigma_y [J/(N/m)]
  double energy_coefficient = 0.0;          ///< the first over N sigma_x^0.85
  double dissipation_coefficient = 0.0;
  std::size_t events = 0;
};

/// Binned curves for the figures (AnalysisOptions::details).
struct NamedDensity {
  std::string name;
  std::string unit;
  BinnedDensity density;
};
struct NamedConditional {
  std::string name; ///< e.g. "kinetic_rescaled_given_energy_rescaled"
  std::string x_unit, y_unit;
  ConditionalAverage average;
};
struct IntereventDetails {
  double threshold = 0.0;
  BinnedDensity log_density; ///< of x = Delta eps/<Delta eps>
  BinnedDensity linear_density;
  std::vector<double> ecdf_h;     ///< H grid
  std::vector<double> ecdf_value; ///< F_n(H)
};
struct RunDetails {
  std::vector<NamedDensity> densities;
  std::vector<NamedConditional> conditionals;
  std::optional<ExponentMap> energy_map;  ///< of Delta U~
  std::optional<ExponentMap> kinetic_map; ///< of K~
  std::vector<IntereventDetails> interevents;
  std::vector<double> completeness;       ///< Fig. S6a: fraction of events kept ...
  std::vector<double> completeness_ratio; ///< ... and the first-quartile ratio f/(1/4)
  double stage_split = 0.0;               ///< strain between stages A and B
  std::vector<StrainWindow> windows;      ///< of the windowed macro quantities
};

/// The avalanche-size exponents of one sample of events (a run, or runs pooled): kappa of
/// Delta U~, epsilon of K~, gamma of <K~|Delta U~>, the exponent of <T|Delta U~> and the
/// scaling relation between them.
struct SizeExponents {
  std::optional<ExponentResult> kappa;       ///< Delta U
  std::optional<ExponentResult> epsilon;     ///< K
  std::optional<LeastSquaresExponent> gamma; ///< <K~|Delta U~>, OLS
  std::optional<LeastSquaresExponent> gamma_weighted;
  std::optional<LeastSquaresExponent> duration_exponent; ///< <T|Delta U~>
  std::optional<ScalingRelationCheck> scaling_relation;

  /// The main gamma (OLS, or weighted when AnalysisOptions::weighted_gamma).
  const std::optional<LeastSquaresExponent>& mainGamma(const AnalysisOptions& options) const {
    return options.weighted_gamma ? gamma_weighted : gamma;
  }
};

/// The sizes of a run's analysed events that the exponents are fitted on, one entry per event in
/// onset order (kept so that runs can be pooled): Delta U~ and K~ rescaled with the run's own N
/// and sigma_x, the duration T and the onset strain. A column the file lacks leaves its vector
/// empty and its flag false; without N or sigma_x nothing is kept (`rescaled` false).
struct EventSizes {
  bool rescaled = false;
  bool has_energy = false, has_kinetic = false, has_duration = false, has_strain = false;
  double energy_scale = 0.0;    ///< N^gamma_N sigma_x^gamma_sigma of Delta U [J / unit of Delta U~]
  double kinetic_scale = 0.0;   ///< the same for K
  std::vector<double> energy;   ///< Delta U~ [J (N/m)^-gamma_sigma]
  std::vector<double> kinetic;  ///< K~ [J (N/m)^-gamma_sigma]
  std::vector<double> duration; ///< T [s]
  std::vector<double> strain;   ///< strain_y0 [1]
};

struct RunReport : SizeExponents {
  std::string file;
  std::string name; ///< file stem
  std::string preset;
  std::int64_t format_version = 0;
  std::vector<Problem> errors; ///< statistics that could not be computed
  std::vector<std::string> warnings;

  std::optional<double> particles; ///< N
  std::string particles_source;
  std::optional<double> confining_stress; ///< sigma_x [N/m]
  std::string confining_stress_source;
  std::optional<double> strain_rate; ///< eps_dot_y [1/s], /sample attribute strain_rate
  std::string windows_source; ///< where the power-law windows come from ("options", "preset ci")

  std::size_t catalog_rows = 0; ///< rows of /catalog (common length)
  std::size_t events = 0;       ///< events analysed after the selection
  std::size_t excluded_artefacts = 0;
  std::size_t excluded_strain_range = 0;
  double strain_first = 0.0; ///< onset strain of the first and last analysed event
  double strain_last = 0.0;

  // kappa, epsilon, gamma, ... : the SizeExponents base.
  EventSizes sizes; ///< the fitted sizes, for pooling (analysis/PooledExponents.hpp)
  std::optional<EnergyStressResult> energy_stress;

  std::vector<IntereventResult> interevents;
  std::optional<double> first_quartile_ratio_mean; ///< over the thresholds (Fig. S6b)

  std::vector<AutocorrelationResult> autocorrelations;
  std::optional<WindowedMacro> macro;
  std::vector<NamedCorrelation> macro_correlations;
  std::optional<TimePredictability> time_predictability;

  std::optional<SmftFit> smft;
  std::string smft_source;

  std::optional<RunDetails> details;

  /// The Bi test of the first threshold (100 % of the events by default).
  const BiTest* firstBiTest() const;
};

/// Reads and analyses one run file; never throws for bad data (problems go to errors).
RunReport analyzeRun(const std::string& path, const AnalysisOptions& options);

/// The Delta U~ and K~ windows of a run of this preset: the options' (the high-pressure ones when
/// `high`), or the preset's (presetWindows) where the command line gave none; and the source
/// ("options" or "preset <name>").
struct SizeWindows {
  LogWindow energy;
  LogWindow kinetic;
  bool high_pressure = false;
  std::string source;
};
SizeWindows sizeWindows(const std::string& preset, std::optional<double> confining_stress,
                        const AnalysisOptions& options);

/// Fits the SizeExponents of `sizes` in `windows` with the estimators and the minimum-events
/// rule of the per-run analysis (docs/analysis.md); what cannot be computed goes to `errors`
/// under the statistic's name ("kappa", "epsilon", "gamma", "gamma_weighted",
/// "duration_exponent", "scaling_relation"). `where` names the sample in the messages (the file
/// of a run, the group of a pooled fit). The one fitting path of analyzeRun and poolExponents.
SizeExponents fitSizeExponents(const EventSizes& sizes, const SizeWindows& windows,
                               const AnalysisOptions& options, const std::string& where,
                               std::vector<Problem>& errors);

/// Pearson correlations of the windowed macro quantities pooled over several runs
/// (the paper pools L5kSc5 and D5kSc5).
struct PooledCorrelations {
  std::size_t runs = 0;
  std::size_t windows = 0;
  std::vector<NamedCorrelation> correlations;
  std::vector<Problem> errors;
};
PooledCorrelations poolMacroCorrelations(const std::vector<RunReport>& reports,
                                         const AnalysisOptions& options);

} // namespace gavel::analysis
