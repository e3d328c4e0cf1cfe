#include "analysis/ExponentMap.hpp"

#include "analysis/PowerLawFit.hpp"
#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gavel::analysis {

std::vector<double> logSpaced(double lower, double upper, std::size_t points) {
  if (!(lower > 0.0) || !(upper > lower) || points < 2) {
    throw Error("gavel::analysis::logSpaced: needs 0 < lower < upper and 2 or more points, got [" +
                detail::formatNumber(lower) + ", " + detail::formatNumber(upper) + "] and " +
                std::to_string(points));
  }
  std::vector<double> values(points);
  const double step = std::log(upper / lower) / static_cast<double>(points - 1);
  for (std::size_t i = 0; i < points; ++i) {
    values[i] = lower * std::exp(step * static_cast<double>(i));
  }
  values.back() = upper;
  return values;
}

ExponentMap exponentMap(const std::vector<double>& x, std::size_t points,
                        std::size_t minimum_events, double grid_lower, double grid_upper) {
  std::vector<double> sorted;
  sorted.reserve(x.size());
  for (double value : x) {
    if (value > 0.0 && std::isfinite(value)) sorted.push_back(value);
  }
  if (sorted.size() < 2) {
    throw Error("gavel::analysis::exponentMap: " + std::to_string(sorted.size()) +
                " positive finite values; at least 2 are needed");
  }
  std::sort(sorted.begin(), sorted.end());
  // Prefix sums of ln x give every window's sufficient statistics in O(log n).
  std::vector<double> prefix_log(sorted.size() + 1, 0.0);
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    prefix_log[i + 1] = prefix_log[i] + std::log(sorted[i]);
  }
  const double lower = grid_lower > 0.0 && grid_upper > grid_lower ? grid_lower : sorted.front();
  const double upper = grid_lower > 0.0 && grid_upper > grid_lower ? grid_upper : sorted.back();
  if (!(upper > lower)) {
    throw Error("gavel::analysis::exponentMap: all values are equal (" +
                detail::formatNumber(lower) + ")");
  }
  ExponentMap map;
  map.x_min = logSpaced(lower, upper, points);
  map.x_max = map.x_min;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  map.exponent = Eigen::MatrixXd::Constant(points, points, nan);
  map.error = Eigen::MatrixXd::Constant(points, points, nan);
  map.events = Eigen::MatrixXd::Zero(points, points);
  map.untruncated_exponent.assign(points, nan);
  map.untruncated_error.assign(points, nan);
  for (std::size_t i = 0; i < points; ++i) {
    const double a = map.x_min[i];
    const auto begin = static_cast<std::size_t>(std::lower_bound(sorted.begin(), sorted.end(), a) -
                                                sorted.begin());
    for (std::size_t j = i + 1; j < points; ++j) {
      const double b = map.x_max[j];
      const auto end = static_cast<std::size_t>(std::upper_bound(sorted.begin(), sorted.end(), b) -
                                                sorted.begin());
      const std::size_t n = end > begin ? end - begin : 0;
      map.events(i, j) = static_cast<double>(n);
      try {
        const PowerLawFit fit = fitTruncatedPowerLawFromSums(n, prefix_log[end] - prefix_log[begin],
                                                             a, b, minimum_events);
        map.exponent(i, j) = fit.exponent;
        map.error(i, j) = fit.error;
      } catch (const Error&) {
        // Too few events or no finite maximum: the cell stays NaN by design.
      }
    }
    // x_max = inf: the untruncated MLE, 1 + n / sum ln(x/a).
    const std::size_t n = sorted.size() - begin;
    const double sum_log_ratio =
        prefix_log[sorted.size()] - prefix_log[begin] - static_cast<double>(n) * std::log(a);
    if (n >= std::max<std::size_t>(minimum_events, 2) && sum_log_ratio > 0.0) {
      map.untruncated_exponent[i] = 1.0 + static_cast<double>(n) / sum_log_ratio;
      map.untruncated_error[i] =
          (map.untruncated_exponent[i] - 1.0) / std::sqrt(static_cast<double>(n));
    }
  }
  return map;
}

} // namespace gavel::analysis
