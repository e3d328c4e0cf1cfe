// Log-binned densities, finite-size scaling, conditional averages and their least-squares
// exponent, and the scaling relation (docs/statistics.md sections 2 and 3).
#include "analysis/BinnedDensity.hpp"
#include "analysis/ConditionalAverage.hpp"
#include "analysis/FiniteSizeScaling.hpp"
#include "analysis/LeastSquaresExponent.hpp"
#include "analysis/PowerLawFit.hpp"
#include "analysis/Sampling.hpp"
#include "analysis/ScalingRelation.hpp"
#include "core/Error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace gavel::analysis;

TEST_CASE("log bins: edges on the anchor's grid, half-open bins, closed last bin", "[binning]") {
  const LogBins bins = LogBins::covering(0.2, 95.0, 2.0); // edges 10^(k/2)
  CHECK(bins.lowerEdge(0) == Approx(std::pow(10.0, -1.0)));
  CHECK(bins.upperEdge(bins.size() - 1) == Approx(100.0));
  CHECK(bins.size() == 6); // [0.1, 0.316), ..., [31.6, 100)
  CHECK(bins.centre(0) == Approx(std::sqrt(bins.lowerEdge(0) * bins.upperEdge(0))));
  CHECK(bins.find(1.0) == 2); // exactly on an edge: the bin that starts there
  CHECK(bins.find(0.05) == bins.size());
  CHECK(bins.find(-1.0) == bins.size());
  CHECK(bins.find(NAN) == bins.size());
  CHECK(bins.find(100.0) == bins.size() - 1);                // the last bin is closed
  const LogBins window(std::pow(10.0, -13.05), 10.0, 0, 10); // tiles [-13.05, -12.05]
  CHECK(window.upperEdge(9) == Approx(std::pow(10.0, -12.05)).epsilon(1e-12));
}

TEST_CASE("log-binned density: counts, normalisations and Poisson errors", "[binning]") {
  const std::vector<double> x = {1.0, 1.5, 2.0, 3.0, 9.0, 10.0, 50.0, NAN, -1.0};
  const LogBins bins(1.0, 1.0, 0, 2); // [1, 10), [10, 100]
  const BinnedDensity total = logBinnedDensity(x, bins, DensityNormalisation::Total);
  CHECK(total.count == std::vector<std::size_t>{5, 2});
  CHECK(total.normalisation_count == 8); // finite values, including the negative one
  CHECK(total.density[0] == Approx(5.0 / (8.0 * 9.0)));
  CHECK(total.error[1] == Approx(std::sqrt(2.0) / (8.0 * 90.0)));
  const BinnedDensity in_range = logBinnedDensity(x, bins, DensityNormalisation::InRange);
  CHECK(in_range.normalisation_count == 7);
  double integral = 0.0;
  for (std::size_t k = 0; k < 2; ++k) {
    integral += in_range.density[k] * (in_range.upper_edge[k] - in_range.lower_edge[k]);
  }
  CHECK(integral == Approx(1.0));
}

TEST_CASE("log-binned density: matches the exact density of a power law", "[binning]") {
  std::mt19937_64 generator(11);
  const double alpha = 1.5, a = 1.0, b = 1e3;
  const std::vector<double> x = sampleTruncatedPowerLaw(alpha, a, b, 200000, generator);
  const BinnedDensity density = logBinnedDensity(x, LogBins(1.0, 5.0, 0, 15));
  for (std::size_t k = 0; k < density.centre.size(); ++k) {
    // Expected: the CDF mass of the bin over its width.
    const double mass = truncatedPowerLawCdf(density.upper_edge[k], alpha, a, b) -
                        truncatedPowerLawCdf(density.lower_edge[k], alpha, a, b);
    const double expected = mass / (density.upper_edge[k] - density.lower_edge[k]);
    CHECK(density.density[k] == Approx(expected).margin(4.0 * density.error[k]));
  }
}

