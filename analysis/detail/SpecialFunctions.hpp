#pragma once
/// \file SpecialFunctions.hpp
/// Special functions the statistics need and the C++ standard library lacks: the regularized
/// incomplete beta function (Student-t p-values) and the standard-normal quantile (Fisher
/// intervals). Sources: NIST DLMF 8.17.22 (continued fraction of I_x(a,b)), 26.2.23 of Abramowitz
/// & Stegun / P. J. Acklam's rational approximation for the normal quantile, refined by one
/// Halley step on erfc (relative error below 1e-15).

namespace gavel::analysis::detail {

/// I_x(a, b) = B(x; a, b) / B(a, b), for a, b > 0 and 0 <= x <= 1.
double regularizedIncompleteBeta(double a, double b, double x);

/// Two-sided p-value P(|T| >= |t|) of Student's t with `dof` degrees of freedom:
/// I_{dof/(dof+t^2)}(dof/2, 1/2).
double studentTwoSidedPValue(double t, double dof);

/// Standard normal CDF Phi(z) = erfc(-z/sqrt 2)/2.
double normalCdf(double z);

/// Phi^{-1}(p) for 0 < p < 1.
double normalQuantile(double p);

} // namespace gavel::analysis::detail
