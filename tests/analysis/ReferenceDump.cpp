// gavel_analysis_reference: writes fixed-seed data sets and what gavel::analysis computes on
// them, as JSON, for tests/analysis/compare_with_scipy.py to recompute with scipy (KS
// statistics and the Kolmogorov distribution, Pearson, curve fits, least squares, the power-law
// likelihood, special functions).
#include "analysis/BiTest.hpp"
#include "analysis/ConditionalAverage.hpp"
#include "analysis/KolmogorovDistribution.hpp"
#include "analysis/LeastSquaresExponent.hpp"
#include "analysis/PearsonCorrelation.hpp"
#include "analysis/PowerLawFit.hpp"
#include "analysis/Sampling.hpp"
#include "analysis/SmftFit.hpp"
#include "analysis/StretchedExponentialFit.hpp"
#include "analysis/detail/JsonWriter.hpp"
#include "analysis/detail/SpecialFunctions.hpp"

#include <cmath>
#include <fstream>
#include <iostream>

using namespace gavel::analysis;
using detail::JsonWriter;

namespace {

void ksCase(JsonWriter& json, const std::string& name, const std::vector<double>& times) {
  const BiTest test = biTest(times);
  json.beginObject()
      .field("name", name)
      .field("h", test.h)
      .field("statistic", test.ks.statistic)
      .field("d_plus", test.ks.d_plus)
      .field("d_minus", test.ks.d_minus)
      .field("signed_deviation", test.ks.signed_deviation)
      .field("deviation_location", test.ks.deviation_location)
      .field("p_value", test.p_value)
      .endObject();
}

void stretchedCase(JsonWriter& json, const std::string& name, const std::vector<double>& acf) {
  json.beginObject().field("name", name).field("acf", acf);
  for (const StretchedExponentialForm form :
       {StretchedExponentialForm::Literal, StretchedExponentialForm::Scaled}) {
    const StretchedExponentialFit fit = fitStretchedExponential(acf, 1, acf.size() - 1, form);
    json.key(toString(form))
        .beginObject()
        .field("amplitude", fit.amplitude)
        .field("amplitude_error", fit.amplitude_error)
        .field("scale", fit.scale)
        .field("scale_error", fit.scale_error)
        .field("exponent", fit.exponent)
        .field("exponent_error", fit.exponent_error)
        .field("rss", fit.residual_sum_of_squares)
        .endObject();
  }
  json.endObject();
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: gavel_analysis_reference OUT.json\n";
    return 2;
  }
  std::ofstream out(argv[1]);
  JsonWriter json(out);
  json.beginObject();

  // KS statistics of Bi-test h values (and their exact p-values).
  json.key("ks").beginArray();
  {
    std::mt19937_64 generator(101);
    ksCase(json, "poisson_1000", sampleWeibullRenewalTimes(0.0, 1.0, 1000, generator));
    ksCase(json, "weibull_0.5_300", sampleWeibullRenewalTimes(0.5, 1.0, 300, generator));
    ksCase(json, "weibull_1_60", sampleWeibullRenewalTimes(1.0, 1.0, 60, generator));
    ksCase(json, "clustered_500", sampleClusteredTimes(1.0, 2.0, 0.02, 500, generator));
    ksCase(json, "poisson_20000", sampleWeibullRenewalTimes(0.0, 1.0, 20000, generator));
  }
  json.endArray();

  // The Kolmogorov distribution across the method boundaries, and critical values.
  json.key("kolmogorov").beginArray();
  for (std::size_t n : {1, 2, 5, 10, 50, 140, 141, 300, 1000, 5000, 100000, 100001, 400000}) {
    const KolmogorovDistribution distribution(n);
    for (double z : {0.3, 0.5, 0.7, 0.9, 1.0, 1.2, 1.36, 1.6, 2.0, 2.5, 3.0, 4.0}) {
      const double d = z / std::sqrt(static_cast<double>(n));
      if (d >= 1.0) continue;
      json.beginObject()
          .field("n", n)
          .field("d", d)
          .field("cdf", distribution.cdf(d))
          .field("sf", distribution.sf(d))
          .endObject();
    }
  }
  json.endArray();
  json.key("critical_values").beginArray();
  for (std::size_t n : {3, 20, 50, 100, 200, 500, 1000, 2000, 10000, 250000}) {
    const KolmogorovDistribution distribution(n);
    for (double alpha : {0.05, 0.01, 0.0005}) {
      json.beginObject()
          .field("n", n)
          .field("alpha", alpha)
          .field("d", distribution.criticalValue(alpha))
          .endObject();
    }
  }
  json.endArray();

  // Pearson coefficients.
  json.key("pearson").beginArray();
  {
    std::mt19937_64 generator(202);
    for (std::size_t n : {5, 12, 40, 400}) {
      for (double slope : {0.0, 0.3, 2.0}) {
        std::vector<double> x(n), y(n);
        for (std::size_t i = 0; i < n; ++i) {
          x[i] = sampleNormal(generator);
          y[i] = slope * x[i] + sampleNormal(generator);
        }
        const PearsonCorrelation r = pearsonCorrelation(x, y);
        json.beginObject()
            .field("x", x)
            .field("y", y)
            .field("r", r.r)
            .field("p_value", r.p_value)
            .field("lower", r.lower)
            .field("upper", r.upper)
            .endObject();
      }
    }
  }
  json.endArray();

