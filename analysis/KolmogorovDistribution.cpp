#include "analysis/KolmogorovDistribution.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <limits>

namespace gavel::analysis {

namespace {
constexpr double pi = M_PI;

double logNFactorialOverNPowerN(std::size_t n) {
  const double count = static_cast<double>(n);
  return std::lgamma(count + 1.0) - count * std::log(count);
}
} // namespace

KolmogorovDistribution::KolmogorovDistribution(std::size_t sample_size)
    : _n(sample_size) {
  if (sample_size == 0) {
    throw Error("gavel::analysis::KolmogorovDistribution: the sample size must be positive");
  }
}

double KolmogorovDistribution::durbinMatrixCdf(double d) const {
  // Marsaglia, Tsang & Wang (2003): with n d = k - h, k integer, 0 < h <= 1, m = 2k - 1,
  // P(D_n < d) = n!/n^n (H^n)_{kk} for the m x m matrix H below.
  const double count = static_cast<double>(_n);
  const int k = static_cast<int>(count * d) + 1;
  const int m = 2 * k - 1;
  const double h = k - count * d;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      if (i - j + 1 >= 0) H(i, j) = 1.0;
    }
  }
  for (int i = 0; i < m; ++i) {
    H(i, 0) -= std::pow(h, i + 1);
    H(m - 1, i) -= std::pow(h, m - i);
  }
  if (2.0 * h - 1.0 > 0.0) H(m - 1, 0) += std::pow(2.0 * h - 1.0, m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      if (i - j + 1 > 0) H(i, j) /= std::tgamma(static_cast<double>(i - j + 2));
    }
  }
  // H^n by repeated squaring; powers of two are split off to keep the entries in range.
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(m, m);
  long power_exponent = 0; // power = (true value) * 2^-power_exponent
  long square_exponent = 0;
  constexpr int rescale_bits = 512;
  const double rescale_limit = std::ldexp(1.0, rescale_bits);
  for (std::size_t remaining = _n; remaining > 0; remaining >>= 1) {
    if (remaining & 1U) {
      power = power * H;
      power_exponent += square_exponent;
      const double largest = power.cwiseAbs().maxCoeff();
      if (largest > rescale_limit) {
        power *= std::ldexp(1.0, -rescale_bits);
        power_exponent += rescale_bits;
      }
    }
    if (remaining > 1) {
      H = H * H;
      square_exponent *= 2;
      const double largest = H.cwiseAbs().maxCoeff();
      if (largest > rescale_limit) {
        H *= std::ldexp(1.0, -rescale_bits);
        square_exponent += rescale_bits;
      }
    }
  }
  const double entry = power(k - 1, k - 1);
  if (!(entry > 0.0)) return 0.0;
  const double log_probability = std::log(entry) +
                                 static_cast<double>(power_exponent) * std::log(2.0) +
                                 logNFactorialOverNPowerN(_n);
  return std::min(1.0, std::exp(log_probability));
}

