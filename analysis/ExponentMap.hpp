#pragma once
/// \file ExponentMap.hpp
/// Baró-Vives maximum-likelihood exponent maps (docs/statistics.md section 1a): the truncated MLE
/// alpha_hat(x_min, x_max) on a grid of both cut-offs, and alpha_hat(x_min) with x_max = inf
/// (the untruncated estimator), to look for a plateau where the exponent is stable. Cells with
/// x_max <= x_min, fewer than minimum_events events or no finite maximum hold NaN.
#include <Eigen/Dense>

#include <cstddef>
#include <vector>

namespace gavel::analysis {

struct ExponentMap {
  std::vector<double> x_min;                ///< lower cut-offs [unit of x]
  std::vector<double> x_max;                ///< upper cut-offs [unit of x]
  Eigen::MatrixXd exponent;                 ///< alpha_hat(x_min[i], x_max[j])
  Eigen::MatrixXd error;                    ///< sigma_alpha
  Eigen::MatrixXd events;                   ///< n in the window
  std::vector<double> untruncated_exponent; ///< alpha_hat(x_min[i], inf)
  std::vector<double> untruncated_error;
};

/// `points` cut-offs per axis, log-spaced over [lowest, highest] of the positive finite x
/// (or over [grid_lower, grid_upper] when both are positive).
ExponentMap exponentMap(const std::vector<double>& x, std::size_t points,
                        std::size_t minimum_events = 10, double grid_lower = 0.0,
                        double grid_upper = 0.0);

/// `points` values log-spaced over [lower, upper], both ends included.
std::vector<double> logSpaced(double lower, double upper, std::size_t points);

} // namespace gavel::analysis
