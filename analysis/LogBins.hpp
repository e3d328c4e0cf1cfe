#pragma once
/// \file LogBins.hpp
/// Logarithmic bin geometry (docs/statistics.md section 2, [convention]): edges
/// b_k = anchor 10^(k/m) for integer k, m bins per decade, half-open bins [b_k, b_{k+1}),
/// plotted at the geometric centre sqrt(b_k b_{k+1}). Anchoring every run at the same anchor
/// (default 1) puts all histograms on one grid; anchoring at a fitting window's lower edge makes
/// whole bins tile the window.
#include <cstddef>
#include <vector>

namespace gavel::analysis {

class LogBins {
public:
  /// Bins with indices first_index ... first_index + count - 1.
  LogBins(double anchor, double bins_per_decade, long first_index, std::size_t count);
  /// The smallest set of bins (on the grid of `anchor`) covering [lowest, highest] (> 0).
  static LogBins covering(double lowest, double highest, double bins_per_decade,
                          double anchor = 1.0);
  /// The bins of the grid of `anchor` covering the positive finite values of x; throws
  /// gavel::Error when x holds none.
  static LogBins coveringValues(const std::vector<double>& x, double bins_per_decade,
                                double anchor = 1.0);

  std::size_t size() const { return _count; }
  double binsPerDecade() const { return _bins_per_decade; }
  double lowerEdge(std::size_t bin) const;
  double upperEdge(std::size_t bin) const;
  double centre(std::size_t bin) const; ///< geometric centre
  double width(std::size_t bin) const { return upperEdge(bin) - lowerEdge(bin); }
  /// Bin of x, or size() when x lies outside (or is not positive / finite). The last bin also
  /// holds x equal to its upper edge (the last bin is closed).
  std::size_t find(double x) const;

private:
  long gridIndex(double x) const; ///< k with b_k <= x < b_{k+1}
  double edge(long k) const;

  double _anchor;
  double _bins_per_decade;
  long _first_index;
  std::size_t _count;
};

} // namespace gavel::analysis
