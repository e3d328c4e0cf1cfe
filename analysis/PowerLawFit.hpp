#pragma once
/// \file PowerLawFit.hpp
/// Maximum-likelihood power-law exponents (docs/statistics.md section 1).
///
/// Truncated (doubly bounded) continuous power law on [a, b] (section 1a, the paper's estimator,
/// Baró & Vives 2012):
///   p(x|alpha) = (alpha-1) x^-alpha / (a^(1-alpha) - b^(1-alpha)),  p(x|1) = 1/(x ln(b/a)),
/// valid for every real alpha (also alpha <= 1). With u = ln(x/a) in [0, U], U = ln(b/a),
/// beta = alpha - 1, u follows a truncated exponential of rate beta and
///   score:     mean(u) = 1/beta - U/(e^(beta U) - 1)        (unique root for 0 < mean(u) < U)
///   curvature: -d2 lnL/dalpha2 = n V(beta), V = 1/beta^2 - U^2/(4 sinh^2(beta U/2)), V(0)=U^2/12
///   error:     sigma_alpha = 1/sqrt(n V(beta_hat))  ("Gaussian approximation of the likelihood")
/// Untruncated estimator (section 1b, Clauset, Shalizi & Newman 2009, Eqs. 3.1-3.2):
///   alpha = 1 + n / sum ln(x_i/x_min),  sigma = (alpha-1)/sqrt(n);
///   unbiased variant alpha = 1 + (n-1)/S, sigma = (alpha-1)/sqrt(n-2).
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace gavel::analysis {

enum class PowerLawMethod { Truncated, Untruncated, UntruncatedUnbiased };

std::string toString(PowerLawMethod method);

struct PowerLawFit {
  PowerLawMethod method = PowerLawMethod::Truncated;
  double exponent = std::numeric_limits<double>::quiet_NaN(); ///< alpha_hat [1]
  double error = std::numeric_limits<double>::quiet_NaN();    ///< sigma_alpha [1]
  std::size_t events = 0;                                 ///< n, events with x_min <= x <= x_max
  double x_min = 0.0;                                     ///< a [unit of x]
  double x_max = std::numeric_limits<double>::infinity(); ///< b [unit of x] (inf: untruncated)
  double log_likelihood = std::numeric_limits<double>::quiet_NaN(); ///< ln L(alpha_hat)
};

/// Truncated MLE from the events of x inside [x_min, x_max] (others are ignored; non-finite
/// values are never inside). Throws gavel::Error when fewer than minimum_events fall inside or
/// when all of them sit on one edge (no finite maximum).
PowerLawFit fitTruncatedPowerLaw(const std::vector<double>& x, double x_min, double x_max,
                                 std::size_t minimum_events = 10);

/// The same from sufficient statistics: n events in [x_min, x_max] with sum of ln(x_i) [ln unit].
PowerLawFit fitTruncatedPowerLawFromSums(std::size_t n, double sum_log_x, double x_min,
                                         double x_max, std::size_t minimum_events = 10);

/// Untruncated MLE from the events with x >= x_min.
PowerLawFit fitUntruncatedPowerLaw(const std::vector<double>& x, double x_min,
                                   bool unbiased = false, std::size_t minimum_events = 10);

/// ln L(alpha) of the truncated power law for n events with sum ln(x_i) = sum_log_x on [a, b].
double truncatedPowerLawLogLikelihood(double alpha, std::size_t n, double sum_log_x, double a,
                                      double b);

/// Truncated power-law CDF F(x) = (1 - (x/a)^-beta)/(1 - (b/a)^-beta) on [a, b] (section 1d).
double truncatedPowerLawCdf(double x, double alpha, double a, double b);

/// Truncated power-law density p(x|alpha) on [a, b] [1/unit of x]; 0 outside.
double truncatedPowerLawDensity(double x, double alpha, double a, double b);

namespace detail {
/// g(s) = 1/s - 1/(e^s - 1): mean(u)/U of a truncated exponential with s = beta U.
double truncatedExponentialMeanFraction(double s);
/// v(s) = 1/s^2 - 1/(4 sinh^2(s/2)), so V(beta) = U^2 v(beta U).
double truncatedExponentialVarianceFraction(double s);
/// Solves g(s) = t for 0 < t < 1.
double solveTruncatedExponentialRate(double t);
} // namespace detail

} // namespace gavel::analysis
