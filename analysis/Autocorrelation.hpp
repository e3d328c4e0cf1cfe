#pragma once
/// \file Autocorrelation.hpp
/// Autocorrelation function of an event sequence s_1 ... s_n (docs/statistics.md section 6):
///   standard (default): C(j) = sum_{k=1}^{n-j} (s_k - s)(s_{k+j} - s) / sum_k (s_k - s)^2,
///   unbiased:           the numerator divided by (n - j) and the denominator by n,
///   pearson:            the Pearson coefficient of (s_1..s_{n-j}) and (s_{1+j}..s_n).
/// They agree for long series but differ near j ~ 30 for a few hundred events, so the report
/// names the estimator it used.
#include <cstddef>
#include <string>
#include <vector>

namespace gavel::analysis {

enum class AutocorrelationEstimator { Standard, Unbiased, Pearson };

std::string toString(AutocorrelationEstimator estimator);
/// Parses "standard", "unbiased" or "pearson"; throws gavel::Error otherwise.
AutocorrelationEstimator parseAutocorrelationEstimator(const std::string& name);

/// C(0) ... C(max_lag). Throws gavel::Error for a non-finite entry, a constant series or
/// max_lag >= n - 1.
std::vector<double>
autocorrelation(const std::vector<double>& series, std::size_t max_lag,
                AutocorrelationEstimator estimator = AutocorrelationEstimator::Standard);

} // namespace gavel::analysis
