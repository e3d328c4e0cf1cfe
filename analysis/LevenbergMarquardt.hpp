#pragma once
/// \file LevenbergMarquardt.hpp
/// Unweighted nonlinear least squares by the Levenberg-Marquardt method (Marquardt 1963, with the
/// diag(J^T J) damping), minimising RSS = sum_i (f(x_i; p) - y_i)^2. Parameter errors come from the
/// Jacobian at the minimum: cov = s^2 (J^T J)^-1 with s^2 = RSS/(m - p), the convention of
/// scipy.optimize.curve_fit with absolute_sigma=False.
#include <Eigen/Dense>

#include <cstddef>
#include <functional>
#include <string>

namespace gavel::analysis {

struct LeastSquaresFit {
  Eigen::VectorXd parameters;
  Eigen::VectorXd errors;     ///< sqrt(diag(cov))
  Eigen::MatrixXd covariance; ///< s^2 (J^T J)^-1
  double residual_sum_of_squares = 0.0;
  std::size_t points = 0;
  std::size_t iterations = 0;
};

/// Fills model values f(x_i; p) (size m) and the Jacobian df_i/dp_j (m x p) for parameters p.
using LeastSquaresModel = std::function<void(const Eigen::VectorXd& parameters,
                                             Eigen::VectorXd& model, Eigen::MatrixXd& jacobian)>;

/// Throws gavel::Error naming `what` when m <= p, the start is not finite, the iteration does not
/// converge in max_iterations, or J^T J is singular at the minimum.
LeastSquaresFit levenbergMarquardt(const LeastSquaresModel& model, const Eigen::VectorXd& data,
                                   Eigen::VectorXd initial, const std::string& what,
                                   std::size_t max_iterations = 500);

} // namespace gavel::analysis
