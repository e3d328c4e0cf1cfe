#pragma once
/// \file LeastSquaresExponent.hpp
/// Least-squares exponent of a conditional average (docs/statistics.md section 3):
///   log10 <y|x>_k = c + gamma log10 x_k
/// over the bins whose geometric centre x_k lies in [x_lower, x_upper] and whose mean is
/// positive. Unweighted OLS (the default, [convention]) gives gamma's error as the OLS standard
/// error s sqrt(1/S_xx), s^2 = RSS/(m-2). The weighted variant uses
/// sigma_log = sem/(<y> ln 10) and returns the error from the weights (absolute sigma) together
/// with the reduced chi^2.
#include "analysis/ConditionalAverage.hpp"

#include <cstddef>
#include <limits>
#include <string>

namespace gavel::analysis {

struct LeastSquaresExponent {
  double exponent = std::numeric_limits<double>::quiet_NaN();            ///< gamma [1]
  double error = std::numeric_limits<double>::quiet_NaN();               ///< sigma_gamma [1]
  double intercept = std::numeric_limits<double>::quiet_NaN();           ///< c = log10 prefactor
  double intercept_error = std::numeric_limits<double>::quiet_NaN();     ///< sigma_c
  double reduced_chi_squared = std::numeric_limits<double>::quiet_NaN(); ///< weighted only
  std::size_t points = 0;                                                ///< bins used
  std::size_t events = 0;                                                ///< events in those bins
  bool weighted = false;
  double x_lower = 0.0; ///< [unit of x]
  double x_upper = 0.0; ///< [unit of x]

  /// The fitted power law 10^c x^gamma [unit of y].
  double evaluate(double x) const;
};

/// Bins with fewer than minimum_bin_events events are left out. Throws gavel::Error when fewer
/// than minimum_points bins qualify (at least 3, so that the error has one degree of freedom).
LeastSquaresExponent fitConditionalExponent(const ConditionalAverage& average, double x_lower,
                                            double x_upper, bool weighted = false,
                                            std::size_t minimum_points = 3,
                                            std::size_t minimum_bin_events = 1);

} // namespace gavel::analysis
