#pragma once
/// \file Numerics.hpp
/// Small numerical helpers shared by the statistics (header-only).
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace gavel::analysis::detail {

/// Arithmetic mean; NaN for an empty input.
inline double mean(const std::vector<double>& x) {
  if (x.empty()) return std::nan("");
  double sum = 0.0;
  for (double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

/// Sum of squared deviations from the mean (two-pass, for accuracy).
inline double sumOfSquaredDeviations(const std::vector<double>& x, double x_mean) {
  double sum = 0.0;
  for (double v : x) sum += (v - x_mean) * (v - x_mean);
  return sum;
}

/// True when all entries are equal (a constant series has no correlation or spread).
inline bool isConstant(const std::vector<double>& x) {
  for (double v : x) {
    if (v != x.front()) return false;
  }
  return true;
}

/// Number of non-finite entries (NaN, +-inf).
inline std::size_t countNonFinite(const std::vector<double>& x) {
  std::size_t count = 0;
  for (double v : x) count += std::isfinite(v) ? 0 : 1;
  return count;
}

/// Shortest round-trip text of a number, for messages.
std::string formatNumber(double value);

} // namespace gavel::analysis::detail
