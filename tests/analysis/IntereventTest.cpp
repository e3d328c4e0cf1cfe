// Interevent strains, the Weibull renewal curves and the first-quartile fraction
// (docs/statistics.md section 4).
#include "analysis/Interevent.hpp"
#include "analysis/Sampling.hpp"
#include "analysis/WeibullRenewal.hpp"
#include "core/Error.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace gavel::analysis;

TEST_CASE("Weibull renewal: the paper's form and the unit-mean form", "[interevent]") {
  // Paper form: mean Gamma(1 + 1/(1+theta)): 0.886 for theta = 1, 0.903 for theta = 0.5.
  CHECK(WeibullRenewal(1.0, WeibullForm::Paper).mean() == Approx(std::sqrt(M_PI) / 2.0));
  CHECK(WeibullRenewal(0.5, WeibullForm::Paper).mean() == Approx(0.903).margin(5e-4));
  for (double theta : {0.0, 0.5, 1.0}) {
    for (WeibullForm form : {WeibullForm::Paper, WeibullForm::UnitMean}) {
      const WeibullRenewal model(theta, form);
      if (form == WeibullForm::UnitMean) CHECK(model.mean() == Approx(1.0));
      // The density integrates to the CDF (midpoint rule) and the CDF to 1.
      double integral = 0.0;
      const double step = 1e-4;
      for (double x = 0.5 * step; x < 2.0; x += step) integral += model.density(x) * step;
      CHECK(integral == Approx(model.cdf(2.0)).epsilon(1e-6));
      CHECK(model.cdf(60.0) == Approx(1.0));
    }
  }
  // theta = 0 is Exp(1) in both forms.
  CHECK(WeibullRenewal(0.0, WeibullForm::Paper).density(0.7) == Approx(std::exp(-0.7)));
  CHECK(WeibullRenewal(0.0, WeibullForm::UnitMean).density(0.7) == Approx(std::exp(-0.7)));
  // The literal formula of Eq. (pseudogapWT) with <Delta eps> = 1.
  CHECK(WeibullRenewal(1.0, WeibullForm::Paper).density(0.8) ==
        Approx(2.0 * 0.8 * std::exp(-0.64)));
  CHECK_THROWS_WITH(WeibullRenewal(-2.0, WeibullForm::Paper), Catch::Contains("> -1"));
}

TEST_CASE("interevent: thresholds keep the asked fractions, intervals rescaled by their mean",
          "[interevent]") {
  const std::vector<double> strain = {0.0, 0.1, 0.3, 0.6, 1.0, 1.5};
  const std::vector<double> energy = {5.0, 1.0, 4.0, 2.0, 6.0, 3.0};
  const std::vector<double> thresholds = thresholdsForFractions(energy, {1.0, 0.5, 0.1});
  CHECK(thresholds == std::vector<double>{1.0, 4.0, 6.0}); // keep 6, 3 and 1 events
  const IntereventSet half = intereventSet(strain, energy, 4.0, 2);
  CHECK(half.events_kept == 3);
  CHECK(half.fraction_kept == Approx(0.5));
  CHECK(half.onset_strain == std::vector<double>{0.0, 0.3, 1.0});
  CHECK(half.interval[0] == Approx(0.3));
  CHECK(half.interval[1] == Approx(0.7));
  CHECK(half.mean_interval == Approx(0.5));
  CHECK(half.rescaled[0] == Approx(0.6));
  CHECK(half.first_quartile_fraction == 0.0);
  CHECK_THROWS_WITH(intereventSet(strain, energy, 6.0, 2),
                    Catch::Contains("keeps 1 events; at least 2 are needed"));
  CHECK_THROWS_WITH(thresholdsForFractions(energy, {0.0}), Catch::Contains("(0, 1]"));
}

TEST_CASE("first-quartile fraction: 1 for Poisson, 0.25 for the unit-mean Weibull theta = 1",
          "[interevent]") {
  CHECK(exponential_first_quartile == Approx(std::log(4.0 / 3.0)));
  std::mt19937_64 generator(17);
  const std::size_t n = 100000;
  const std::vector<double> poisson = sampleWeibullRenewalTimes(0.0, 1e-4, n, generator);
  const std::vector<double> energy(n, 1.0);
  const IntereventSet exponential = intereventSet(poisson, energy, 0.0);
  const double sigma_poisson = std::sqrt(0.25 * 0.75 / n) / 0.25;
  CHECK(exponential.first_quartile_ratio == Approx(1.0).margin(4.0 * sigma_poisson));
  // docs/statistics.md section 4: f = 1 - exp(-(Gamma(1.5) ln(4/3))^2) = 0.0629, i.e. 0.25 after
  // division by 1/4.
  const double expected = 1.0 - std::exp(-std::pow(std::tgamma(1.5) * std::log(4.0 / 3.0), 2.0));
  CHECK(expected == Approx(0.0629).margin(5e-5));
  const std::vector<double> weibull = sampleWeibullRenewalTimes(1.0, 1e-4, n, generator);
  const IntereventSet regular = intereventSet(weibull, energy, 0.0);
  CHECK(regular.first_quartile_fraction ==
        Approx(expected).margin(4.0 * std::sqrt(expected * (1 - expected) / n)));
  CHECK(regular.mean_interval == Approx(1e-4).epsilon(0.01));
}
