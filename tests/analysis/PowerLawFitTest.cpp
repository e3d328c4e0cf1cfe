// Power-law exponents (docs/statistics.md section 1): the truncated MLE, its curvature error and
// its calibration on synthetic truncated power laws, the untruncated estimator, the ML maps.
#include "analysis/PowerLawFit.hpp"
#include "analysis/ExponentMap.hpp"
#include "analysis/Sampling.hpp"
#include "core/Error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace gavel::analysis;

namespace {
/// Fisher information per event of the truncated power law, V(beta) = 1/beta^2 -
/// U^2/(4 sinh^2(beta U/2)), written out independently of the library.
double informationPerEvent(double alpha, double a, double b) {
  const double beta = alpha - 1.0, range = std::log(b / a);
  if (std::fabs(beta) < 1e-9) return range * range / 12.0;
  return 1.0 / (beta * beta) - range * range / (4.0 * std::pow(std::sinh(beta * range / 2.0), 2));
}
} // namespace

TEST_CASE("power law: the example of docs/statistics.md section 1a, alpha = 1.5 on 1 to 1000, "
          "n = 2000",
          "[powerlaw]") {
  std::mt19937_64 generator(20240611);
  const std::vector<double> x = sampleTruncatedPowerLaw(1.5, 1.0, 1000.0, 2000, generator);
  const PowerLawFit fit = fitTruncatedPowerLaw(x, 1.0, 1000.0);
  CHECK(fit.events == 2000);
  // docs/statistics.md section 1a quotes 1.5060 +- 0.0145 for one sample; the error depends on the
  // data only through alpha_hat, so it must be 1/sqrt(n V(alpha_hat)).
  CHECK(
      fit.error ==
      Approx(1.0 / std::sqrt(2000.0 * informationPerEvent(fit.exponent, 1, 1000))).epsilon(1e-10));
  CHECK(fit.error == Approx(0.0145).margin(0.0006));
  CHECK(std::fabs(fit.exponent - 1.5) < 3.0 * fit.error);
}

TEST_CASE("power law: the MLE solves the score equation and lnL(alpha +- sigma) = max - 1/2",
          "[powerlaw]") {
  std::mt19937_64 generator(7);
  for (double alpha : {0.8, 1.0, 1.33, 2.0}) {
    const std::vector<double> x =
        sampleTruncatedPowerLaw(alpha, 1e-13, std::pow(10.0, -11.5), 600, generator);
    const PowerLawFit fit = fitTruncatedPowerLaw(x, 1e-13, std::pow(10.0, -11.5));
    double sum_log = 0.0;
    for (double v : x) sum_log += std::log(v);
    const auto log_l = [&](double a) {
      return truncatedPowerLawLogLikelihood(a, x.size(), sum_log, 1e-13, std::pow(10.0, -11.5));
    };
    const double h = 1e-5;
    CHECK(std::fabs(log_l(fit.exponent + h) - log_l(fit.exponent - h)) / (2 * h) < 1e-4);
    CHECK(log_l(fit.exponent) == Approx(fit.log_likelihood).epsilon(1e-12));
    // The likelihood is Gaussian to a good approximation: the +-1 sigma drop is close to 1/2.
    CHECK(log_l(fit.exponent) - log_l(fit.exponent + fit.error) == Approx(0.5).margin(0.05));
    CHECK(log_l(fit.exponent) - log_l(fit.exponent - fit.error) == Approx(0.5).margin(0.05));
    // A likelihood normalised on [a, b] integrates to 1 at any alpha (checked by quadrature).
    double integral = 0.0;
    const int steps = 20000;
    const double a = 1e-13, b = std::pow(10.0, -11.5);
    for (int i = 0; i < steps; ++i) {
      const double u0 = std::log(a) + std::log(b / a) * i / steps;
      const double u1 = std::log(a) + std::log(b / a) * (i + 1) / steps;
      const double xm = std::exp(0.5 * (u0 + u1));
      integral += truncatedPowerLawDensity(xm, fit.exponent, a, b) * (std::exp(u1) - std::exp(u0));
    }
    CHECK(integral == Approx(1.0).epsilon(1e-6));
  }
}