  // Stretched exponentials: noisy curves of both forms, and the ACF of an AR(1) series.
  json.key("stretched").beginArray();
  {
    std::mt19937_64 generator(303);
    std::vector<double> literal(31), scaled(31);
    for (int j = 0; j <= 30; ++j) {
      literal[j] = 0.92 * std::exp(-std::pow(j, 0.6)) + 0.002 * sampleNormal(generator);
      scaled[j] = 0.97 * std::exp(-std::pow(j / 8.0, 0.45)) + 0.003 * sampleNormal(generator);
    }
    stretchedCase(json, "literal_noisy", literal);
    stretchedCase(json, "scaled_noisy", scaled);
  }
  json.endArray();

  // SMFT curve fits, origin fixed and free.
  json.key("smft").beginArray();
  {
    std::mt19937_64 generator(404);
    std::vector<double> strain, stress;
    for (int i = 0; i < 500; ++i) {
      const double eps = 0.015 + 0.08 * i / 500.0;
      strain.push_back(eps);
      stress.push_back(2.4e5 * (1.0 - std::exp(-(eps - 0.01) / 0.009)) +
                       2e3 * sampleNormal(generator));
    }
    for (bool free_origin : {false, true}) {
      const SmftFit fit =
          fitSmft(strain, stress, free_origin ? std::nullopt : std::optional<double>(0.01));
      json.beginObject()
          .field("strain", strain)
          .field("stress", stress)
          .field("free_origin", free_origin)
          .field("critical_stress", fit.critical_stress)
          .field("critical_stress_error", fit.critical_stress_error)
          .field("strain_scale", fit.strain_scale)
          .field("strain_scale_error", fit.strain_scale_error)
          .field("strain_origin", fit.strain_origin)
          .field("strain_origin_error", fit.strain_origin_error)
          .endObject();
    }
  }
  json.endArray();

  // Least-squares exponent of a conditional average (against scipy.stats.linregress).
  json.key("ols").beginArray();
  {
    std::mt19937_64 generator(505);
    const std::vector<double> x = sampleTruncatedPowerLaw(1.5, 1e-13, 1e-11, 2000, generator);
    std::vector<double> y(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      y[i] = std::pow(x[i], 1.7) * std::pow(10.0, 0.3 * sampleNormal(generator));
    }
    const ConditionalAverage average = conditionalAverage(x, y, LogBins(1e-13, 5.0, 0, 10));
    const LeastSquaresExponent fit = fitConditionalExponent(average, 1e-13, 1e-11);
    json.beginObject()
        .field("centre", average.centre)
        .field("mean", average.mean)
        .field("exponent", fit.exponent)
        .field("error", fit.error)
        .field("intercept", fit.intercept)
        .field("intercept_error", fit.intercept_error)
        .endObject();
  }
  json.endArray();

  // Truncated power-law MLE (against a numerical maximisation of the likelihood).
  json.key("powerlaw").beginArray();
  {
    std::mt19937_64 generator(606);
    for (double alpha : {0.8, 1.0, 1.33, 2.0}) {
      const double a = 1e-13, b = std::pow(10.0, -11.5);
      const std::vector<double> x = sampleTruncatedPowerLaw(alpha, a, b, 700, generator);
      const PowerLawFit fit = fitTruncatedPowerLaw(x, a, b);
      json.beginObject()
          .field("x", x)
          .field("x_min", a)
          .field("x_max", b)
          .field("exponent", fit.exponent)
          .field("error", fit.error)
          .field("log_likelihood", fit.log_likelihood)
          .endObject();
    }
  }
  json.endArray();

  // Special functions.
  json.key("student").beginArray();
  for (double dof : {1.0, 3.0, 10.0, 57.0, 1000.0}) {
    for (double t : {0.1, 1.0, 2.5, 6.0, 20.0}) {
      json.beginObject()
          .field("t", t)
          .field("dof", dof)
          .field("p_value", detail::studentTwoSidedPValue(t, dof))
          .endObject();
    }
  }
  json.endArray();
  json.key("normal_quantile").beginArray();
  for (double p : {1e-12, 1e-4, 0.01, 0.025, 0.3, 0.5, 0.8, 0.975, 0.9995, 1.0 - 1e-9}) {
    json.beginObject().field("p", p).field("z", detail::normalQuantile(p)).endObject();
  }
  json.endArray();
  json.key("incomplete_beta").beginArray();
  for (double a : {0.5, 2.0, 30.0}) {
    for (double b : {0.5, 1.0, 7.0}) {
      for (double x : {0.01, 0.3, 0.7, 0.99}) {
        json.beginObject()
            .field("a", a)
            .field("b", b)
            .field("x", x)
            .field("value", detail::regularizedIncompleteBeta(a, b, x))
            .endObject();
      }
    }
  }
  json.endArray();
  json.endObject();
  return out ? 0 : 1;
}
