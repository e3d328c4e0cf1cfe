#pragma once
/// \file SyntheticRun.hpp
/// Synthetic run files of the docs/format.md contract with known statistics, for the
/// analysis tests, the benchmark and demonstrations of the figures. Not a simulation: every
/// quantity is drawn from the model the analysis is meant to recover.
///
/// Model (units SI, 2D stresses in N/m):
///   Delta U~ = Delta U/(N^0.5 sigma_x^1.85) ~ truncated power law of exponent kappa on
///             [10^energy_log10_min, 10^energy_log10_max];
///   K~ = K/sigma_x^1.5 = 10^kinetic_log10_at_pivot (Delta U~/10^energy_log10_pivot)^gamma times
///             log-normal noise of kinetic_noise_decades (so epsilon = 1 + (kappa-1)/gamma inside);
///             events with K below 2 K_D are not detected (the sharp lower cut-off of K);
///   T = duration_at_pivot (Delta U~/pivot)^duration_exponent times log-normal noise;
///   Delta sigma_y = Delta U/(energy_stress_coefficient N sigma_x^0.85) (paper Fig. 4);
///   D = Delta U (1.25 + 0.05 noise), D_f = 0.7 D, D_d = 0.3 D, W_x = D - Delta U;
///   interevent strains: a Weibull renewal process of shape 1 + theta (theta = 0: Poisson);
///   stress path: sigma_y(t-) = sigma_x + sigma_c (1 - exp(-eps/eps0)) + Delta sigma_y/2 and
///   sigma_y(t+) = sigma_y(t-) - Delta sigma_y, linear reloading in between (the time series).
#include <cstddef>
#include <cstdint>
#include <string>

namespace gavel::analysis {

struct SyntheticRunSpec {
  std::string preset = "synthetic";
  std::uint64_t seed = 1;
  std::size_t events = 1000;
  double particles = 6374;         ///< N
  double confining_stress = 1e5;   ///< sigma_x [N/m]
  double porosity = 0.159;         ///< phi_0
  double strain_rate = 2.4e-9;     ///< eps_dot_y [1/s]
  double kappa = 1.6;              ///< exponent of Delta U~
  double energy_log10_min = -14.3; ///< sampling range of log10 Delta U~
  double energy_log10_max = -11.3;
  double energy_log10_pivot = -12.55;
  double gamma = 1.8; ///< <K~|Delta U~> ~ Delta U~^gamma
  double kinetic_log10_at_pivot = -10.55;
  double kinetic_noise_decades = 0.15;    ///< sd of log10 K~ at fixed Delta U~
  double kinetic_reference_log10 = -12.6; ///< log10 of K_D/sigma_x^1.5 (K_h = 3 K_D)
  double duration_at_pivot = 2e-4;        ///< T at the pivot [s]
  double duration_exponent = 0.2;
  double energy_stress_coefficient = 3.5e-12; ///< c of Delta U = c N sigma_x^0.85 Delta sigma_y
  double theta = 1.0;                      ///< Weibull renewal exponent of the interevent strains
  double mean_interval = 5e-5;             ///< <Delta eps_y>
  double strain_start = 0.002;             ///< onset strain of the first event
  double critical_stress = 2e5;            ///< sigma_c of the deviatoric stress [N/m]
  double strain_scale = 0.012;             ///< eps0
  std::size_t driving_rows_per_event = 3;  ///< time-series rows between two events
  std::size_t timeseries_event_stride = 1; ///< time-series rows only around every k-th event
  std::size_t traces = 3;                  ///< high-rate traces of the first avalanches
  std::size_t trace_rows = 400;
  bool write_confining_stress = true; ///< /sample attribute confining_stress
  // Defects for the bad-input tests.
  std::size_t nan_energy_drops = 0;      ///< energy_drop entries set to NaN
  std::size_t restart_artefacts = 0;     ///< rows flagged restart_artefact = 1
  std::size_t extra_rows_one_column = 0; ///< rows appended to /catalog/energy_drop only
};

/// Writes the run file (overwriting). Throws gavel::Error when it cannot.
void writeSyntheticRun(const std::string& path, const SyntheticRunSpec& spec);

/// A synthetic analogue of a sample of the paper's Tables I and II (N, sigma_x, phi_0, the event
/// number, kappa and gamma of Table II); names D20kSc5 ... D5kFc7. Throws for an unknown name.
SyntheticRunSpec syntheticPreset(const std::string& name);

} // namespace gavel::analysis
