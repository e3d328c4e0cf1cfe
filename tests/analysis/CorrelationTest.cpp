// Autocorrelation and stretched-exponential fits (section 6), Pearson correlation (section 7),
// windowed macro quantities (section 7), the SMFT stress-strain fit (section 8) and the
// Levenberg-Marquardt core they share.
#include "analysis/Autocorrelation.hpp"
#include "analysis/LevenbergMarquardt.hpp"
#include "analysis/PearsonCorrelation.hpp"
#include "analysis/Sampling.hpp"
#include "analysis/SmftFit.hpp"
#include "analysis/StretchedExponentialFit.hpp"
#include "analysis/WindowedMacro.hpp"
#include "analysis/detail/SpecialFunctions.hpp"
#include "core/Error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace gavel::analysis;

TEST_CASE("autocorrelation: the three estimators by hand", "[correlation]") {
  const std::vector<double> s = {1.0, 3.0, 2.0, 5.0, 4.0};
  // mean 3, deviations -2 0 -1 2 1, sum of squares 10.
  const std::vector<double> standard = autocorrelation(s, 2);
  CHECK(standard[0] == Approx(1.0));
  CHECK(standard[1] == Approx((0.0 + 0.0 - 2.0 + 2.0) / 10.0)); // lag 1 products
  CHECK(standard[2] == Approx((2.0 + 0.0 - 1.0) / 10.0));       // lag 2 products
  const std::vector<double> unbiased = autocorrelation(s, 2, AutocorrelationEstimator::Unbiased);
  CHECK(unbiased[2] == Approx(standard[2] * 5.0 / 3.0));
  const std::vector<double> pearson = autocorrelation(s, 1, AutocorrelationEstimator::Pearson);
  // corr((1,3,2,5), (3,2,5,4)) written out.
  const double ma = 11.0 / 4, mb = 14.0 / 4;
  const double a[] = {1, 3, 2, 5}, b[] = {3, 2, 5, 4};
  double sab = 0, saa = 0, sbb = 0;
  for (int i = 0; i < 4; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  CHECK(pearson[1] == Approx(sab / std::sqrt(saa * sbb)));
  CHECK_THROWS_WITH(autocorrelation({2.0, 2.0, 2.0, 2.0}, 1), Catch::Contains("constant"));
  CHECK_THROWS_WITH(autocorrelation(s, 4), Catch::Contains("at least 6 values"));
  CHECK_THROWS_WITH(autocorrelation({1.0, NAN, 2.0, 3.0}, 1), Catch::Contains("non-finite"));
  CHECK_THROWS_WITH(parseAutocorrelationEstimator("biased"), Catch::Contains("'biased'"));
}

TEST_CASE("autocorrelation: an AR(1) series has C(j) = phi^j", "[correlation]") {
  std::mt19937_64 generator(8);
  const double phi = 0.8;
  std::vector<double> s(200000);
  double value = 0.0;
  for (double& v : s) v = value = phi * value + sampleNormal(generator);
  const std::vector<double> c = autocorrelation(s, 10);
  // Bartlett: sd of the estimate at these lags is about 0.0045; allow five of them.
  for (int j = 1; j <= 10; ++j) CHECK(c[j] == Approx(std::pow(phi, j)).margin(0.025));
}

TEST_CASE("stretched exponential: recovers A and xi (literal) and tau (scaled)", "[correlation]") {
  // Exact curves: the fit returns the generating parameters.
  std::vector<double> literal(31), scaled(31);
  for (int j = 0; j <= 30; ++j) {
    literal[j] = 0.9 * std::exp(-std::pow(j, 0.598));
    scaled[j] = 0.95 * std::exp(-std::pow(j / 12.0, 0.317));
  }
  const StretchedExponentialFit exact =
      fitStretchedExponential(literal, 1, 30, StretchedExponentialForm::Literal);
  CHECK(exact.amplitude == Approx(0.9).epsilon(1e-8));
  CHECK(exact.exponent == Approx(0.598).epsilon(1e-8));
  CHECK(exact.points == 30);
  const StretchedExponentialFit exact_scaled =
      fitStretchedExponential(scaled, 1, 30, StretchedExponentialForm::Scaled);
  CHECK(exact_scaled.amplitude == Approx(0.95).epsilon(1e-6));
  CHECK(exact_scaled.scale == Approx(12.0).epsilon(1e-6));
  CHECK(exact_scaled.exponent == Approx(0.317).epsilon(1e-6));
  CHECK(exact_scaled.evaluate(7.0) == Approx(scaled[7]).epsilon(1e-8));
  // With noise of 0.003, parameters within 4 of their Jacobian errors.
  std::mt19937_64 generator(77);
  for (int replicate = 0; replicate < 20; ++replicate) {
    std::vector<double> noisy = literal, noisy_scaled = scaled;
    for (int j = 1; j <= 30; ++j) {
      noisy[j] += 0.003 * sampleNormal(generator);
      noisy_scaled[j] += 0.003 * sampleNormal(generator);
    }
    const StretchedExponentialFit fit =
        fitStretchedExponential(noisy, 1, 30, StretchedExponentialForm::Literal);
    CHECK(std::fabs(fit.exponent - 0.598) < 4.0 * fit.exponent_error);
    CHECK(std::fabs(fit.amplitude - 0.9) < 4.0 * fit.amplitude_error);
    const StretchedExponentialFit fit_scaled =
        fitStretchedExponential(noisy_scaled, 1, 30, StretchedExponentialForm::Scaled);
    CHECK(std::fabs(fit_scaled.exponent - 0.317) < 4.0 * fit_scaled.exponent_error);
    CHECK(std::fabs(fit_scaled.scale - 12.0) < 4.0 * fit_scaled.scale_error);
  }
  CHECK_THROWS_WITH(fitStretchedExponential(literal, 1, 40, StretchedExponentialForm::Literal),
                    Catch::Contains("j_max < 31"));
}

TEST_CASE("Pearson: r against the direct formula, t p-values, Fisher interval", "[correlation]") {
  std::mt19937_64 generator(4);
  std::vector<double> x(50), y(50);
  for (std::size_t i = 0; i < 50; ++i) {
    x[i] = sampleNormal(generator);
    y[i] = 0.4 * x[i] + sampleNormal(generator);
  }
  // Independent formula: r = (n sum xy - sum x sum y)/sqrt((n sum x^2 - (sum x)^2)(...)).
  long double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < 50; ++i) {
    sx += x[i];
    sy += y[i];
    sxx += (long double)x[i] * x[i];
    syy += (long double)y[i] * y[i];
    sxy += (long double)x[i] * y[i];
  }
  const double direct = static_cast<double>((50 * sxy - sx * sy) /
                                            std::sqrt((50 * sxx - sx * sx) * (50 * syy - sy * sy)));
  const PearsonCorrelation pearson = pearsonCorrelation(x, y);
  CHECK(pearson.r == Approx(direct).epsilon(1e-12));
  CHECK(pearson.t_statistic == Approx(direct * std::sqrt(48.0 / (1.0 - direct * direct))));
  const double z = std::atanh(direct), half = 1.959963984540054 / std::sqrt(47.0);
  CHECK(pearson.lower == Approx(std::tanh(z - half)).epsilon(1e-9));
  CHECK(pearson.upper == Approx(std::tanh(z + half)).epsilon(1e-9));
  // Student t tables: t_{0.975, 10} = 2.228139, t_{0.995, 30} = 2.749996 (two-sided 5 %, 1 %).
  CHECK(gavel::analysis::detail::studentTwoSidedPValue(2.228139, 10) == Approx(0.05).epsilon(1e-5));
  CHECK(gavel::analysis::detail::studentTwoSidedPValue(2.749996, 30) == Approx(0.01).epsilon(1e-5));
  // dof = 1 is the Cauchy distribution: p = 1 - 2 atan(t)/pi.
  CHECK(gavel::analysis::detail::studentTwoSidedPValue(3.0, 1) ==
        Approx(1.0 - 2.0 * std::atan(3.0) / M_PI).epsilon(1e-12));
  CHECK(gavel::analysis::detail::normalQuantile(0.975) == Approx(1.959963984540054).epsilon(1e-14));
  CHECK(gavel::analysis::detail::normalQuantile(1e-10) ==
        Approx(-6.361340902404056).epsilon(1e-12));
  // Perfect correlation and bad input.
  const PearsonCorrelation perfect = pearsonCorrelation({1, 2, 3, 4}, {2, 4, 6, 8});
  CHECK(perfect.r == Approx(1.0));
  CHECK(perfect.p_value == 0.0);
  CHECK_THROWS_WITH(pearsonCorrelation({1, 2, 3}, {5, 5, 5}), Catch::Contains("y is constant"));
  CHECK_THROWS_WITH(pearsonCorrelation({1, 2}, {5, 6}), Catch::Contains("at least 3"));
  CHECK_THROWS_WITH(pearsonCorrelation({1, 2, NAN}, {5, 6, 7}), Catch::Contains("not finite"));
}