double KolmogorovDistribution::pelzGoodCdf(double d) const {
  // Pelz & Good (1976) as written by Simard & L'Ecuyer (2011), Eqs. (8)-(11):
  // P(D_n <= d) ~ K0(z) + K1(z)/sqrt(n) + K2(z)/n + K3(z)/n^1.5, z = d sqrt(n).
  const double count = static_cast<double>(_n);
  const double z = d * std::sqrt(count);
  const double z2 = z * z, z4 = z2 * z2, z6 = z4 * z2, z8 = z4 * z4;
  const double pi2 = pi * pi, pi4 = pi2 * pi2, pi6 = pi4 * pi2;
  if (-pi2 / (8.0 * z2) < -708.0) return 0.0;
  const int terms = static_cast<int>(std::ceil(16.0 * z / pi)) + 1;
  double k0 = 0.0, k1 = 0.0, k2 = 0.0, k3 = 0.0;
  for (int k = 1; k <= terms; ++k) {
    const double odd = 2.0 * k - 1.0; // m = 2k - 1
    const double m2 = odd * odd, m4 = m2 * m2, m6 = m4 * m2;
    const double weight = std::exp(-m2 * pi2 / (8.0 * z2));
    k0 += weight;
    k1 += weight * (pi2 / 4.0 * m2 - z2);
    k2 += weight * ((6.0 * z6 + 2.0 * z4) + (2.0 * z4 - 5.0 * z2) * pi2 / 4.0 * m2 +
                    pi4 * (1.0 - 2.0 * z2) / 16.0 * m4);
    k3 +=
        weight * ((-30.0 * z6 - 90.0 * z8) + pi2 * (135.0 * z4 - 96.0 * z6) / 4.0 * m2 +
                  pi4 * (212.0 * z4 - 60.0 * z2) / 16.0 * m4 + pi6 * (5.0 - 30.0 * z2) / 64.0 * m6);
  }
  const double root_two_pi = std::sqrt(2.0 * pi);
  k0 *= root_two_pi / z;
  k1 *= root_two_pi / (6.0 * z4);
  k2 *= root_two_pi / (72.0 * z4 * z2 * z);
  k3 *= root_two_pi / (6480.0 * z8 * z2);
  // The second sums over all integers k of K2 and K3.
  double extra2 = 0.0, extra3 = 0.0;
  for (int k = 1; k <= terms; ++k) {
    const double k2f = static_cast<double>(k) * k;
    const double weight = std::exp(-k2f * pi2 / (2.0 * z2));
    extra2 += k2f * weight;
    extra3 += (3.0 * z2 - pi2 * k2f) * k2f * weight;
  }
  k2 -= pi2 * root_two_pi / (36.0 * z2 * z) * extra2;
  k3 += pi2 * root_two_pi / (216.0 * z6) * extra3;
  const double root_n = std::sqrt(count);
  const double cdf = k0 + k1 / root_n + k2 / count + k3 / (count * root_n);
  return std::clamp(cdf, 0.0, 1.0);
}

double KolmogorovDistribution::smirnovSf(double d) const {
  if (d <= 0.0) return 1.0;
  if (d >= 1.0) return 0.0;
  if (_log_factorial.empty()) {
    // ln j! by compensated summation, so that ln C(n, j) keeps ~1e-15 relative accuracy.
    _log_factorial.resize(_n + 1);
    _log_factorial[0] = 0.0;
    double sum = 0.0, compensation = 0.0;
    for (std::size_t j = 1; j <= _n; ++j) {
      const double term = std::log(static_cast<double>(j)) - compensation;
      const double next = sum + term;
      compensation = (next - sum) - term;
      sum = next;
      _log_factorial[j] = sum;
    }
  }
  const double count = static_cast<double>(_n);
  const auto last = static_cast<std::size_t>(std::floor(count * (1.0 - d)));
  // Streaming log-sum-exp of the Birnbaum-Tingey terms.
  double largest = -std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (std::size_t j = 0; j <= last && j <= _n; ++j) {
    const double jf = static_cast<double>(j);
    const double remainder = 1.0 - d - jf / count;
    if (!(remainder > 0.0)) continue;
    const double log_term = _log_factorial[_n] - _log_factorial[j] - _log_factorial[_n - j] +
                            (count - jf) * std::log(remainder) +
                            (jf - 1.0) * std::log(d + jf / count);
    if (log_term > largest) {
      sum = sum * std::exp(largest - log_term) + 1.0;
      largest = log_term;
    } else {
      sum += std::exp(log_term - largest);
    }
  }
  if (sum == 0.0) return 0.0;
  return std::min(1.0, d * sum * std::exp(largest));
}

