#pragma once
/// \file Interevent.hpp
/// Interevent strains above an energy threshold (docs/statistics.md section 4):
/// events ordered by onset strain eps_y(t0); keep those with K >= K_th ([convention]: inclusive);
/// Delta eps = diff(eps_y) of the kept events; x = Delta eps/<Delta eps>, the mean taken over the
/// same set. First-quartile fraction (Fig. S6): f = #{x < ln(4/3)}/n, ln(4/3) = 0.287682 being the
/// first quartile of Exp(1); reported as f/(1/4) (1 for a Poisson process).
#include <cstddef>
#include <limits>
#include <vector>

namespace gavel::analysis {

/// ln(4/3): the first quartile of the unit exponential distribution.
inline constexpr double exponential_first_quartile = 0.28768207245178090;

struct IntereventSet {
  double threshold = 0.0; ///< K_th [unit of the energy]; events with K >= K_th kept
  double target_fraction = std::numeric_limits<double>::quiet_NaN(); ///< asked-for fraction
  std::size_t events_total = 0;     ///< events offered (finite strain and energy)
  std::size_t events_kept = 0;      ///< events with K >= K_th
  double fraction_kept = 0.0;       ///< events_kept / events_total
  std::vector<double> onset_strain; ///< eps_y(t0) of the kept events, ascending [1]
  std::vector<double> interval;     ///< Delta eps [1]
  double mean_interval = std::numeric_limits<double>::quiet_NaN(); ///< <Delta eps> [1]
  std::vector<double> rescaled; ///< x = Delta eps/<Delta eps> [1]
  double first_quartile_fraction = std::numeric_limits<double>::quiet_NaN(); ///< f
  double first_quartile_ratio = std::numeric_limits<double>::quiet_NaN();    ///< f/(1/4)
};

/// Thresholds that keep (at least) each fraction of the events: K_th is the ceil(f n)-th largest
/// finite K. Throws gavel::Error for a fraction outside (0, 1] or no finite K.
std::vector<double> thresholdsForFractions(const std::vector<double>& energy,
                                           const std::vector<double>& fractions);

/// The interevent set for one threshold; pairs with non-finite strain or energy are left out.
/// Throws gavel::Error when fewer than minimum_events events are kept, or when all kept events
/// share one strain (no positive mean interval).
IntereventSet intereventSet(const std::vector<double>& onset_strain,
                            const std::vector<double>& energy, double threshold,
                            std::size_t minimum_events = 10);

/// f = #{x < ln(4/3)} / n of rescaled intervals x.
double firstQuartileFraction(const std::vector<double>& rescaled);

} // namespace gavel::analysis
