#include "analysis/LevenbergMarquardt.hpp"

#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

LeastSquaresFit levenbergMarquardt(const LeastSquaresModel& model, const Eigen::VectorXd& data,
                                   Eigen::VectorXd initial, const std::string& what,
                                   std::size_t max_iterations) {
  const Eigen::Index m = data.size();
  const Eigen::Index p = initial.size();
  if (m <= p) {
    throw Error(what + ": " + std::to_string(m) + " points cannot fit " + std::to_string(p) +
                " parameters");
  }
  Eigen::VectorXd values(m);
  Eigen::MatrixXd jacobian(m, p);
  model(initial, values, jacobian);
  Eigen::VectorXd residual = values - data;
  double rss = residual.squaredNorm();
  if (!std::isfinite(rss) || !jacobian.allFinite()) {
    throw Error(what + ": the model is not finite at the starting point");
  }
  double lambda = 1e-3;
  Eigen::VectorXd parameters = std::move(initial);
  std::size_t iteration = 0;
  bool converged = false;
  Eigen::VectorXd trial_values(m);
  Eigen::MatrixXd trial_jacobian(m, p);
  for (; iteration < max_iterations && !converged; ++iteration) {
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * residual;
    bool accepted = false;
    // Raise the damping until a step lowers the RSS (or the step becomes negligible).
    for (int attempt = 0; attempt < 60 && !accepted; ++attempt) {
      Eigen::MatrixXd damped = normal;
      for (Eigen::Index j = 0; j < p; ++j) {
        damped(j, j) += lambda * std::max(normal(j, j), 1e-300);
      }
      const Eigen::VectorXd step = damped.ldlt().solve(-gradient);
      if (!step.allFinite()) {
        lambda *= 10.0;
        continue;
      }
      const Eigen::VectorXd trial = parameters + step;
      model(trial, trial_values, trial_jacobian);
      const Eigen::VectorXd trial_residual = trial_values - data;
      const double trial_rss = trial_residual.squaredNorm();
      const double step_size =
          step.cwiseAbs().cwiseQuotient(parameters.cwiseAbs().cwiseMax(1e-300)).maxCoeff();
      if (std::isfinite(trial_rss) && trial_rss <= rss && trial_jacobian.allFinite()) {
        const double improvement = rss - trial_rss;
        parameters = trial;
        residual = trial_residual;
        jacobian = trial_jacobian;
        // Converged when the RSS stalls with a small step, or the step itself vanishes.
        converged = (improvement <= 1e-12 * rss && step_size < 1e-7) || step_size < 1e-12 ||
                    trial_rss == 0.0;
        rss = trial_rss;
        lambda = std::max(lambda / 10.0, 1e-15);
        accepted = true;
      } else {
        if (step_size < 1e-14) {
          converged = true; // no smaller step can lower the RSS: we sit at the minimum
          break;
        }
        lambda *= 10.0;
      }
    }
    if (!accepted && !converged) break;
  }
  if (!converged) {
    throw Error(what + ": Levenberg-Marquardt did not converge in " + std::to_string(iteration) +
                " iterations (RSS " + std::to_string(rss) + ")");
  }
  LeastSquaresFit fit;
  fit.parameters = parameters;
  fit.residual_sum_of_squares = rss;
  fit.points = static_cast<std::size_t>(m);
  fit.iterations = iteration;
  // cov = s^2 (J^T J)^-1, computed on the column-equilibrated Jacobian J D (D = 1/|J_j|) so that
  // parameters of very different scales (sigma_c ~ 1e7 N/m against eps0 ~ 1e-2) stay invertible.
  const Eigen::VectorXd column_norm = jacobian.colwise().norm().transpose();
  Eigen::Index flat_parameter = 0;
  if (!(column_norm.minCoeff(&flat_parameter) > 0.0)) {
    throw Error(what + ": the model does not depend on parameter " +
                std::to_string(flat_parameter) + " at the minimum; parameter errors are undefined");
  }
  const Eigen::MatrixXd scaled = jacobian * column_norm.cwiseInverse().asDiagonal();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(scaled.transpose() * scaled);
  if (!lu.isInvertible()) {
    throw Error(what + ": the Jacobian is rank deficient at the minimum; parameter errors are "
                       "undefined");
  }
  const double residual_variance = rss / static_cast<double>(m - p);
  fit.covariance = residual_variance * column_norm.cwiseInverse().asDiagonal() * lu.inverse() *
                   column_norm.cwiseInverse().asDiagonal();
  fit.errors = fit.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  return fit;
}

} // namespace gavel::analysis
