#pragma once
/// \file BinnedDensity.hpp
/// Binned probability densities with Poisson errors. Logarithmic bins, docs/statistics.md
/// section 2:
///   p_k = n_k / (N_norm (b_{k+1} - b_k)),  error_k = sqrt(n_k) / (N_norm (b_{k+1} - b_k)).
/// N_norm = "total": all finite values given (the histogram integrates to the fraction inside
/// the binned range); "in range": the values inside the bins (it integrates to 1).
/// Linear bins [k w, (k+1) w) from 0 serve the linear-log interevent plots (paper Fig. 9b).
#include "analysis/LogBins.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace gavel::analysis {

enum class DensityNormalisation { Total, InRange };

std::string toString(DensityNormalisation normalisation);

struct BinnedDensity {
  std::vector<double> lower_edge;      ///< b_k [unit of x]
  std::vector<double> upper_edge;      ///< b_{k+1} [unit of x]
  std::vector<double> centre;          ///< sqrt(b_k b_{k+1}) (log) or midpoint (linear) [unit of x]
  std::vector<std::size_t> count;      ///< n_k
  std::vector<double> density;         ///< p_k [1/unit of x]
  std::vector<double> error;           ///< sqrt(n_k)/(N_norm width) [1/unit of x]
  std::size_t normalisation_count = 0; ///< N_norm
  DensityNormalisation normalisation = DensityNormalisation::Total;
};

/// Density of the positive finite values of x on `bins`.
BinnedDensity logBinnedDensity(const std::vector<double>& x, const LogBins& bins,
                               DensityNormalisation normalisation = DensityNormalisation::Total);

/// Density on the grid of bins_per_decade anchored at 1 covering the values of x.
BinnedDensity logBinnedDensity(const std::vector<double>& x, double bins_per_decade,
                               DensityNormalisation normalisation = DensityNormalisation::Total);

/// Density of the finite non-negative values of x in bins [k w, (k+1) w), k = 0 ... up to the
/// largest value; centres at (k + 1/2) w. Throws gavel::Error for w <= 0 or no such values.
BinnedDensity linearBinnedDensity(const std::vector<double>& x, double bin_width,
                                  DensityNormalisation normalisation = DensityNormalisation::Total);

} // namespace gavel::analysis