TEST_CASE("power law: the curvature error is calibrated over 400 replicates", "[powerlaw]") {
  // docs/statistics.md section 1a: pulls z = (alpha_hat - alpha)/sigma; the issue asks for a
  // standard deviation of z within [0.9, 1.1] for alpha in {0.8, 1, 1.33, 1.5, 2} over 1 to 3
  // decades.
  const int replicates = 400;
  const std::size_t events = 400;
  std::printf("power-law pull calibration (%d replicates, %zu events each):\n", replicates, events);
  std::printf("  alpha decades  mean(z)  sd(z)  1-sigma coverage\n");
  for (double alpha : {0.8, 1.0, 1.33, 1.5, 2.0}) {
    for (double decades : {1.0, 1.5, 2.0, 3.0}) {
      std::mt19937_64 generator(1000 * static_cast<unsigned>(alpha * 100) +
                                static_cast<unsigned>(decades * 10));
      const double a = 1.0, b = std::pow(10.0, decades);
      double sum = 0.0, sum_squares = 0.0;
      int covered = 0;
      for (int r = 0; r < replicates; ++r) {
        const std::vector<double> x = sampleTruncatedPowerLaw(alpha, a, b, events, generator);
        const PowerLawFit fit = fitTruncatedPowerLaw(x, a, b);
        const double z = (fit.exponent - alpha) / fit.error;
        sum += z;
        sum_squares += z * z;
        covered += std::fabs(z) <= 1.0 ? 1 : 0;
      }
      const double mean = sum / replicates;
      const double sd = std::sqrt(sum_squares / replicates - mean * mean);
      const double coverage = static_cast<double>(covered) / replicates;
      std::printf("  %5.2f %7.1f  %+7.3f  %5.3f  %5.3f\n", alpha, decades, mean, sd, coverage);
      INFO("alpha = " << alpha << ", decades = " << decades);
      CHECK(sd > 0.9);
      CHECK(sd < 1.1);
      CHECK(std::fabs(mean) < 0.15);
      CHECK(coverage > 0.62);
      CHECK(coverage < 0.75);
    }
  }
}

TEST_CASE("power law: the untruncated estimator and its bias on a narrow window", "[powerlaw]") {
  std::mt19937_64 generator(99);
  // Pure (untruncated) power law alpha = 2.5 above 1: Clauset's estimator is consistent.
  std::vector<double> x(20000);
  for (double& v : x) v = std::pow(uniformOpen(generator), -1.0 / 1.5);
  const PowerLawFit fit = fitUntruncatedPowerLaw(x, 1.0);
  double s = 0.0;
  for (double v : x) s += std::log(v);
  CHECK(fit.exponent == Approx(1.0 + 20000.0 / s).epsilon(1e-12));
  CHECK(fit.error == Approx((fit.exponent - 1.0) / std::sqrt(20000.0)).epsilon(1e-12));
  CHECK(std::fabs(fit.exponent - 2.5) < 3.0 * fit.error);
  const PowerLawFit unbiased = fitUntruncatedPowerLaw(x, 1.0, true);
  CHECK(unbiased.exponent == Approx(1.0 + 19999.0 / s).epsilon(1e-12));
  // docs/statistics.md section 1a: on a 1.5-decade window the untruncated estimator returns ~1.71
  // for 1.33, while the truncated one recovers 1.33.
  const std::vector<double> narrow =
      sampleTruncatedPowerLaw(1.33, 1.0, std::pow(10.0, 1.5), 20000, generator);
  CHECK(fitUntruncatedPowerLaw(narrow, 1.0).exponent == Approx(1.71).margin(0.02));
  const PowerLawFit truncated = fitTruncatedPowerLaw(narrow, 1.0, std::pow(10.0, 1.5));
  CHECK(std::fabs(truncated.exponent - 1.33) < 3.0 * truncated.error);
}