double KolmogorovDistribution::cdf(double d) const {
  const double count = static_cast<double>(_n);
  if (std::isnan(d)) return d;
  if (d >= 1.0) return 1.0;
  const double t = count * d;
  if (t <= 0.5) return 0.0;
  if (t <= 1.0) { // Ruben-Gambino: n!/n^n (2t - 1)^n
    return std::exp(logNFactorialOverNPowerN(_n) + count * std::log(2.0 * t - 1.0));
  }
  if (t >= count - 1.0) return 1.0 - 2.0 * std::pow(1.0 - d, count);
  if (d >= 0.5) return 1.0 - 2.0 * smirnovSf(d);
  const double w = t * d; // n d^2
  if (_n <= 140) return w <= 4.0 ? durbinMatrixCdf(d) : 1.0 - 2.0 * smirnovSf(d);
  if (w >= 18.0) return 1.0;
  if (_n <= 100000 && count * std::pow(d, 1.5) <= 1.4) return durbinMatrixCdf(d);
  return pelzGoodCdf(d);
}

double KolmogorovDistribution::sf(double d) const {
  const double count = static_cast<double>(_n);
  if (std::isnan(d)) return d;
  if (d >= 1.0) return 0.0;
  const double t = count * d;
  if (t <= 0.5) return 1.0;
  if (t <= 1.0) return 1.0 - cdf(d);
  if (t >= count - 1.0) return 2.0 * std::pow(1.0 - d, count);
  if (d >= 0.5) return 2.0 * smirnovSf(d);
  const double w = t * d;
  if (_n <= 140) return w <= 4.0 ? 1.0 - durbinMatrixCdf(d) : 2.0 * smirnovSf(d);
  if (w >= 370.0) return 0.0;
  if (w >= 2.2) return 2.0 * smirnovSf(d);
  return 1.0 - cdf(d);
}

double KolmogorovDistribution::limitSf(double z) {
  if (z <= 0.0) return 1.0;
  if (z < 0.3) {
    // Small z: 1 - sqrt(2 pi)/z sum exp(-(2k-1)^2 pi^2/(8 z^2)) converges faster.
    double sum = 0.0;
    for (int k = 1; k <= 20; ++k) {
      const double odd = 2.0 * k - 1.0;
      sum += std::exp(-odd * odd * pi * pi / (8.0 * z * z));
    }
    return 1.0 - std::sqrt(2.0 * pi) / z * sum;
  }
  double sum = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * z * z);
    sum += (k % 2 == 1 ? term : -term);
    if (term < 1e-300) break;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

namespace {
void checkSignificance(double significance, const char* where) {
  if (!(significance > 0.0) || !(significance < 1.0)) {
    throw Error(std::string("gavel::analysis::KolmogorovDistribution::") + where +
                ": significance must be in (0, 1), got " + detail::formatNumber(significance));
  }
}
} // namespace

double KolmogorovDistribution::asymptoticCriticalValue(std::size_t sample_size,
                                                       double significance) {
  checkSignificance(significance, "asymptoticCriticalValue");
  // Bisection on the monotone limit law.
  double lower = 0.0, upper = 10.0;
  for (int iteration = 0; iteration < 200 && upper - lower > 1e-15; ++iteration) {
    const double middle = 0.5 * (lower + upper);
    (limitSf(middle) > significance ? lower : upper) = middle;
  }
  return 0.5 * (lower + upper) / std::sqrt(static_cast<double>(sample_size));
}

double KolmogorovDistribution::criticalValue(double significance) const {
  checkSignificance(significance, "criticalValue");
  const double count = static_cast<double>(_n);
  const double log_target = std::log(significance);
  // Bracket [lower, upper] with sf(lower) > significance > sf(upper).
  double lower = 0.5 / count;
  double upper = 1.0;
  double d = std::clamp(asymptoticCriticalValue(_n, significance), lower, upper);
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double probability = sf(d);
    if (probability == significance) return d;
    (probability > significance ? lower : upper) = d;
    // Newton on ln sf with the asymptotic slope d ln sf / dd ~ -4 n d (ln sf ~ ln 2 - 2 n d^2).
    double next = probability > 0.0 ? d + (std::log(probability) - log_target) / (4.0 * count * d)
                                    : 0.5 * (lower + upper);
    if (!(next > lower && next < upper)) next = 0.5 * (lower + upper);
    if (std::fabs(next - d) <= 1e-13 * d || upper - lower <= 1e-15) return next;
    d = next;
  }
  return d;
}

} // namespace gavel::analysis
