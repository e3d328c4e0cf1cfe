#pragma once
/// \file ConditionalAverage.hpp
/// Conditional averages <y | x> in log bins of x (docs/statistics.md section 3): the arithmetic
/// mean of y over the events whose x falls in bin k, with the sample standard deviation of y in the
/// bin (the paper's error bars, Figs. 3 and S7: "std. deviation") and the standard error
/// std/sqrt(n). Bins with one event have no spread (NaN standard deviation and error).
#include "analysis/LogBins.hpp"

#include <cstddef>
#include <vector>

namespace gavel::analysis {

struct ConditionalAverage {
  std::vector<double> lower_edge;         ///< [unit of x]
  std::vector<double> upper_edge;         ///< [unit of x]
  std::vector<double> centre;             ///< geometric bin centre x_k [unit of x]
  std::vector<std::size_t> count;         ///< events in the bin
  std::vector<double> mean;               ///< <y|x>_k [unit of y]
  std::vector<double> standard_deviation; ///< sample std. deviation of y (n-1) [unit of y]
  std::vector<double> standard_error;     ///< standard_deviation / sqrt(n) [unit of y]
};

/// Pairs with a non-finite x or y are left out; x outside the bins is ignored.
/// Throws gavel::Error when x and y differ in length.
ConditionalAverage conditionalAverage(const std::vector<double>& x, const std::vector<double>& y,
                                      const LogBins& bins);

} // namespace gavel::analysis
