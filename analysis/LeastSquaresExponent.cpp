#include "analysis/LeastSquaresExponent.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>
#include <vector>

namespace gavel::analysis {

double LeastSquaresExponent::evaluate(double x) const {
  return std::pow(10.0, intercept) * std::pow(x, exponent);
}

LeastSquaresExponent fitConditionalExponent(const ConditionalAverage& average, double x_lower,
                                            double x_upper, bool weighted,
                                            std::size_t minimum_points,
                                            std::size_t minimum_bin_events) {
  std::vector<double> log_x;
  std::vector<double> log_y;
  std::vector<double> weight;
  std::size_t events = 0;
  for (std::size_t k = 0; k < average.centre.size(); ++k) {
    const double x = average.centre[k];
    if (x < x_lower || x > x_upper || average.count[k] == 0 ||
        average.count[k] < minimum_bin_events || !(average.mean[k] > 0.0)) {
      continue;
    }
    if (weighted && !(average.standard_error[k] > 0.0)) continue;
    log_x.push_back(std::log10(x));
    log_y.push_back(std::log10(average.mean[k]));
    if (weighted) {
      const double sigma_log = average.standard_error[k] / (average.mean[k] * std::log(10.0));
      weight.push_back(1.0 / (sigma_log * sigma_log));
    } else {
      weight.push_back(1.0);
    }
    events += average.count[k];
  }
  const std::size_t needed = std::max<std::size_t>(minimum_points, 3);
  if (log_x.size() < needed) {
    throw Error("gavel::analysis::fitConditionalExponent: " + std::to_string(log_x.size()) +
                " usable bins in [" + detail::formatNumber(x_lower) + ", " +
                detail::formatNumber(x_upper) + "]" + (weighted ? " (with a standard error)" : "") +
                (minimum_bin_events > 1
                     ? " (bins of at least " + std::to_string(minimum_bin_events) + " events)"
                     : "") +
                "; at least " + std::to_string(needed) + " are needed");
  }
  // Weighted means and sums about them (w = 1 for OLS).
  double sum_w = 0.0, mean_x = 0.0, mean_y = 0.0;
  for (std::size_t i = 0; i < log_x.size(); ++i) {
    sum_w += weight[i];
    mean_x += weight[i] * log_x[i];
    mean_y += weight[i] * log_y[i];
  }
  mean_x /= sum_w;
  mean_y /= sum_w;
  double s_xx = 0.0, s_xy = 0.0;
  for (std::size_t i = 0; i < log_x.size(); ++i) {
    s_xx += weight[i] * (log_x[i] - mean_x) * (log_x[i] - mean_x);
    s_xy += weight[i] * (log_x[i] - mean_x) * (log_y[i] - mean_y);
  }
  if (!(s_xx > 0.0)) {
    throw Error("gavel::analysis::fitConditionalExponent: all usable bins share one x");
  }
  LeastSquaresExponent fit;
  fit.exponent = s_xy / s_xx;
  fit.intercept = mean_y - fit.exponent * mean_x;
  double chi_squared = 0.0; // weighted residual sum of squares
  for (std::size_t i = 0; i < log_x.size(); ++i) {
    const double residual = log_y[i] - fit.intercept - fit.exponent * log_x[i];
    chi_squared += weight[i] * residual * residual;
  }
  const double dof = static_cast<double>(log_x.size()) - 2.0;
  // OLS: variance of the slope s^2/S_xx with s^2 = RSS/dof; weighted: 1/S_xx (absolute sigma).
  const double residual_variance = weighted ? 1.0 : chi_squared / dof;
  fit.error = std::sqrt(residual_variance / s_xx);
  fit.intercept_error = std::sqrt(residual_variance * (1.0 / sum_w + mean_x * mean_x / s_xx));
  fit.reduced_chi_squared = weighted ? chi_squared / dof : std::numeric_limits<double>::quiet_NaN();
  fit.points = log_x.size();
  fit.events = events;
  fit.weighted = weighted;
  fit.x_lower = x_lower;
  fit.x_upper = x_upper;
  return fit;
}

} // namespace gavel::analysis