TEST_CASE("finite-size scaling: x / (N^gamma_N sigma_x^gamma_sigma)", "[binning]") {
  const FiniteSizeScaling energy = FiniteSizeScaling::energyDropPaper();
  CHECK(energy.gamma_N == 0.5);
  CHECK(energy.gamma_sigma == 1.85);
  CHECK(energy.scale(6374, 1e5) == Approx(std::sqrt(6374.0) * std::pow(1e5, 1.85)));
  const std::vector<double> rescaled =
      FiniteSizeScaling::kineticPeakPaper().rescale({1e-3, 2e-3}, 6374, 1e6);
  CHECK(rescaled[1] == Approx(2e-3 / std::pow(1e6, 1.5)));
  CHECK_THROWS_WITH(energy.scale(0, 1e5), Catch::Contains("positive and finite"));
}

TEST_CASE("conditional average: mean, standard deviation and standard error per bin", "[binning]") {
  const std::vector<double> x = {1.5, 2.5, 3.5, 20.0, 30.0, 500.0, 40.0};
  const std::vector<double> y = {1.0, 2.0, 6.0, 10.0, 14.0, 3.0, NAN};
  const ConditionalAverage average = conditionalAverage(x, y, LogBins(1.0, 1.0, 0, 3));
  CHECK(average.count == std::vector<std::size_t>{3, 2, 1});
  CHECK(average.mean[0] == Approx(3.0));
  // sample standard deviation of {1, 2, 6}: sqrt(((-2)^2 + (-1)^2 + 3^2)/2) = sqrt(7)
  CHECK(average.standard_deviation[0] == Approx(std::sqrt(7.0)));
  CHECK(average.standard_error[0] == Approx(std::sqrt(7.0) / std::sqrt(3.0)));
  CHECK(average.mean[1] == Approx(12.0));
  CHECK(average.standard_deviation[1] == Approx(std::sqrt(8.0)));
  CHECK(std::isnan(average.standard_deviation[2])); // a single event has no spread
  CHECK_THROWS_WITH(conditionalAverage(x, {1.0}, LogBins(1.0, 1.0, 0, 3)),
                    Catch::Contains("x has 7 values but y has 1"));
}

TEST_CASE("least-squares exponent: recovers gamma of <y|x> ~ x^gamma with a calibrated error",
          "[binning]") {
  // y = 3 x^1.7 times log-normal noise of 0.4 decades: ln-normal noise keeps <y|x> ~ x^1.7.
  const double gamma = 1.7;
  int within_one_sigma = 0;
  const int replicates = 100;
  for (int r = 0; r < replicates; ++r) {
    std::mt19937_64 generator(500 + r);
    const std::vector<double> x = sampleTruncatedPowerLaw(1.5, 1e-13, 1e-11, 3000, generator);
    std::vector<double> y(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      y[i] = 3.0 * std::pow(x[i], gamma) * std::pow(10.0, 0.4 * sampleNormal(generator));
    }
    const ConditionalAverage average = conditionalAverage(x, y, LogBins(1e-13, 5.0, 0, 10));
    const LeastSquaresExponent fit = fitConditionalExponent(average, 1e-13, 1e-11);
    CHECK(fit.points == 10);
    within_one_sigma += std::fabs(fit.exponent - gamma) <= fit.error ? 1 : 0;
    CHECK(std::fabs(fit.exponent - gamma) < 5.0 * fit.error);
    const LeastSquaresExponent weighted = fitConditionalExponent(average, 1e-13, 1e-11, true);
    CHECK(std::fabs(weighted.exponent - gamma) < 5.0 * weighted.error);
  }
  // OLS errors from 8 degrees of freedom: about 65 % coverage (Student t_8), not exact.
  CHECK(within_one_sigma > 50);
  CHECK(within_one_sigma < 85);
}

