#include "analysis/ScalingRelation.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

Estimate gammaFromExponents(Estimate kappa, Estimate epsilon) {
  const double denominator = 1.0 - epsilon.value;
  if (denominator == 0.0) {
    throw Error("gavel::analysis::gammaFromExponents: epsilon = 1 makes (1-kappa)/(1-epsilon) "
                "undefined");
  }
  const double d_kappa = -1.0 / denominator;
  const double d_epsilon = (1.0 - kappa.value) / (denominator * denominator);
  return {(1.0 - kappa.value) / denominator,
          std::hypot(d_kappa * kappa.error, d_epsilon * epsilon.error)};
}

Estimate kappaFromScaling(Estimate gamma, Estimate epsilon) {
  // d/d gamma = -(1 - epsilon), d/d epsilon = gamma.
  return {1.0 - gamma.value * (1.0 - epsilon.value),
          std::hypot((1.0 - epsilon.value) * gamma.error, gamma.value * epsilon.error)};
}

Estimate epsilonFromScaling(Estimate kappa, Estimate gamma) {
  if (gamma.value == 0.0) {
    throw Error("gavel::analysis::epsilonFromScaling: gamma = 0 makes 1 - (1-kappa)/gamma "
                "undefined");
  }
  // d/d kappa = 1/gamma, d/d gamma = (1 - kappa)/gamma^2.
  return {1.0 - (1.0 - kappa.value) / gamma.value,
          std::hypot(kappa.error / gamma.value,
                     (1.0 - kappa.value) * gamma.error / (gamma.value * gamma.value))};
}

ScalingRelationCheck checkScalingRelation(Estimate kappa, Estimate epsilon, Estimate gamma) {
  ScalingRelationCheck check;
  check.gamma_measured = gamma;
  check.gamma_predicted = gammaFromExponents(kappa, epsilon);
  check.difference = gamma.value - check.gamma_predicted.value;
  check.difference_error = std::hypot(gamma.error, check.gamma_predicted.error);
  check.z = check.difference / check.difference_error;
  check.kappa_from_scaling = kappaFromScaling(gamma, epsilon);
  check.epsilon_from_scaling = epsilonFromScaling(kappa, gamma);
  return check;
}

} // namespace gavel::analysis
