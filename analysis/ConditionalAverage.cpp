#include "analysis/ConditionalAverage.hpp"

#include "core/Error.hpp"

#include <cmath>
#include <limits>

namespace gavel::analysis {

ConditionalAverage conditionalAverage(const std::vector<double>& x, const std::vector<double>& y,
                                      const LogBins& bins) {
  if (x.size() != y.size()) {
    throw Error("gavel::analysis::conditionalAverage: x has " + std::to_string(x.size()) +
                " values but y has " + std::to_string(y.size()));
  }
  const std::size_t bin_count = bins.size();
  // Welford's running mean and sum of squared deviations per bin.
  std::vector<std::size_t> count(bin_count, 0);
  std::vector<double> running_mean(bin_count, 0.0);
  std::vector<double> squared_deviations(bin_count, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(y[i])) continue;
    const std::size_t bin = bins.find(x[i]);
    if (bin >= bin_count) continue;
    const double n = static_cast<double>(++count[bin]);
    const double delta = y[i] - running_mean[bin];
    running_mean[bin] += delta / n;
    squared_deviations[bin] += delta * (y[i] - running_mean[bin]);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ConditionalAverage result;
  for (std::size_t k = 0; k < bin_count; ++k) {
    result.lower_edge.push_back(bins.lowerEdge(k));
    result.upper_edge.push_back(bins.upperEdge(k));
    result.centre.push_back(bins.centre(k));
    result.count.push_back(count[k]);
    result.mean.push_back(count[k] > 0 ? running_mean[k] : nan);
    const double deviation =
        count[k] > 1 ? std::sqrt(squared_deviations[k] / static_cast<double>(count[k] - 1)) : nan;
    result.standard_deviation.push_back(deviation);
    result.standard_error.push_back(
        count[k] > 1 ? deviation / std::sqrt(static_cast<double>(count[k])) : nan);
  }
  return result;
}

} // namespace gavel::analysis
