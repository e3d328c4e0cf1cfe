#pragma once
/// \file ScalingRelation.hpp
/// The scaling relation between the exponents, paper Eq. (gamma) (docs/statistics.md section 3):
///   gamma = (1 - kappa)/(1 - epsilon),
/// with first-order propagated errors, d gamma/d kappa = -1/(1-epsilon) and
/// d gamma/d epsilon = (1-kappa)/(1-epsilon)^2 (kappa and epsilon taken as independent), and its
/// inverses kappa = 1 - gamma (1-epsilon), epsilon = 1 - (1-kappa)/gamma (the small points of the
/// paper's exponent figure). Ill-conditioned near kappa ~ epsilon ~ 1.
#include <limits>

namespace gavel::analysis {

/// A value with its one-standard-deviation error.
struct Estimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN();
};

/// gamma = (1-kappa)/(1-epsilon); throws gavel::Error when epsilon = 1.
Estimate gammaFromExponents(Estimate kappa, Estimate epsilon);
/// kappa = 1 - gamma (1 - epsilon).
Estimate kappaFromScaling(Estimate gamma, Estimate epsilon);
/// epsilon = 1 - (1 - kappa)/gamma; throws gavel::Error when gamma = 0.
Estimate epsilonFromScaling(Estimate kappa, Estimate gamma);

/// The consistency check of Table II: the least-squares gamma against (1-kappa)/(1-epsilon).
struct ScalingRelationCheck {
  Estimate gamma_measured;  ///< least-squares gamma of <K~|DeltaU~>
  Estimate gamma_predicted; ///< (1-kappa)/(1-epsilon)
  double difference = std::numeric_limits<double>::quiet_NaN();       ///< measured - predicted
  double difference_error = std::numeric_limits<double>::quiet_NaN(); ///< errors in quadrature
  double z = std::numeric_limits<double>::quiet_NaN(); ///< difference / difference_error
  Estimate kappa_from_scaling;                         ///< 1 - gamma (1 - epsilon)
  Estimate epsilon_from_scaling;                       ///< 1 - (1 - kappa)/gamma
};

ScalingRelationCheck checkScalingRelation(Estimate kappa, Estimate epsilon, Estimate gamma);

} // namespace gavel::analysis
