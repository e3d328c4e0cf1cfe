#pragma once
/// \file WeibullRenewal.hpp
/// Weibull renewal model of rescaled interevent strains x = Delta eps / <Delta eps>
/// (docs/statistics.md section 4, paper Eq. (pseudogapWT)).
///   Paper (literal):  P(x) = (1+theta) x^theta exp(-x^(1+theta)),  CDF 1 - exp(-x^(1+theta));
///                     its mean is Gamma(1 + 1/(1+theta)) (0.886 for theta = 1), not 1.
///   Unit mean:        shape k = 1+theta, scale lambda = 1/Gamma(1 + 1/k),
///                     P(x) = (k/lambda) (x/lambda)^(k-1) exp(-(x/lambda)^k).
/// theta = 0 is the homogeneous Poisson process (Exp(1)) in both forms. The figures follow the
/// paper's literal formula (docs/statistics.md section 4).
#include <string>

namespace gavel::analysis {

enum class WeibullForm { Paper, UnitMean };

std::string toString(WeibullForm form);

class WeibullRenewal {
public:
  WeibullRenewal(double theta, WeibullForm form);
  double theta() const { return _theta; }
  WeibullForm form() const { return _form; }
  double shape() const { return 1.0 + _theta; } ///< k
  double scale() const { return _scale; }       ///< lambda (1 for the paper's form)
  double density(double x) const;
  double cdf(double x) const;
  double mean() const; ///< lambda Gamma(1 + 1/k)

private:
  double _theta;
  WeibullForm _form;
  double _scale;
};

} // namespace gavel::analysis
