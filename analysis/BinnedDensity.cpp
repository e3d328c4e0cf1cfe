#include "analysis/BinnedDensity.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

std::string toString(DensityNormalisation normalisation) {
  return normalisation == DensityNormalisation::Total ? "total" : "in_range";
}

BinnedDensity logBinnedDensity(const std::vector<double>& x, const LogBins& bins,
                               DensityNormalisation normalisation) {
  BinnedDensity result;
  result.normalisation = normalisation;
  result.count.assign(bins.size(), 0);
  std::size_t finite = 0;
  std::size_t inside = 0;
  for (double value : x) {
    if (!std::isfinite(value)) continue;
    ++finite;
    const std::size_t bin = bins.find(value);
    if (bin < bins.size()) {
      ++result.count[bin];
      ++inside;
    }
  }
  result.normalisation_count = normalisation == DensityNormalisation::Total ? finite : inside;
  const double norm = static_cast<double>(result.normalisation_count);
  for (std::size_t k = 0; k < bins.size(); ++k) {
    result.lower_edge.push_back(bins.lowerEdge(k));
    result.upper_edge.push_back(bins.upperEdge(k));
    result.centre.push_back(bins.centre(k));
    const double scale = norm > 0.0 ? 1.0 / (norm * bins.width(k)) : 0.0;
    const double n = static_cast<double>(result.count[k]);
    result.density.push_back(n * scale);
    result.error.push_back(std::sqrt(n) * scale);
  }
  return result;
}

BinnedDensity logBinnedDensity(const std::vector<double>& x, double bins_per_decade,
                               DensityNormalisation normalisation) {
  return logBinnedDensity(x, LogBins::coveringValues(x, bins_per_decade), normalisation);
}

BinnedDensity linearBinnedDensity(const std::vector<double>& x, double bin_width,
                                  DensityNormalisation normalisation) {
  if (!(bin_width > 0.0) || !std::isfinite(bin_width)) {
    throw Error("gavel::analysis::linearBinnedDensity: bin width must be positive, got " +
                detail::formatNumber(bin_width));
  }
  double largest = -1.0;
  std::size_t finite = 0;
  for (double value : x) {
    if (!std::isfinite(value)) continue;
    ++finite;
    if (value >= 0.0) largest = std::max(largest, value);
  }
  if (largest < 0.0) {
    throw Error("gavel::analysis::linearBinnedDensity: no finite non-negative values among " +
                std::to_string(x.size()));
  }
  const auto bins = static_cast<std::size_t>(std::floor(largest / bin_width)) + 1;
  BinnedDensity result;
  result.normalisation = normalisation;
  result.count.assign(bins, 0);
  std::size_t inside = 0;
  for (double value : x) {
    if (!std::isfinite(value) || value < 0.0) continue;
    ++result.count[std::min(bins - 1, static_cast<std::size_t>(value / bin_width))];
    ++inside;
  }
  result.normalisation_count = normalisation == DensityNormalisation::Total ? finite : inside;
  const double scale = 1.0 / (static_cast<double>(result.normalisation_count) * bin_width);
  for (std::size_t k = 0; k < bins; ++k) {
    result.lower_edge.push_back(static_cast<double>(k) * bin_width);
    result.upper_edge.push_back(static_cast<double>(k + 1) * bin_width);
    result.centre.push_back((static_cast<double>(k) + 0.5) * bin_width);
    const double n = static_cast<double>(result.count[k]);
    result.density.push_back(n * scale);
    result.error.push_back(std::sqrt(n) * scale);
  }
  return result;
}

} // namespace gavel::analysis
