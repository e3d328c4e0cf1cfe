#include "analysis/StretchedExponentialFit.hpp"

#include "analysis/LevenbergMarquardt.hpp"
#include "host/Error.hpp"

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

StretchedExponentialFit fitStretchedExponential(const std::vector<double>& acf,
                                                std::size_t lag_min, std::size_t lag_max,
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

  if (form == StretchedExponentialForm::Literal) {
    // Start: A from C(1) = A/e (or the first lag), xi the median of ln(-ln(C/A))/ln j.
    const double amplitude0 = std::max(data(0) * std::exp(std::pow(lag(0), 0.5)), 1e-3);
    std::vector<double> exponents;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (lag(i) > 1.0 && data(i) > 0.0 && data(i) < amplitude0) {
        exponents.push_back(std::log(-std::log(data(i) / amplitude0)) / std::log(lag(i)));
      }
    }
    double exponent0 = 0.5;
    if (!exponents.empty()) {
      std::nth_element(exponents.begin(), exponents.begin() + exponents.size() / 2,
                       exponents.end());
      exponent0 = std::clamp(exponents[exponents.size() / 2], 0.05, 3.0);
    }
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

  // Scaled form. Start: A slightly above the largest C; then ln(-ln(C/A)) = xi ln j - xi ln tau
  // is a straight line in ln j.
  const double amplitude0 = std::max(1.05 * data.maxCoeff(), 1e-3);
  double s_x = 0.0, s_y = 0.0, s_xx = 0.0, s_xy = 0.0, count = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (data(i) > 0.0 && data(i) < amplitude0) {
      const double x = std::log(lag(i));
      const double y = std::log(-std::log(data(i) / amplitude0));
      s_x += x;
      s_y += y;
      s_xx += x * x;
      s_xy += x * y;
      count += 1.0;
    }
  }
  double exponent0 = 0.5;
  double scale0 = lag(m / 2);
  if (count >= 2.0 && count * s_xx - s_x * s_x > 0.0) {
    const double slope = (count * s_xy - s_x * s_y) / (count * s_xx - s_x * s_x);
    const double intercept = (s_y - slope * s_x) / count;
    if (slope > 0.02) {
      exponent0 = std::min(slope, 3.0);
      scale0 = std::exp(-intercept / slope);
    }
  }
  if (!std::isfinite(scale0) || !(scale0 > 0.0)) scale0 = lag(m / 2);
  const LeastSquaresModel model = [&lag](const Eigen::VectorXd& p, Eigen::VectorXd& f,
                                         Eigen::MatrixXd& jacobian) {
    for (Eigen::Index i = 0; i < lag.size(); ++i) {
      const double ratio = lag(i) / p(1);
      const double power = std::pow(ratio, p(2)); // (j/tau)^xi
      const double decay = std::exp(-power);
      f(i) = p(0) * decay;
      jacobian(i, 0) = decay;
      jacobian(i, 1) = p(0) * decay * power * p(2) / p(1);
      jacobian(i, 2) = -p(0) * decay * power * std::log(ratio);
    }
  };
  Eigen::VectorXd initial(3);
  initial << amplitude0, scale0, exponent0;
  const LeastSquaresFit fit = levenbergMarquardt(model, data, initial, what);
  result.amplitude = fit.parameters(0);
  result.amplitude_error = fit.errors(0);
  result.scale = fit.parameters(1);
  result.scale_error = fit.errors(1);
  result.exponent = fit.parameters(2);
  result.exponent_error = fit.errors(2);
  result.residual_sum_of_squares = fit.residual_sum_of_squares;
  return result;
}

} // namespace gavel::analysis