TEST_CASE("windowed macro: rate, effective modulus, reloading and stress change", "[correlation]") {
  // Events every 0.001 in strain; sigma(t-) = 1e5 + 1e6 eps + 50; sigma(t+) = sigma(t-) - 100.
  std::vector<double> strain, minus, plus;
  for (int k = 0; k < 25; ++k) {
    strain.push_back(0.001 * k);
    minus.push_back(1e5 + 1e6 * 0.001 * k + 50.0);
    plus.push_back(minus.back() - 100.0);
  }
  const WindowedMacro macro = windowedMacro(strain, minus, plus, 0.005, 3);
  REQUIRE(macro.windows.size() == 4); // span 0.024: four full windows of 0.005
  for (const StrainWindow& window : macro.windows) {
    CHECK(window.events == 5);
    CHECK(window.rate == Approx(5 / 0.005));
    // (sigma+_last - sigma-_first)/(eps_last - eps_first) = (1e6 * 0.004 - 100)/0.004
    CHECK(window.effective_modulus == Approx((1e6 * 0.004 - 100.0) / 0.004));
    CHECK(window.mean_stress_change == Approx(-100.0));
  }
  // Reloading sigma_k(t-) - sigma_{k-1}(t+) = 1e6 * 0.001 + 100 (the first event has none).
  CHECK(macro.windows[0].mean_reloading == Approx(1100.0));
  CHECK(macro.windows[2].mean_reloading == Approx(1100.0));
  CHECK_THROWS_WITH(windowedMacro({0.0, -1.0}, {1, 1}, {1, 1}, 0.005),
                    Catch::Contains("must not decrease"));
}

