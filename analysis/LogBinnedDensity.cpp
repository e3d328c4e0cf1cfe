#include "analysis/LogBinnedDensity.hpp"

#include <cmath>

namespace gavel::analysis {

std::string toString(DensityNormalisation normalisation) {
  return normalisation == DensityNormalisation::Total ? "total" : "in_range";
}

LogBinnedDensity logBinnedDensity(const std::vector<double>& x, const LogBins& bins,
                                  DensityNormalisation normalisation) {
  LogBinnedDensity result;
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

LogBinnedDensity logBinnedDensity(const std::vector<double>& x, double bins_per_decade,
                                  DensityNormalisation normalisation) {
  return logBinnedDensity(x, LogBins::coveringValues(x, bins_per_decade), normalisation);
}

} // namespace gavel::analysis
