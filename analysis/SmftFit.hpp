#pragma once
/// \file SmftFit.hpp
/// The SMFT macroscopic curve, paper Eq. (critSMFT) sigma(eps) ~ sigma_c (1 - exp(-eps)) in
/// scaled units; in physical units (docs/statistics.md section 8)
///   sigma(eps) = sigma_c [1 - exp(-(eps - eps_origin)/eps0)],
/// fitted by unweighted nonlinear least squares over (sigma_c, eps0), with eps_origin fixed or
/// fitted too. Start: sigma_c = max sigma; eps0 = the strain at which sigma first reaches
/// (1 - 1/e) max sigma, measured from the origin.
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

namespace gavel::analysis {

struct SmftFit {
  double critical_stress = std::numeric_limits<double>::quiet_NaN();       ///< sigma_c [N/m]
  double critical_stress_error = std::numeric_limits<double>::quiet_NaN(); ///< [N/m]
  double strain_scale = std::numeric_limits<double>::quiet_NaN();          ///< eps0 [1]
  double strain_scale_error = std::numeric_limits<double>::quiet_NaN();
  double strain_origin = 0.0;                                            ///< eps_origin [1]
  double strain_origin_error = std::numeric_limits<double>::quiet_NaN(); ///< NaN when fixed
  bool origin_fitted = false;
  double residual_sum_of_squares = std::numeric_limits<double>::quiet_NaN(); ///< [(N/m)^2]
  std::size_t points = 0;

  double evaluate(double strain) const; ///< [N/m]
};

/// Pairs with a non-finite value are left out. fixed_origin: the origin to hold fixed, or
/// std::nullopt to fit it. Throws gavel::Error for fewer than 10 points, a non-positive maximum
/// stress, or a failed fit.
SmftFit fitSmft(const std::vector<double>& strain, const std::vector<double>& stress,
                std::optional<double> fixed_origin = 0.0);

} // namespace gavel::analysis
