// The exact Kolmogorov distribution and the Bi test for Poisson rejection
// (docs/statistics.md section 5).
#include "analysis/BiTest.hpp"
#include "analysis/KolmogorovDistribution.hpp"
#include "analysis/Sampling.hpp"
#include "core/Error.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace gavel::analysis;

TEST_CASE("Kolmogorov distribution: critical values of the table in docs/statistics.md section 5",
          "[bitest]") {
  struct Row {
    std::size_t n;
    double exact95, asymptotic95, exact9995, asymptotic9995;
  };
  // docs/statistics.md section 5 (exact values from scipy.stats.kstwo.isf).
  const Row table[] = {
      {50, 0.1884, 0.1921, 0.2827, 0.2880},   {100, 0.1340, 0.1358, 0.2013, 0.2036},
      {200, 0.0952, 0.0960, 0.1429, 0.1440},  {500, 0.0604, 0.0607, 0.0907, 0.0911},
      {1000, 0.0428, 0.0429, 0.0642, 0.0644}, {2000, 0.0303, 0.0304, 0.0454, 0.0455}};
  for (const Row& row : table) {
    INFO("n = " << row.n);
    const KolmogorovDistribution distribution(row.n);
    const double d95 = distribution.criticalValue(0.05);
    const double d9995 = distribution.criticalValue(0.0005);
    CHECK(d95 == Approx(row.exact95).margin(1e-3));
    CHECK(d9995 == Approx(row.exact9995).margin(1e-3));
    // The table has four decimals: the exact values round to them.
    CHECK(d95 == Approx(row.exact95).margin(0.6e-4));
    CHECK(d9995 == Approx(row.exact9995).margin(0.6e-4));
    CHECK(distribution.sf(d95) == Approx(0.05).epsilon(1e-9));
    CHECK(distribution.sf(d9995) == Approx(0.0005).epsilon(1e-9));
    CHECK(KolmogorovDistribution::asymptoticCriticalValue(row.n, 0.05) ==
          Approx(row.asymptotic95).margin(0.6e-4));
    CHECK(KolmogorovDistribution::asymptoticCriticalValue(row.n, 0.0005) ==
          Approx(row.asymptotic9995).margin(0.6e-4));
  }
  // K_0.95 = 1.3581, K_0.9995 = 2.0364 (docs/statistics.md section 5).
  CHECK(KolmogorovDistribution::asymptoticCriticalValue(1, 0.05) == Approx(1.3581).margin(1e-4));
  CHECK(KolmogorovDistribution::asymptoticCriticalValue(1, 0.0005) == Approx(2.0364).margin(1e-4));
}

