#pragma once
/// \file StretchedExponentialFit.hpp
/// Stretched-exponential fits of an autocorrelation function on lags j in [j_min, j_max]
/// (docs/statistics.md section 6; the paper fits j in [1, 30]), by unweighted nonlinear least
/// squares (LevenbergMarquardt, [convention]):
///   literal (paper):  C(j) = A exp(-j^xi)
///   scaled:           C(j) = A exp(-(j/tau)^xi)
/// With the literal form a larger xi decays faster, which contradicts the paper's persistence
/// statement for its xi values (docs/statistics.md section 6, caveat); the scaled form has the
/// decay scale tau free (C = exp(-a j^xi) is the scaled form with A = 1, a = tau^-xi).
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace gavel::analysis {

enum class StretchedExponentialForm { Literal, Scaled };

std::string toString(StretchedExponentialForm form);

struct StretchedExponentialFit {
  StretchedExponentialForm form = StretchedExponentialForm::Literal;
  double amplitude = std::numeric_limits<double>::quiet_NaN(); ///< A [1]
  double amplitude_error = std::numeric_limits<double>::quiet_NaN();
  double exponent = std::numeric_limits<double>::quiet_NaN(); ///< xi [1]
  double exponent_error = std::numeric_limits<double>::quiet_NaN();
  double scale = std::numeric_limits<double>::quiet_NaN(); ///< tau [lags] (scaled)
  double scale_error = std::numeric_limits<double>::quiet_NaN();
  double residual_sum_of_squares = std::numeric_limits<double>::quiet_NaN();
  std::size_t lag_min = 0;
  std::size_t lag_max = 0;
  std::size_t points = 0;

  double evaluate(double lag) const;
};

/// Fits C(j) for j = lag_min ... lag_max, where acf[j] is C(j) (acf[0] = C(0)).
/// Throws gavel::Error when the lags exceed the ACF, a value is not finite, or the fit fails.
StretchedExponentialFit fitStretchedExponential(const std::vector<double>& acf, std::size_t lag_min,
                                                std::size_t lag_max, StretchedExponentialForm form);

} // namespace gavel::analysis