TEST_CASE("SMFT fit: recovers sigma_c = 3.2e5 and eps0 = 0.012 within their errors",
          "[correlation]") {
  std::mt19937_64 generator(31);
  std::vector<double> strain, stress;
  for (int i = 0; i < 2000; ++i) {
    const double eps = 0.1 * i / 2000.0;
    strain.push_back(eps);
    stress.push_back(3.2e5 * (1.0 - std::exp(-eps / 0.012)) + 3e3 * sampleNormal(generator));
  }
  const SmftFit fit = fitSmft(strain, stress);
  CHECK(std::fabs(fit.critical_stress - 3.2e5) < 3.0 * fit.critical_stress_error);
  CHECK(std::fabs(fit.strain_scale - 0.012) < 3.0 * fit.strain_scale_error);
  CHECK(fit.critical_stress_error < 500.0);
  CHECK_FALSE(fit.origin_fitted);
  // With the origin free and the data starting after it.
  std::vector<double> late_strain, late_stress;
  for (std::size_t i = 0; i < strain.size(); ++i) {
    late_strain.push_back(strain[i] + 0.02);
    late_stress.push_back(stress[i]);
  }
  const SmftFit free = fitSmft(late_strain, late_stress, std::nullopt);
  CHECK(free.origin_fitted);
  CHECK(std::fabs(free.strain_origin - 0.02) < 3.0 * free.strain_origin_error);
  CHECK(std::fabs(free.strain_scale - 0.012) < 3.0 * free.strain_scale_error);
  CHECK(free.evaluate(0.05) ==
        Approx(free.critical_stress *
               (1 - std::exp(-(0.05 - free.strain_origin) / free.strain_scale))));
  CHECK_THROWS_WITH(fitSmft({0, 1, 2}, {0, 1, 2}), Catch::Contains("at least 10"));
}

TEST_CASE("Levenberg-Marquardt: a linear model gives the OLS solution and covariance",
          "[correlation]") {
  // f = p0 + p1 x is linear: LM must land on the normal-equation solution in few steps.
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(20, 0.0, 1.0);
  Eigen::VectorXd y(20);
  for (int i = 0; i < 20; ++i) y(i) = 2.0 - 3.0 * x(i) + 0.01 * std::sin(7.0 * i);
  const LeastSquaresModel model = [&x](const Eigen::VectorXd& p, Eigen::VectorXd& f,
                                       Eigen::MatrixXd& jacobian) {
    f = p(0) + p(1) * x.array();
    jacobian.col(0).setOnes();
    jacobian.col(1) = x;
  };
  Eigen::VectorXd initial(2);
  initial << 0.0, 0.0;
  const LeastSquaresFit fit = levenbergMarquardt(model, y, initial, "test");
  Eigen::MatrixXd design(20, 2);
  design.col(0).setOnes();
  design.col(1) = x;
  const Eigen::VectorXd ols = (design.transpose() * design).ldlt().solve(design.transpose() * y);
  CHECK(fit.parameters(0) == Approx(ols(0)).epsilon(1e-10));
  CHECK(fit.parameters(1) == Approx(ols(1)).epsilon(1e-10));
  const double s2 = (design * ols - y).squaredNorm() / 18.0;
  const Eigen::MatrixXd covariance = s2 * (design.transpose() * design).inverse();
  CHECK(fit.errors(1) == Approx(std::sqrt(covariance(1, 1))).epsilon(1e-8));
  CHECK_THROWS_WITH(levenbergMarquardt(model, y.head(2), initial, "tiny"),
                    Catch::Contains("tiny: 2 points cannot fit 2 parameters"));
}