TEST_CASE("Kolmogorov distribution: closed forms, continuity between methods, Monte Carlo",
          "[bitest]") {
  // n = 1: P(D_1 <= d) = 2d - 1 on [1/2, 1].
  const KolmogorovDistribution one(1);
  CHECK(one.cdf(0.8) == Approx(0.6));
  CHECK(one.sf(0.8) == Approx(0.4));
  // n = 2 (Ruben-Gambino near the ends): P(D_2 <= d) = 2 (2d - 1)^2 / 2... on [1/4, 1/2]:
  // n!/n^n (2nd - 1)^n = (4d - 1)^2 / 2; and 1 - 2(1-d)^2 for d >= 1/2.
  const KolmogorovDistribution two(2);
  CHECK(two.cdf(0.4) == Approx(0.5 * std::pow(4 * 0.4 - 1, 2)));
  CHECK(two.cdf(0.7) == Approx(1.0 - 2.0 * 0.3 * 0.3));
  // cdf + sf = 1 and monotone, across the method boundaries for several n.
  for (std::size_t n : {5, 40, 140, 141, 500, 3000, 200000}) {
    const KolmogorovDistribution distribution(n);
    double previous = 0.0;
    for (int i = 1; i < 400; ++i) {
      const double d = 2.5 * i / 400.0 / std::sqrt(static_cast<double>(n));
      if (d >= 1.0) break;
      const double cdf = distribution.cdf(d);
      INFO("n = " << n << ", d = " << d);
      CHECK(cdf >= previous - 1e-9);
      CHECK(cdf + distribution.sf(d) == Approx(1.0).margin(1e-9));
      previous = cdf;
    }
  }
  // The Durbin matrix (n d^1.5 <= 1.4) and Pelz-Good agree where they meet (n = 1000).
  const KolmogorovDistribution thousand(1000);
  const double boundary = std::pow(1.4 / 1000.0, 2.0 / 3.0);
  CHECK(thousand.cdf(boundary * (1 - 1e-9)) ==
        Approx(thousand.cdf(boundary * (1 + 1e-9))).margin(2e-6));
  // And the exact one-sided sum meets 1 - cdf at n d^2 = 2.2.
  const double tail = std::sqrt(2.2 / 1000.0);
  CHECK(thousand.sf(tail * (1 + 1e-9)) == Approx(thousand.sf(tail * (1 - 1e-9))).epsilon(1e-4));
  // Monte Carlo oracle for n = 10: D_n of uniform samples.
  std::mt19937_64 generator(123);
  const int trials = 20000;
  std::vector<double> statistic(trials);
  for (double& value : statistic) {
    std::vector<double> u(10);
    for (double& x : u) x = uniformOpen(generator);
    value = uniformKsStatistic(u).statistic;
  }
  const KolmogorovDistribution ten(10);
  for (double d : {0.2, 0.3, 0.41, 0.5}) {
    const double empirical = static_cast<double>(std::count_if(statistic.begin(), statistic.end(),
                                                               [d](double s) { return s <= d; })) /
                             trials;
    const double p = ten.cdf(d);
    CHECK(empirical == Approx(p).margin(4.0 * std::sqrt(p * (1 - p) / trials) + 1e-4));
  }
}

TEST_CASE("uniform KS statistic: D+, D-, signed deviation by hand", "[bitest]") {
  const UniformKsStatistic ks = uniformKsStatistic({0.9, 0.1, 0.5, 0.6});
  // sorted 0.1 0.5 0.6 0.9; D+ = max(1/4-0.1, 2/4-0.5, 3/4-0.6, 1-0.9) = 0.15;
  // D- = max(0.1-0, 0.5-1/4, 0.6-2/4, 0.9-3/4) = 0.25.
  CHECK(ks.d_plus == Approx(0.15));
  CHECK(ks.d_minus == Approx(0.25));
  CHECK(ks.statistic == Approx(0.25));
  CHECK(ks.signed_deviation == Approx(-0.25));
  CHECK(ks.deviation_location == Approx(0.5));
  CHECK_THROWS_WITH(uniformKsStatistic({0.5, 1.5}), Catch::Contains("[0, 1]"));
}

TEST_CASE("Bi test: h values by hand, strict and available ranges", "[bitest]") {
  const std::vector<double> t = {0.0, 1.0, 3.0, 4.0, 8.0, 9.0};
  // i = 2: backward 2, forward 1 -> delta1 = 1 (forward), delta2 = t4 - t3 = 4: h = 1/(1+2) = 1/3
  // i = 3: backward 1, forward 4 -> delta1 = 1 (backward), delta2 = t2 - t1 = 2: h = 1/(1+1) = 1/2
  const std::vector<double> strict = biTestValues(t, BiTestRange::Strict);
  REQUIRE(strict.size() == 2);
  CHECK(strict[0] == Approx(1.0 / 3.0));
  CHECK(strict[1] == Approx(0.5));
  // available adds i = 1 (backward 1 = forward... 1 < 2: backward, needs t_{-1}: skipped) and
  // i = 4 (backward 4, forward 1: forward needs t6: skipped).
  CHECK(biTestValues(t, BiTestRange::Available).size() == 2);
  const std::vector<double> u = {0.0, 2.0, 3.0, 7.0, 8.0, 9.5};
  // available: i = 1: backward 2, forward 1 -> forward, delta2 = t3 - t2 = 4: h = 1/3;
  // i = 4: backward 1, forward 1.5 -> backward, delta2 = t3 - t2 = 4: h = 1/3.
  const std::vector<double> available = biTestValues(u, BiTestRange::Available);
  REQUIRE(available.size() == 4);
  CHECK(available.front() == Approx(1.0 / 3.0));
  CHECK(available.back() == Approx(1.0 / 3.0));
  std::size_t skipped = 0;
  biTestValues({0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0}, BiTestRange::Strict, &skipped);
  CHECK(skipped == 2); // delta1 = delta2 = 0
}

