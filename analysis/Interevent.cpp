#include "analysis/Interevent.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace gavel::analysis {

std::vector<double> thresholdsForFractions(const std::vector<double>& energy,
                                           const std::vector<double>& fractions) {
  std::vector<double> sorted;
  sorted.reserve(energy.size());
  for (double value : energy) {
    if (std::isfinite(value)) sorted.push_back(value);
  }
  if (sorted.empty()) {
    throw Error("gavel::analysis::thresholdsForFractions: no finite energies among " +
                std::to_string(energy.size()) + " events");
  }
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  std::vector<double> thresholds;
  for (double fraction : fractions) {
    if (!(fraction > 0.0) || !(fraction <= 1.0)) {
      throw Error("gavel::analysis::thresholdsForFractions: fraction of events to keep must be "
                  "in (0, 1], got " +
                  detail::formatNumber(fraction));
    }
    const auto keep =
        static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(sorted.size()) - 1e-9));
    thresholds.push_back(sorted[std::max<std::size_t>(keep, 1) - 1]);
  }
  return thresholds;
}

IntereventSet intereventSet(const std::vector<double>& onset_strain,
                            const std::vector<double>& energy, double threshold,
                            std::size_t minimum_events) {
  if (onset_strain.size() != energy.size()) {
    throw Error("gavel::analysis::intereventSet: " + std::to_string(onset_strain.size()) +
                " strains but " + std::to_string(energy.size()) + " energies");
  }
  IntereventSet set;
  set.threshold = threshold;
  for (std::size_t i = 0; i < energy.size(); ++i) {
    if (!std::isfinite(onset_strain[i]) || !std::isfinite(energy[i])) continue;
    ++set.events_total;
    if (energy[i] >= threshold) set.onset_strain.push_back(onset_strain[i]);
  }
  set.events_kept = set.onset_strain.size();
  set.fraction_kept = set.events_total > 0 ? static_cast<double>(set.events_kept) /
                                                 static_cast<double>(set.events_total)
                                           : 0.0;
  const std::size_t needed = std::max<std::size_t>(minimum_events, 2);
  if (set.events_kept < needed) {
    throw Error("gavel::analysis::intereventSet: threshold " + detail::formatNumber(threshold) +
                " keeps " + std::to_string(set.events_kept) + " events; at least " +
                std::to_string(needed) + " are needed");
  }
  std::stable_sort(set.onset_strain.begin(), set.onset_strain.end());
  set.interval.resize(set.events_kept - 1);
  for (std::size_t i = 1; i < set.events_kept; ++i) {
    set.interval[i - 1] = set.onset_strain[i] - set.onset_strain[i - 1];
  }
  set.mean_interval = detail::mean(set.interval);
  if (!(set.mean_interval > 0.0)) {
    throw Error("gavel::analysis::intereventSet: the " + std::to_string(set.events_kept) +
                " kept events share one onset strain; the mean interval is zero");
  }
  set.rescaled.resize(set.interval.size());
  for (std::size_t i = 0; i < set.interval.size(); ++i) {
    set.rescaled[i] = set.interval[i] / set.mean_interval;
  }
  set.first_quartile_fraction = firstQuartileFraction(set.rescaled);
  set.first_quartile_ratio = set.first_quartile_fraction / 0.25;
  return set;
}

double firstQuartileFraction(const std::vector<double>& rescaled) {
  if (rescaled.empty()) {
    throw Error("gavel::analysis::firstQuartileFraction: no intervals");
  }
  std::size_t below = 0;
  for (double x : rescaled) below += x < exponential_first_quartile ? 1 : 0;
  return static_cast<double>(below) / static_cast<double>(rescaled.size());
}

} // namespace gavel::analysis
