#include "analysis/FiniteSizeScaling.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

double FiniteSizeScaling::scale(double particles, double confining_stress) const {
  if (!(particles > 0.0) || !(confining_stress > 0.0) || !std::isfinite(particles) ||
      !std::isfinite(confining_stress)) {
    throw Error("gavel::analysis::FiniteSizeScaling: N and sigma_x must be positive and finite, "
                "got N = " +
                detail::formatNumber(particles) +
                ", sigma_x = " + detail::formatNumber(confining_stress) + " N/m");
  }
  return std::pow(particles, gamma_N) * std::pow(confining_stress, gamma_sigma);
}

std::vector<double> FiniteSizeScaling::rescale(const std::vector<double>& x, double particles,
                                               double confining_stress) const {
  const double factor = 1.0 / scale(particles, confining_stress);
  std::vector<double> rescaled(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) rescaled[i] = x[i] * factor;
  return rescaled;
}

} // namespace gavel::analysis
