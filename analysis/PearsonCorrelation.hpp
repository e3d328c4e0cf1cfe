#pragma once
/// \file PearsonCorrelation.hpp
/// Pearson correlation coefficient (docs/statistics.md section 7):
///   r = sum (x - x)(y - y) / sqrt(sum (x - x)^2 sum (y - y)^2),
/// its two-sided p-value from t = r sqrt((n-2)/(1-r^2)) ~ Student t_{n-2} (via the regularized
/// incomplete beta function), and the confidence interval from Fisher's z:
/// tanh(atanh r -+ z_{(1+c)/2}/sqrt(n-3)) (z = 1.95996 for c = 95 %).
#include <cstddef>
#include <limits>
#include <vector>

namespace gavel::analysis {

struct PearsonCorrelation {
  std::size_t n = 0;
  double r = std::numeric_limits<double>::quiet_NaN();
  double t_statistic = std::numeric_limits<double>::quiet_NaN();
  double p_value = std::numeric_limits<double>::quiet_NaN(); ///< two-sided
  double confidence = 0.95;
  double lower = std::numeric_limits<double>::quiet_NaN(); ///< Fisher interval (n > 3)
  double upper = std::numeric_limits<double>::quiet_NaN();
};

/// Throws gavel::Error when the lengths differ, fewer than 3 pairs are given, a value is not
/// finite, or either variable is constant.
PearsonCorrelation pearsonCorrelation(const std::vector<double>& x, const std::vector<double>& y,
                                      double confidence = 0.95);

} // namespace gavel::analysis
