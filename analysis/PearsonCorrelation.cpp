#include "analysis/PearsonCorrelation.hpp"

#include "analysis/detail/Numerics.hpp"
#include "analysis/detail/SpecialFunctions.hpp"
#include "core/Error.hpp"

#include <algorithm>
#include <cmath>

namespace gavel::analysis {

PearsonCorrelation pearsonCorrelation(const std::vector<double>& x, const std::vector<double>& y,
                                      double confidence) {
  const std::string what = "gavel::analysis::pearsonCorrelation";
  if (x.size() != y.size()) {
    throw Error(what + ": x has " + std::to_string(x.size()) + " values but y has " +
                std::to_string(y.size()));
  }
  if (x.size() < 3) {
    throw Error(what + ": " + std::to_string(x.size()) + " pairs; at least 3 are needed");
  }
  if (detail::countNonFinite(x) + detail::countNonFinite(y) > 0) {
    throw Error(what + ": " +
                std::to_string(detail::countNonFinite(x) + detail::countNonFinite(y)) +
                " values are not finite");
  }
  if (detail::isConstant(x) || detail::isConstant(y)) {
    throw Error(what + ": " + std::string(detail::isConstant(x) ? "x" : "y") +
                " is constant; the correlation is undefined");
  }
  if (!(confidence > 0.0) || !(confidence < 1.0)) {
    throw Error(what + ": confidence must be in (0, 1), got " + detail::formatNumber(confidence));
  }
  const double mean_x = detail::mean(x), mean_y = detail::mean(y);
  double s_xy = 0.0, s_xx = 0.0, s_yy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - mean_x, dy = y[i] - mean_y;
    s_xy += dx * dy;
    s_xx += dx * dx;
    s_yy += dy * dy;
  }
  PearsonCorrelation result;
  result.n = x.size();
  result.confidence = confidence;
  result.r = std::clamp(s_xy / std::sqrt(s_xx * s_yy), -1.0, 1.0);
  const double dof = static_cast<double>(result.n) - 2.0;
  const double one_minus_r2 = 1.0 - result.r * result.r;
  if (one_minus_r2 <= 0.0) {
    result.t_statistic = std::copysign(INFINITY, result.r);
    result.p_value = 0.0;
  } else {
    result.t_statistic = result.r * std::sqrt(dof / one_minus_r2);
    result.p_value = detail::studentTwoSidedPValue(result.t_statistic, dof);
  }
  if (result.n > 3) {
    const double z = std::atanh(std::clamp(result.r, -1.0 + 1e-16, 1.0 - 1e-16));
    const double half_width = detail::normalQuantile(0.5 * (1.0 + confidence)) /
                              std::sqrt(static_cast<double>(result.n) - 3.0);
    result.lower = std::tanh(z - half_width);
    result.upper = std::tanh(z + half_width);
  }
  return result;
}

} // namespace gavel::analysis
