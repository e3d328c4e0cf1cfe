#include "analysis/Autocorrelation.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

std::string toString(AutocorrelationEstimator estimator) {
  switch (estimator) {
  case AutocorrelationEstimator::Standard:
    return "standard";
  case AutocorrelationEstimator::Unbiased:
    return "unbiased";
  case AutocorrelationEstimator::Pearson:
    return "pearson";
  }
  return "unknown";
}

AutocorrelationEstimator parseAutocorrelationEstimator(const std::string& name) {
  if (name == "standard") return AutocorrelationEstimator::Standard;
  if (name == "unbiased") return AutocorrelationEstimator::Unbiased;
  if (name == "pearson") return AutocorrelationEstimator::Pearson;
  throw Error("gavel::analysis: autocorrelation estimator must be standard, unbiased or "
              "pearson, got '" +
              name + "'");
}

std::vector<double> autocorrelation(const std::vector<double>& s, std::size_t max_lag,
                                    AutocorrelationEstimator estimator) {
  const std::size_t n = s.size();
  if (detail::countNonFinite(s) > 0) {
    throw Error("gavel::analysis::autocorrelation: the series holds " +
                std::to_string(detail::countNonFinite(s)) + " non-finite values");
  }
  if (n < 2 || max_lag + 1 >= n) {
    throw Error("gavel::analysis::autocorrelation: lags up to " + std::to_string(max_lag) +
                " need at least " + std::to_string(max_lag + 2) + " values, got " +
                std::to_string(n));
  }
  if (detail::isConstant(s)) {
    throw Error("gavel::analysis::autocorrelation: the series is constant (" +
                detail::formatNumber(s.front()) + "); its autocorrelation is undefined");
  }
  const double s_mean = detail::mean(s);
  const double variance_sum = detail::sumOfSquaredDeviations(s, s_mean);
  std::vector<double> c(max_lag + 1);
  for (std::size_t j = 0; j <= max_lag; ++j) {
    const std::size_t pairs = n - j;
    if (estimator == AutocorrelationEstimator::Pearson) {
      double mean_a = 0.0, mean_b = 0.0;
      for (std::size_t k = 0; k < pairs; ++k) {
        mean_a += s[k];
        mean_b += s[k + j];
      }
      mean_a /= static_cast<double>(pairs);
      mean_b /= static_cast<double>(pairs);
      double s_ab = 0.0, s_aa = 0.0, s_bb = 0.0;
      for (std::size_t k = 0; k < pairs; ++k) {
        const double a = s[k] - mean_a, b = s[k + j] - mean_b;
        s_ab += a * b;
        s_aa += a * a;
        s_bb += b * b;
      }
      c[j] = (s_aa > 0.0 && s_bb > 0.0) ? s_ab / std::sqrt(s_aa * s_bb) : std::nan("");
      continue;
    }
    double numerator = 0.0;
    for (std::size_t k = 0; k < pairs; ++k) numerator += (s[k] - s_mean) * (s[k + j] - s_mean);
    c[j] = numerator / variance_sum;
    if (estimator == AutocorrelationEstimator::Unbiased) {
      c[j] *= static_cast<double>(n) / static_cast<double>(pairs);
    }
  }
  return c;
}

} // namespace gavel::analysis