TEST_CASE("least-squares exponent: exact on noiseless data, too few bins is an error",
          "[binning]") {
  ConditionalAverage average;
  for (int k = 0; k < 5; ++k) {
    const double x = std::pow(10.0, k * 0.5);
    average.centre.push_back(x);
    average.count.push_back(4);
    average.mean.push_back(2.0 * std::pow(x, -0.3));
    average.standard_error.push_back(0.1);
  }
  const LeastSquaresExponent fit = fitConditionalExponent(average, 1.0, 100.0);
  CHECK(fit.exponent == Approx(-0.3).epsilon(1e-12));
  CHECK(fit.intercept == Approx(std::log10(2.0)).epsilon(1e-12));
  CHECK(fit.error == Approx(0.0).margin(1e-12));
  CHECK(fit.evaluate(10.0) == Approx(2.0 * std::pow(10.0, -0.3)));
  CHECK_THROWS_WITH(fitConditionalExponent(average, 1.0, 4.0),
                    Catch::Contains("2 usable bins") && Catch::Contains("at least 3"));
}

TEST_CASE("scaling relation: gamma = (1-kappa)/(1-epsilon) and its propagated error", "[binning]") {
  // Table II row D2kSc5: kappa 1.62(10), epsilon 1.32(10) -> 1.94 (docs/statistics.md section 3).
  const Estimate gamma = gammaFromExponents({1.62, 0.10}, {1.32, 0.10});
  CHECK(gamma.value == Approx(0.62 / 0.32));
  CHECK(gamma.value == Approx(1.94).margin(0.005));
  // First-order propagation written out: sqrt((0.1/0.32)^2 + (0.62 * 0.1/0.32^2)^2).
  CHECK(gamma.error == Approx(std::hypot(0.1 / 0.32, 0.62 * 0.1 / (0.32 * 0.32))));
  // D5kFc7: kappa 1.08(3), epsilon 1.02(8) gives 4.0 +- 16 (ill-conditioned near 1).
  const Estimate soft = gammaFromExponents({1.08, 0.03}, {1.02, 0.08});
  CHECK(soft.value == Approx(4.0));
  CHECK(soft.error == Approx(16.0).margin(0.2));
  // The inverses return the inputs.
  CHECK(kappaFromScaling(gamma, {1.32, 0.10}).value == Approx(1.62));
  CHECK(epsilonFromScaling({1.62, 0.10}, gamma).value == Approx(1.32));
  // Their errors against a numerical derivative.
  const double h = 1e-6;
  const double d_gamma =
      (1.0 - (1.0 - 1.62) / (1.9 + h) - (1.0 - (1.0 - 1.62) / (1.9 - h))) / (2 * h);
  CHECK(epsilonFromScaling({1.62, 0.0}, {1.9, 0.05}).error == Approx(std::fabs(d_gamma) * 0.05));
  const ScalingRelationCheck check = checkScalingRelation({1.62, 0.1}, {1.32, 0.1}, {1.95, 0.05});
  CHECK(check.difference == Approx(1.95 - 0.62 / 0.32));
  CHECK(check.z == Approx(check.difference / std::hypot(0.05, gamma.error)));
  CHECK_THROWS_WITH(gammaFromExponents({1.5, 0.1}, {1.0, 0.1}), Catch::Contains("epsilon = 1"));
}

TEST_CASE("linear-binned density: bins of width w from zero", "[binning]") {
  const BinnedDensity density = linearBinnedDensity({0.0, 0.1, 0.3, 0.55, 0.6, NAN, -0.2}, 0.25);
  CHECK(density.count == std::vector<std::size_t>{2, 1, 2});
  CHECK(density.normalisation_count == 6);
  CHECK(density.centre[1] == Approx(0.375));
  CHECK(density.density[2] == Approx(2.0 / (6.0 * 0.25)));
  CHECK_THROWS_WITH(linearBinnedDensity({1.0}, 0.0), Catch::Contains("positive"));
}
