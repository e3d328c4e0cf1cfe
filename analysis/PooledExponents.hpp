#pragma once
/// \file PooledExponents.hpp
/// The avalanche-size exponents of several runs of one configuration pooled: runs with the same
/// preset, N, sigma_x and strain rate (e.g. the seeds of an ensemble) form a group; kappa,
/// epsilon and gamma of a group of two or more runs are fitted on the union of its runs' events,
/// each event rescaled with its own run's N and sigma_x, in the windows and with the estimators of
/// the per-run analysis (fitSizeExponents). Runs of different configurations are never pooled
/// together. The spread of the per-run exponents across the group's runs is given beside.
#include "analysis/AnalysisOptions.hpp"
#include "analysis/BinnedDensity.hpp"
#include "analysis/RunAnalysis.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace gavel::analysis {

/// Mean, sample standard deviation (n - 1) and standard error (sd / sqrt(n)) of one exponent
/// over the runs of a group that have it; only for two runs or more.
struct ExponentSpread {
  std::size_t runs = 0;
  double mean = 0.0;
  double standard_deviation = 0.0;
  double standard_error = 0.0;
};

/// One configuration and its runs.
struct PooledGroup {
  std::string label; ///< e.g. "ci; N 200; sigma_x 100000 N/m; strain rate 8e-09 1/s"
  std::string preset;
  double particles = 0.0;                  ///< N
  double confining_stress = 0.0;           ///< sigma_x [N/m]
  std::optional<double> strain_rate;       ///< eps_dot_y [1/s]; absent from the files: unknown
  std::vector<std::size_t> runs;           ///< indices into the reports given to poolExponents
  std::vector<std::size_t> events_per_run; ///< the analysed events of each run
  std::size_t events = 0;                  ///< their sum: the events the pooled fits use
  SizeWindows windows;
  /// Fitted when the group has two runs or more (a group of one run is that run's own fit).
  bool fitted = false;
  SizeExponents exponents;
  std::optional<ExponentSpread> kappa_spread, epsilon_spread, gamma_spread;
  std::vector<Problem> errors; ///< of the pooled fits
  /// Densities of the pooled events for the figures (AnalysisOptions::details): energy_drop,
  /// kinetic_peak, their _rescaled and _stage_A/_stage_B (each event in its own run's stage).
  std::vector<NamedDensity> densities;
};

struct PooledExponents {
  std::vector<PooledGroup> groups;
  /// Runs in no group, with the reason (unreadable, or N or sigma_x unknown).
  std::vector<Problem> not_pooled; ///< statistic = the run's name
};

/// Groups the runs and fits each group of two or more runs (never throws for bad data).
PooledExponents poolExponents(const std::vector<RunReport>& reports,
                              const AnalysisOptions& options);

/// Whether two values of a configuration are the same: equal to a relative 1e-9, so the
/// configured values written to the files (N, sigma_x, strain rate) match exactly and a
/// measured mean (sigma_x without the attribute) matches only itself.
bool sameConfigurationValue(double a, double b);

} // namespace gavel::analysis
