#include "analysis/PowerLawFit.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

using detail::formatNumber;

std::string toString(PowerLawMethod method) {
  switch (method) {
  case PowerLawMethod::Truncated:
    return "truncated";
  case PowerLawMethod::Untruncated:
    return "untruncated";
  case PowerLawMethod::UntruncatedUnbiased:
    return "untruncated_unbiased";
  }
  return "unknown";
}

namespace detail {

double truncatedExponentialMeanFraction(double s) {
  // Series 1/2 - s/12 + s^3/720 near s = 0 (docs/statistics.md section 1a) avoids the cancellation.
  if (std::fabs(s) < 1e-3) return 0.5 - s / 12.0 + s * s * s / 720.0;
  return 1.0 / s - 1.0 / std::expm1(s);
}

double truncatedExponentialVarianceFraction(double s) {
  // Series 1/12 - s^2/240 + s^4/6048 near s = 0 (docs/statistics.md section 1a).
  const double s2 = s * s;
  if (std::fabs(s) < 1e-2) return 1.0 / 12.0 - s2 / 240.0 + s2 * s2 / 6048.0;
  const double half_sinh = std::sinh(0.5 * s);
  return 1.0 / s2 - 1.0 / (4.0 * half_sinh * half_sinh);
}

double solveTruncatedExponentialRate(double t) {
  if (!(t > 0.0) || !(t < 1.0)) {
    throw Error("gavel::analysis::solveTruncatedExponentialRate: mean(u)/U must be in (0, 1), "
                "got " +
                formatNumber(t));
  }
  // g(-s) = 1 - g(s): solve on s >= 0 for t <= 1/2 and mirror.
  if (t > 0.5) return -solveTruncatedExponentialRate(1.0 - t);
  if (t == 0.5) return 0.0;
  // g decreases from 1/2 at s = 0 and g(s) < 1/s, so the root lies in [0, 1/t].
  double lower = 0.0;
  double upper = 1.0 / t;
  double s = std::min(upper, 12.0 * (0.5 - t)); // near s = 0, g ~ 1/2 - s/12
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double residual = truncatedExponentialMeanFraction(s) - t; // decreasing in s
    if (residual > 0.0)
      lower = s;
    else
      upper = s;
    const double slope = -truncatedExponentialVarianceFraction(s); // g'(s) = -v(s)
    double next = s - residual / slope;
    if (!(next > lower && next < upper)) next = 0.5 * (lower + upper); // safeguarded Newton
    if (std::fabs(next - s) <= 1e-14 * std::max(1.0, std::fabs(s))) return next;
    s = next;
  }
  return s;
}

namespace {
/// ln[s / (1 - e^-s)], stable for all s (the normaliser of the truncated exponential times U).
double logTruncatedExponentialNormaliser(double s) {
  if (std::fabs(s) < 1e-8) return 0.5 * s;
  if (s > 0.0) return std::log(s) - std::log1p(-std::exp(-s));
  return std::log(-s) + s - std::log1p(-std::exp(s));
}
} // namespace

} // namespace detail

double truncatedPowerLawLogLikelihood(double alpha, std::size_t n, double sum_log_x, double a,
                                      double b) {
  // docs/statistics.md section 1a:
  // ln L = n ln[beta/(1 - e^-beta U)] + n (alpha-1) ln a - alpha sum ln x_i.
  const double range = std::log(b / a);
  const double beta = alpha - 1.0;
  const double count = static_cast<double>(n);
  return count * (detail::logTruncatedExponentialNormaliser(beta * range) - std::log(range)) +
         count * beta * std::log(a) - alpha * sum_log_x;
}

double truncatedPowerLawCdf(double x, double alpha, double a, double b) {
  if (x <= a) return 0.0;
  if (x >= b) return 1.0;
  const double beta = alpha - 1.0;
  const double u = std::log(x / a);
  const double range = std::log(b / a);
  if (std::fabs(beta * range) < 1e-12) return u / range;
  return std::expm1(-beta * u) / std::expm1(-beta * range);
}

double truncatedPowerLawDensity(double x, double alpha, double a, double b) {
  if (x < a || x > b) return 0.0;
  const double beta = alpha - 1.0;
  const double range = std::log(b / a);
  // p(x) = [beta/(1 - e^-beta U)] e^(-beta u) / x, u = ln(x/a).
  const double s = beta * range;
  const double normaliser = std::fabs(s) < 1e-12 ? 1.0 / range : beta / (-std::expm1(-s));
  return normaliser * std::exp(-beta * std::log(x / a)) / x;
}

