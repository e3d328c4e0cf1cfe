#include "analysis/Sampling.hpp"

#include <algorithm>
#include <cmath>

namespace gavel::analysis {

double uniformOpen(std::mt19937_64& generator) {
  return (static_cast<double>(generator() >> 11) + 0.5) * 0x1.0p-53;
}

double sampleExponential(double mean, std::mt19937_64& generator) {
  return -mean * std::log(uniformOpen(generator));
}

double sampleNormal(std::mt19937_64& generator) {
  const double radius = std::sqrt(-2.0 * std::log(uniformOpen(generator)));
  return radius * std::cos(2.0 * M_PI * uniformOpen(generator));
}

double truncatedPowerLawQuantile(double v, double alpha, double a, double b) {
  const double beta = alpha - 1.0;
  const double range = std::log(b / a);
  if (std::fabs(beta * range) < 1e-12) return a * std::exp(v * range);
  // ln(x/a) = -log1p(v expm1(-beta U)) / beta
  return a * std::exp(-std::log1p(v * std::expm1(-beta * range)) / beta);
}

std::vector<double> sampleTruncatedPowerLaw(double alpha, double a, double b, std::size_t count,
                                            std::mt19937_64& generator) {
  std::vector<double> x(count);
  for (double& value : x) value = truncatedPowerLawQuantile(uniformOpen(generator), alpha, a, b);
  return x;
}

std::vector<double> sampleWeibullRenewalTimes(double theta, double mean_interval, std::size_t count,
                                              std::mt19937_64& generator) {
  // Unit-mean Weibull of shape k = 1 + theta: scale 1/Gamma(1 + 1/k), docs/statistics.md
  // section 4.
  const double shape = 1.0 + theta;
  const double scale = mean_interval / std::tgamma(1.0 + 1.0 / shape);
  std::vector<double> times(count);
  double t = 0.0;
  for (double& time : times) {
    time = t;
    t += scale * std::pow(-std::log(uniformOpen(generator)), 1.0 / shape);
  }
  return times;
}

std::vector<double> sampleClusteredTimes(double parent_interval, double mean_offspring,
                                         double offspring_delay, std::size_t count,
                                         std::mt19937_64& generator) {
  std::vector<double> times;
  times.reserve(count + 64);
  double parent = 0.0;
  while (times.size() < count) {
    parent += sampleExponential(parent_interval, generator);
    times.push_back(parent);
    // Poisson(mean_offspring) by counting exponential arrivals in unit time.
    double clock = sampleExponential(1.0, generator);
    while (clock < mean_offspring) {
      times.push_back(parent + sampleExponential(offspring_delay, generator));
      clock += sampleExponential(1.0, generator);
    }
  }
  std::sort(times.begin(), times.end());
  times.resize(count);
  return times;
}

} // namespace gavel::analysis
