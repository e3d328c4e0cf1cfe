#include "analysis/detail/Numerics.hpp"

#include <cstdio>

namespace gavel::analysis::detail {

std::string formatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  // %.6g is what a reader wants in a message; values that need more are rare.
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

} // namespace gavel::analysis::detail