PowerLawFit fitTruncatedPowerLawFromSums(std::size_t n, double sum_log_x, double x_min,
                                         double x_max, std::size_t minimum_events) {
  const std::string window = "[" + formatNumber(x_min) + ", " + formatNumber(x_max) + "]";
  if (!(x_min > 0.0) || !(x_max > x_min) || !std::isfinite(x_max)) {
    throw Error("gavel::analysis::fitTruncatedPowerLaw: window " + window +
                " must satisfy 0 < x_min < x_max < inf");
  }
  const std::size_t needed = std::max<std::size_t>(minimum_events, 2);
  if (n < needed) {
    throw Error("gavel::analysis::fitTruncatedPowerLaw: window " + window + " holds " +
                std::to_string(n) + " events; at least " + std::to_string(needed) + " are needed");
  }
  const double range = std::log(x_max / x_min);                               // U
  const double mean_u = sum_log_x / static_cast<double>(n) - std::log(x_min); // mean ln(x/a)
  const double t = mean_u / range;
  if (!(t > 1e-12) || !(t < 1.0 - 1e-12)) {
    throw Error("gavel::analysis::fitTruncatedPowerLaw: all " + std::to_string(n) +
                " events of window " + window +
                " sit on one edge; the likelihood has no "
                "finite maximum");
  }
  const double s = detail::solveTruncatedExponentialRate(t);
  PowerLawFit fit;
  fit.method = PowerLawMethod::Truncated;
  fit.exponent = 1.0 + s / range;
  const double information =
      static_cast<double>(n) * range * range * detail::truncatedExponentialVarianceFraction(s);
  fit.error = 1.0 / std::sqrt(information);
  fit.events = n;
  fit.x_min = x_min;
  fit.x_max = x_max;
  fit.log_likelihood = truncatedPowerLawLogLikelihood(fit.exponent, n, sum_log_x, x_min, x_max);
  return fit;
}

PowerLawFit fitTruncatedPowerLaw(const std::vector<double>& x, double x_min, double x_max,
                                 std::size_t minimum_events) {
  std::size_t n = 0;
  double sum_log_x = 0.0;
  for (double value : x) {
    if (value >= x_min && value <= x_max) { // false for NaN
      ++n;
      sum_log_x += std::log(value);
    }
  }
  return fitTruncatedPowerLawFromSums(n, sum_log_x, x_min, x_max, minimum_events);
}

PowerLawFit fitUntruncatedPowerLaw(const std::vector<double>& x, double x_min, bool unbiased,
                                   std::size_t minimum_events) {
  if (!(x_min > 0.0) || !std::isfinite(x_min)) {
    throw Error("gavel::analysis::fitUntruncatedPowerLaw: x_min must be positive and finite, "
                "got " +
                formatNumber(x_min));
  }
  std::size_t n = 0;
  double sum_log_ratio = 0.0; // S = sum ln(x_i/x_min)
  double sum_log_x = 0.0;
  for (double value : x) {
    if (value >= x_min && std::isfinite(value)) {
      ++n;
      sum_log_ratio += std::log(value / x_min);
      sum_log_x += std::log(value);
    }
  }
  const std::size_t needed = std::max<std::size_t>(minimum_events, unbiased ? 3 : 2);
  if (n < needed) {
    throw Error("gavel::analysis::fitUntruncatedPowerLaw: " + std::to_string(n) +
                " events at or above x_min = " + formatNumber(x_min) + "; at least " +
                std::to_string(needed) + " are needed");
  }
  if (!(sum_log_ratio > 0.0)) {
    throw Error("gavel::analysis::fitUntruncatedPowerLaw: all events equal x_min = " +
                formatNumber(x_min) + "; the likelihood has no finite maximum");
  }
  const double count = static_cast<double>(n);
  PowerLawFit fit;
  fit.method = unbiased ? PowerLawMethod::UntruncatedUnbiased : PowerLawMethod::Untruncated;
  fit.exponent = 1.0 + (unbiased ? count - 1.0 : count) / sum_log_ratio;
  fit.error = (fit.exponent - 1.0) / std::sqrt(unbiased ? count - 2.0 : count);
  fit.events = n;
  fit.x_min = x_min;
  const double beta = fit.exponent - 1.0;
  // ln L = n ln(beta) + n beta ln(x_min) - alpha sum ln x_i.
  fit.log_likelihood =
      count * std::log(beta) + count * beta * std::log(x_min) - fit.exponent * sum_log_x;
  return fit;
}

} // namespace gavel::analysis
