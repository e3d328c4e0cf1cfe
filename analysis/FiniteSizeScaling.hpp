#pragma once
/// \file FiniteSizeScaling.hpp
/// Finite-size-scaling rescaling of avalanche sizes, paper Eq. (scaleX) as used in practice
/// (docs/statistics.md section 2): x~ = x / (N^gamma_N sigma_x^gamma_sigma), with the constant x~*
/// absorbed and gamma_eps = 0. Densities transform with the Jacobian, P~(x~) = x* P(x); binning
/// x~ directly does that. The paper's exponents (section 0): Delta U gamma_N = 0.50,
/// gamma_sigma = 1.85; K gamma_N = 0, gamma_sigma = 1.50.
#include <vector>

namespace gavel::analysis {

struct FiniteSizeScaling {
  double gamma_N = 0.0;     ///< exponent of the particle number N [1]
  double gamma_sigma = 0.0; ///< exponent of the confining stress sigma_x [1]

  static FiniteSizeScaling energyDropPaper() { return {0.50, 1.85}; }
  static FiniteSizeScaling kineticPeakPaper() { return {0.00, 1.50}; }

  /// x* / x~* = N^gamma_N sigma_x^gamma_sigma [unit of x / unit of x~]; sigma_x in N/m.
  double scale(double particles, double confining_stress) const;
  /// x~ = x / scale(N, sigma_x), element-wise (non-finite values stay non-finite).
  std::vector<double> rescale(const std::vector<double>& x, double particles,
                              double confining_stress) const;
};

} // namespace gavel::analysis