TEST_CASE("Bi test: h is Uniform(0, 1) for a Poisson process", "[bitest]") {
  std::mt19937_64 generator(2024);
  const std::vector<double> times = sampleWeibullRenewalTimes(0.0, 1.0, 200000, generator);
  const std::vector<double> h = biTestValues(times, BiTestRange::Strict);
  CHECK(h.size() == 200000 - 4);
  double mean = 0.0, squares = 0.0;
  for (double v : h) {
    mean += v;
    squares += v * v;
  }
  mean /= h.size();
  CHECK(mean == Approx(0.5).margin(0.003));
  CHECK(squares / h.size() - mean * mean == Approx(1.0 / 12.0).margin(0.001));
}

TEST_CASE("Bi test: Poisson sequences are rejected at 99.95 % in under 1 % of seeds", "[bitest]") {
  const int seeds = 400;
  int rejected_9995 = 0, rejected_95 = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937_64 generator(10000 + seed);
    const BiTest test = biTest(sampleWeibullRenewalTimes(0.0, 1.0, 1000, generator));
    REQUIRE(test.critical_values.size() == 2);
    rejected_95 += test.critical_values[0].rejected ? 1 : 0;
    rejected_9995 += test.critical_values[1].rejected ? 1 : 0;
    // Rejection by p-value and by the exact critical value agree.
    CHECK(test.critical_values[1].rejected ==
          (test.ks.statistic > test.critical_values[1].critical_value));
  }
  std::printf("Bi test, Poisson, 1000 events, %d seeds: rejected at 95 %% in %.2f %%, at "
              "99.95 %% in %.2f %%\n",
              seeds, 100.0 * rejected_95 / seeds, 100.0 * rejected_9995 / seeds);
  CHECK(rejected_9995 < seeds / 100);
  // The h_i are weakly dependent, so the nominal 5 % is approximate (docs/statistics.md
  // section 5; a rate of about 7.5 % was measured over 200 seeds).
  CHECK(rejected_95 < seeds / 5);
}

TEST_CASE("Bi test: Weibull theta = 1 renewals are rejected in every seed with an 'S'",
          "[bitest]") {
  double deviation_sum = 0.0;
  const int seeds = 200;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937_64 generator(20000 + seed);
    const BiTest test = biTest(sampleWeibullRenewalTimes(1.0, 1.0, 1000, generator));
    INFO("seed " << seed << ": D = " << test.ks.statistic << ", p = " << test.p_value);
    CHECK(test.critical_values[1].rejected);
    CHECK(test.sign == 'S');
    deviation_sum += test.ks.signed_deviation;
  }
  // docs/statistics.md section 5: signed maximum deviation about -0.22 (at H ~ 0.36).
  CHECK(deviation_sum / seeds == Approx(-0.22).margin(0.03));
}

TEST_CASE("Bi test: a clustered sequence gives a 'Z' and is rejected", "[bitest]") {
  for (int seed = 0; seed < 50; ++seed) {
    std::mt19937_64 generator(30000 + seed);
    const std::vector<double> times = sampleClusteredTimes(1.0, 2.0, 0.02, 1000, generator);
    const BiTest test = biTest(times);
    CHECK(test.sign == 'Z');
    CHECK(test.critical_values[1].rejected);
  }
  CHECK_THROWS_WITH(biTest({0.0, 1.0, 2.0, 3.0, 4.0, 5.0}),
                    Catch::Contains("give 2 h values; at least 10"));
  CHECK_THROWS_WITH(biTest({0.0, NAN, 2.0}), Catch::Contains("finite"));
}
