#include "analysis/StretchedExponentialFit.hpp"

#include "analysis/LevenbergMarquardt.hpp"
#include "core/Error.hpp"

#include <algorithm>
#include <cmath>

namespace gavel::analysis {

std::string toString(StretchedExponentialForm form) {
  return form == StretchedExponentialForm::Literal ? "literal" : "scaled";
}

double StretchedExponentialFit::evaluate(double lag) const {
  const double reduced = form == StretchedExponentialForm::Literal ? lag : lag / scale;
  return amplitude * std::exp(-std::pow(reduced, exponent));
}

StretchedExponentialFit fitStretchedExponential(const std::vector<double>& acf, std::size_t lag_min,
                                                std::size_t lag_max,
                                                StretchedExponentialForm form) {
  const std::string what = "gavel::analysis::fitStretchedExponential (" + toString(form) + ")";
  if (lag_min < 1 || lag_max < lag_min || lag_max >= acf.size()) {
    throw Error(what + ": lags [" + std::to_string(lag_min) + ", " + std::to_string(lag_max) +
                "] must satisfy 1 <= j_min <= j_max < " + std::to_string(acf.size()));
  }
  const auto m = static_cast<Eigen::Index>(lag_max - lag_min + 1);
  Eigen::VectorXd lag(m), data(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    lag(i) = static_cast<double>(lag_min) + static_cast<double>(i);
    data(i) = acf[lag_min + static_cast<std::size_t>(i)];
    if (!std::isfinite(data(i))) {
      throw Error(what + ": C(" + std::to_string(lag_min + static_cast<std::size_t>(i)) +
                  ") is not finite");
    }
  }
  StretchedExponentialFit result;
  result.form = form;
  result.lag_min = lag_min;
  result.lag_max = lag_max;
  result.points = static_cast<std::size_t>(m);

  // Start from the best point of a coarse grid over (tau, xi), with A solved linearly
  // (A = sum y g / sum g^2 for g = exp(-(j/tau)^xi)): robust for fast and for very slow decays.
  const bool literal = form == StretchedExponentialForm::Literal;
  double best_rss = INFINITY, amplitude0 = 1.0, scale0 = 1.0, exponent0 = 0.5;
  const double log_scale_min = std::log(0.1 * lag(0)), log_scale_max = std::log(1e6 * lag(m - 1));
  for (int a = 0; a < (literal ? 1 : 60); ++a) {
    const double scale =
        literal ? 1.0 : std::exp(log_scale_min + (log_scale_max - log_scale_min) * a / 59.0);
    for (int b = 0; b < 40; ++b) {
      const double exponent = 0.05 * std::pow(60.0, b / 39.0); // 0.05 ... 3
      double s_yg = 0.0, s_gg = 0.0;
      for (Eigen::Index i = 0; i < m; ++i) {
        const double g = std::exp(-std::pow(lag(i) / scale, exponent));
        s_yg += data(i) * g;
        s_gg += g * g;
      }
      if (!(s_gg > 0.0)) continue;
      const double amplitude = s_yg / s_gg;
      double rss = 0.0;
      for (Eigen::Index i = 0; i < m; ++i) {
        const double r = amplitude * std::exp(-std::pow(lag(i) / scale, exponent)) - data(i);
        rss += r * r;
      }
      if (rss < best_rss) {
        best_rss = rss;
        amplitude0 = amplitude;
        scale0 = scale;
        exponent0 = exponent;
      }
    }
  }
  if (literal) {
    const LeastSquaresModel model = [&lag](const Eigen::VectorXd& p, Eigen::VectorXd& f,
                                           Eigen::MatrixXd& jacobian) {
      for (Eigen::Index i = 0; i < lag.size(); ++i) {
        const double power = std::pow(lag(i), p(1)); // j^xi
        const double decay = std::exp(-power);
        f(i) = p(0) * decay;
        jacobian(i, 0) = decay;
        jacobian(i, 1) = -p(0) * decay * power * std::log(lag(i));
      }
    };
    Eigen::VectorXd initial(2);
    initial << amplitude0, exponent0;
    const LeastSquaresFit fit = levenbergMarquardt(model, data, initial, what);
    result.amplitude = fit.parameters(0);
    result.amplitude_error = fit.errors(0);
    result.exponent = fit.parameters(1);
    result.exponent_error = fit.errors(1);
    result.residual_sum_of_squares = fit.residual_sum_of_squares;
    return result;
  }
  // Scaled form, with u = ln tau as the parameter (tau stays positive and its steps relative);
  // at the minimum cov(tau) = tau^2 cov(u) exactly, the same as fitting tau itself.
  const LeastSquaresModel model = [&lag](const Eigen::VectorXd& p, Eigen::VectorXd& f,
                                         Eigen::MatrixXd& jacobian) {
    for (Eigen::Index i = 0; i < lag.size(); ++i) {
      const double log_ratio = std::log(lag(i)) - p(1);
      const double power = std::exp(p(2) * log_ratio); // (j/tau)^xi
      const double decay = std::exp(-power);
      f(i) = p(0) * decay;
      jacobian(i, 0) = decay;
      jacobian(i, 1) = p(0) * decay * power * p(2);
      jacobian(i, 2) = -p(0) * decay * power * log_ratio;
    }
  };
  Eigen::VectorXd initial(3);
  initial << amplitude0, std::log(scale0), exponent0;
  const LeastSquaresFit fit = levenbergMarquardt(model, data, initial, what, 5000);
  result.amplitude = fit.parameters(0);
  result.amplitude_error = fit.errors(0);
  result.scale = std::exp(fit.parameters(1));
  result.scale_error = result.scale * fit.errors(1);
  result.exponent = fit.parameters(2);
  result.exponent_error = fit.errors(2);
  result.residual_sum_of_squares = fit.residual_sum_of_squares;
  return result;
}

} // namespace gavel::analysis
