#pragma once
/// \file AnalysisOptions.hpp
/// Everything `gavel analyze` and `gavel plot` let the user set, with the paper's values as
/// defaults (docs/statistics.md section 0).
#include "analysis/Autocorrelation.hpp"
#include "analysis/BiTest.hpp"
#include "analysis/FiniteSizeScaling.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace gavel::analysis {

/// A fitting window in log10 of a rescaled variable x~ (docs/statistics.md section 0).
struct LogWindow {
  double log10_lower = 0.0;
  double log10_upper = 0.0;
};

enum class SmftStress { Deviatoric, Axial };

/// Power-law windows of a preset whose runs hold too few events in the paper's windows.
struct PresetWindows {
  LogWindow energy;  ///< Delta U~
  LogWindow kinetic; ///< K~
};

/// The windows of the small presets, read from a `gavel run ci` and a `gavel run demo` file of
/// this version: the part of each range above the lower cutoff (K~ piles up just above K_h).
/// ci (N = 200, 36 events): Delta U~ spans log10 -15.7 to -12.7, K~ -14.9 to -11.3; the paper's
/// windows hold 2 and 0 events, these 28 and 26. demo (N = 400, 530 events): Delta U~ -16.2 to
/// -12.2, K~ -13.5 to -9.7; the paper's windows hold 36 and 18, these 453 and 237. Empty for
/// every other preset.
inline std::optional<PresetWindows> presetWindows(const std::string& preset) {
  if (preset == "ci") return PresetWindows{{-15.0, -12.7}, {-14.8, -11.3}};
  if (preset == "demo") return PresetWindows{{-14.2, -12.2}, {-13.3, -9.7}};
  return std::nullopt;
}

struct AnalysisOptions {
  // Power-law windows in log10 of the FSS-rescaled variables (paper, section 0).
  LogWindow energy_window{-13.05, -12.05};               ///< Delta U~, sigma_x below the switch
  LogWindow energy_window_high_pressure{-13.55, -12.05}; ///< Delta U~, sigma_x at/above it
  LogWindow kinetic_window{-11.3, -9.8};                 ///< K~
  LogWindow kinetic_window_high_pressure{-11.8, -9.8};
  /// A run of a preset with presetWindows() is fitted in those (at any sigma_x) unless the
  /// command line gives the window (--energy-window*, --kinetic-window* clear these).
  bool preset_energy_window = true;
  bool preset_kinetic_window = true;
  /// sigma_x [N/m] from which the high-pressure windows apply. The paper's rule is
  /// "sigma_x >= 1e6" for runs at 1e5, 1e6 and 1e7; the switch sits at their geometric midpoint
  /// 10^5.5 so that a measured mean confining stress slightly below 1e6 still counts.
  double high_pressure_from = 3.16227766016838e5;
  FiniteSizeScaling energy_scaling = FiniteSizeScaling::energyDropPaper();
  FiniteSizeScaling kinetic_scaling = FiniteSizeScaling::kineticPeakPaper();

  double bins_per_decade = 10.0;   ///< densities and conditional averages
  std::size_t minimum_events = 10; ///< fewer events in a window: not computed
  bool weighted_gamma = false;     ///< report the weighted LS gamma as the main one

  // Interevent strains (section 4): fractions of events kept, or absolute K thresholds [J].
  std::vector<double> interevent_fractions{1.0, 0.5, 0.1};
  std::vector<double> interevent_thresholds; ///< when set, replaces the fractions
  double interevent_bin_width = 0.25;        ///< linear bins of x for the linear-log plot

  // Bi test (section 5).
  BiTestRange bi_range = BiTestRange::Strict;
  std::vector<double> confidence_levels{0.95, 0.9995};

  // Autocorrelation and stretched exponential (section 6).
  AutocorrelationEstimator acf_estimator = AutocorrelationEstimator::Standard;
  std::size_t acf_lag_min = 1;
  std::size_t acf_lag_max = 30;

  // Windowed macro quantities and Pearson correlations (section 7).
  double macro_window = 0.005; ///< Delta eps of the strain windows [1]
  double pearson_confidence = 0.95;

  // SMFT fit (section 8).
  SmftStress smft_stress = SmftStress::Deviatoric; ///< sigma_y - sigma_x, or sigma_y
  std::optional<double> smft_origin = 0.0;         ///< eps_origin held fixed; nullopt: fitted

  // Event selection.
  bool exclude_restart_artefacts = true; ///< drop catalog rows with restart_artefact = 1
  std::optional<double> strain_min;      ///< keep events with strain_y0 >= this
  std::optional<double> strain_max;      ///< and strain_y0 <= this
  std::optional<double> stage_split;     ///< strain between stages A and B (Fig. 5)

  // Overrides of what the run file says.
  std::optional<double> confining_stress; ///< sigma_x [N/m]
  std::optional<double> particles;        ///< N

  // Output.
  bool details = false;        ///< binned curves for the figures (gavel plot)
  std::size_t map_points = 25; ///< ML-map grid per axis (details only)
};

} // namespace gavel::analysis