TEST_CASE("power law: the sampler follows the truncated CDF", "[powerlaw]") {
  std::mt19937_64 generator(3);
  for (double alpha : {0.8, 1.0, 1.7}) {
    const std::vector<double> x = sampleTruncatedPowerLaw(alpha, 2.0, 200.0, 5000, generator);
    // The CDF values of a correct sample are uniform: compare the ECDF at five points.
    for (double q : {0.1, 0.3, 0.5, 0.7, 0.9}) {
      const double xq = truncatedPowerLawQuantile(q, alpha, 2.0, 200.0);
      CHECK(truncatedPowerLawCdf(xq, alpha, 2.0, 200.0) == Approx(q).epsilon(1e-12));
      double below = 0;
      for (double v : x) below += v <= xq ? 1 : 0;
      CHECK(below / 5000.0 == Approx(q).margin(4.0 * std::sqrt(q * (1 - q) / 5000.0)));
    }
    for (double v : x) {
      REQUIRE(v >= 2.0);
      REQUIRE(v <= 200.0);
    }
  }
}

TEST_CASE("power law: degenerate windows give clear errors", "[powerlaw]") {
  const std::vector<double> four = {1.5, 2.0, 3.0, 4.0, 100.0};
  CHECK_THROWS_WITH(fitTruncatedPowerLaw(four, 1.0, 10.0),
                    Catch::Contains("holds 4 events; at least 10 are needed"));
  CHECK_THROWS_WITH(fitTruncatedPowerLaw(four, 10.0, 1.0), Catch::Contains("0 < x_min < x_max"));
  const std::vector<double> edge(20, 1.0);
  CHECK_THROWS_WITH(fitTruncatedPowerLaw(edge, 1.0, 10.0), Catch::Contains("one edge"));
  const std::vector<double> with_nan = {NAN, INFINITY, 2.0};
  CHECK_THROWS_WITH(fitTruncatedPowerLaw(with_nan, 1.0, 10.0, 2),
                    Catch::Contains("holds 1 events"));
  CHECK_THROWS_WITH(fitUntruncatedPowerLaw(edge, 1.0), Catch::Contains("all events equal"));
}

TEST_CASE("exponent map: every cell is the truncated MLE of its window", "[powerlaw]") {
  std::mt19937_64 generator(5);
  const std::vector<double> x = sampleTruncatedPowerLaw(1.4, 1.0, 1e4, 5000, generator);
  const ExponentMap map = exponentMap(x, 9);
  REQUIRE(map.x_min.size() == 9);
  for (std::size_t i = 0; i < 9; ++i) {
    for (std::size_t j = 0; j < 9; ++j) {
      if (j <= i) {
        CHECK(std::isnan(map.exponent(i, j)));
        continue;
      }
      std::size_t n = 0;
      for (double v : x) n += (v >= map.x_min[i] && v <= map.x_max[j]) ? 1 : 0;
      CHECK(map.events(i, j) == static_cast<double>(n));
      if (n < 10) {
        CHECK(std::isnan(map.exponent(i, j)));
        continue;
      }
      const PowerLawFit direct = fitTruncatedPowerLaw(x, map.x_min[i], map.x_max[j]);
      CHECK(map.exponent(i, j) == Approx(direct.exponent).epsilon(1e-9));
      CHECK(map.error(i, j) == Approx(direct.error).epsilon(1e-9));
      // A pure power law: a plateau at the true exponent everywhere with enough events.
      if (n >= 200) CHECK(std::fabs(map.exponent(i, j) - 1.4) < 4.0 * map.error(i, j));
    }
  }
  const PowerLawFit untruncated = fitUntruncatedPowerLaw(x, map.x_min[2]);
  CHECK(map.untruncated_exponent[2] == Approx(untruncated.exponent).epsilon(1e-9));
}
