#include "analysis/WeibullRenewal.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

std::string toString(WeibullForm form) {
  return form == WeibullForm::Paper ? "paper" : "unit_mean";
}

WeibullRenewal::WeibullRenewal(double theta, WeibullForm form)
    : _theta(theta)
    , _form(form)
    , _scale(1.0) {
  if (!(theta > -1.0) || !std::isfinite(theta)) {
    throw Error("gavel::analysis::WeibullRenewal: theta must be finite and > -1, got " +
                detail::formatNumber(theta));
  }
  if (form == WeibullForm::UnitMean) _scale = 1.0 / std::tgamma(1.0 + 1.0 / shape());
}

double WeibullRenewal::density(double x) const {
  if (x < 0.0) return 0.0;
  const double k = shape();
  const double y = x / _scale;
  if (y == 0.0) return k == 1.0 ? 1.0 / _scale : (k > 1.0 ? 0.0 : INFINITY);
  return (k / _scale) * std::pow(y, k - 1.0) * std::exp(-std::pow(y, k));
}

double WeibullRenewal::cdf(double x) const {
  if (x <= 0.0) return 0.0;
  return -std::expm1(-std::pow(x / _scale, shape()));
}

double WeibullRenewal::mean() const {
  return _scale * std::tgamma(1.0 + 1.0 / shape());
}

} // namespace gavel::analysis
