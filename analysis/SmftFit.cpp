#include "analysis/SmftFit.hpp"

#include "analysis/LevenbergMarquardt.hpp"
#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <algorithm>
#include <cmath>

namespace gavel::analysis {

double SmftFit::evaluate(double strain) const {
  return critical_stress * -std::expm1(-(strain - strain_origin) / strain_scale);
}

SmftFit fitSmft(const std::vector<double>& strain, const std::vector<double>& stress,
                std::optional<double> fixed_origin) {
  const std::string what = "gavel::analysis::fitSmft";
  if (strain.size() != stress.size()) {
    throw Error(what + ": " + std::to_string(strain.size()) + " strains but " +
                std::to_string(stress.size()) + " stresses");
  }
  std::vector<double> eps, sigma;
  for (std::size_t i = 0; i < strain.size(); ++i) {
    if (std::isfinite(strain[i]) && std::isfinite(stress[i])) {
      eps.push_back(strain[i]);
      sigma.push_back(stress[i]);
    }
  }
  if (eps.size() < 10) {
    throw Error(what + ": " + std::to_string(eps.size()) +
                " finite (strain, stress) points; at least 10 are needed");
  }
  const auto max_at = std::max_element(sigma.begin(), sigma.end());
  const double sigma_max = *max_at;
  if (!(sigma_max > 0.0)) {
    throw Error(what + ": the largest stress is " + detail::formatNumber(sigma_max) +
                " N/m; the SMFT curve needs a positive one");
  }
  const double origin0 = fixed_origin ? *fixed_origin : *std::min_element(eps.begin(), eps.end());
  // eps0 start: first strain where sigma reaches (1 - 1/e) of its maximum (points in strain order).
  std::vector<std::size_t> order(eps.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&eps](std::size_t a, std::size_t b) { return eps[a] < eps[b]; });
  double scale0 = std::nan("");
  for (std::size_t i : order) {
    if (sigma[i] >= (1.0 - std::exp(-1.0)) * sigma_max) {
      scale0 = eps[i] - origin0;
      break;
    }
  }
  const double span = eps[order.back()] - eps[order.front()];
  if (!(scale0 > 0.0)) scale0 = std::max(0.1 * span, 1e-12);

  const auto m = static_cast<Eigen::Index>(eps.size());
  Eigen::VectorXd x(m), data(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    x(i) = eps[static_cast<std::size_t>(i)];
    data(i) = sigma[static_cast<std::size_t>(i)];
  }
  SmftFit result;
  result.points = eps.size();
  result.origin_fitted = !fixed_origin.has_value();
  // Parameters (sigma_c, eps0[, eps_origin]); f = sigma_c (1 - e^-u), u = (eps - origin)/eps0.
  const double origin_fixed = origin0;
  const bool fit_origin = result.origin_fitted;
  const LeastSquaresModel model = [&x, fit_origin, origin_fixed](const Eigen::VectorXd& p,
                                                                 Eigen::VectorXd& f,
                                                                 Eigen::MatrixXd& jacobian) {
    const double origin = fit_origin ? p(2) : origin_fixed;
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double u = (x(i) - origin) / p(1);
      const double decay = std::exp(-u);
      f(i) = p(0) * (1.0 - decay);
      jacobian(i, 0) = 1.0 - decay;
      jacobian(i, 1) = -p(0) * decay * u / p(1);
      if (fit_origin) jacobian(i, 2) = -p(0) * decay / p(1);
    }
  };
  Eigen::VectorXd initial(fit_origin ? 3 : 2);
  initial(0) = sigma_max;
  initial(1) = scale0;
  if (fit_origin) initial(2) = origin0;
  const LeastSquaresFit fit = levenbergMarquardt(model, data, initial, what);
  result.critical_stress = fit.parameters(0);
  result.critical_stress_error = fit.errors(0);
  result.strain_scale = fit.parameters(1);
  result.strain_scale_error = fit.errors(1);
  result.strain_origin = fit_origin ? fit.parameters(2) : origin_fixed;
  if (fit_origin) result.strain_origin_error = fit.errors(2);
  result.residual_sum_of_squares = fit.residual_sum_of_squares;
  return result;
}

} // namespace gavel::analysis
