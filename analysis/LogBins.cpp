#include "analysis/LogBins.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>
#include <limits>

namespace gavel::analysis {

LogBins::LogBins(double anchor, double bins_per_decade, long first_index, std::size_t count)
    : _anchor(anchor)
    , _bins_per_decade(bins_per_decade)
    , _first_index(first_index)
    , _count(count) {
  if (!(anchor > 0.0) || !std::isfinite(anchor) || !(bins_per_decade > 0.0) ||
      !std::isfinite(bins_per_decade)) {
    throw Error("gavel::analysis::LogBins: anchor and bins per decade must be positive and "
                "finite, got " +
                detail::formatNumber(anchor) + " and " + detail::formatNumber(bins_per_decade));
  }
}

double LogBins::edge(long k) const {
  return _anchor * std::pow(10.0, static_cast<double>(k) / _bins_per_decade);
}

long LogBins::gridIndex(double x) const {
  long k = static_cast<long>(std::floor(_bins_per_decade * std::log10(x / _anchor)));
  // Repair rounding at the edges so that b_k <= x < b_{k+1} exactly.
  while (x < edge(k)) --k;
  while (x >= edge(k + 1)) ++k;
  return k;
}

LogBins LogBins::covering(double lowest, double highest, double bins_per_decade, double anchor) {
  if (!(lowest > 0.0) || !(highest >= lowest) || !std::isfinite(highest)) {
    throw Error("gavel::analysis::LogBins: range [" + detail::formatNumber(lowest) + ", " +
                detail::formatNumber(highest) + "] must be positive and finite");
  }
  LogBins grid(anchor, bins_per_decade, 0, 0);
  const long first = grid.gridIndex(lowest);
  const long last = grid.gridIndex(highest);
  return LogBins(anchor, bins_per_decade, first, static_cast<std::size_t>(last - first + 1));
}

LogBins LogBins::coveringValues(const std::vector<double>& x, double bins_per_decade,
                                double anchor) {
  double lowest = std::numeric_limits<double>::infinity();
  double highest = 0.0;
  for (double value : x) {
    if (value > 0.0 && std::isfinite(value)) {
      lowest = std::min(lowest, value);
      highest = std::max(highest, value);
    }
  }
  if (!(highest > 0.0)) {
    throw Error("gavel::analysis::LogBins: no positive finite values to bin (" +
                std::to_string(x.size()) + " values given)");
  }
  return covering(lowest, highest, bins_per_decade, anchor);
}

double LogBins::lowerEdge(std::size_t bin) const {
  return edge(_first_index + static_cast<long>(bin));
}

double LogBins::upperEdge(std::size_t bin) const {
  return edge(_first_index + static_cast<long>(bin) + 1);
}

double LogBins::centre(std::size_t bin) const {
  return _anchor *
         std::pow(10.0, (static_cast<double>(_first_index + static_cast<long>(bin)) + 0.5) /
                            _bins_per_decade);
}

std::size_t LogBins::find(double x) const {
  if (!(x > 0.0) || !std::isfinite(x) || _count == 0) return _count;
  const long k = gridIndex(x) - _first_index;
  if (k >= 0 && static_cast<std::size_t>(k) < _count) return static_cast<std::size_t>(k);
  if (static_cast<std::size_t>(k) == _count && x == upperEdge(_count - 1)) return _count - 1;
  return _count;
}

} // namespace gavel::analysis
