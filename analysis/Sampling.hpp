#pragma once
/// \file Sampling.hpp
/// Samplers of the statistical models, for tests, benchmarks and synthetic run files. They use
/// std::mt19937_64 and their own uniform transform (not std::uniform_real_distribution), so a
/// seed gives the same numbers with every standard library.
#include <cstdint>
#include <random>
#include <vector>

namespace gavel::analysis {

/// Uniform variate in (0, 1) from 53 random bits (never exactly 0 or 1).
double uniformOpen(std::mt19937_64& generator);

/// Exponential variate of the given mean.
double sampleExponential(double mean, std::mt19937_64& generator);

/// Standard normal variate (Box-Muller).
double sampleNormal(std::mt19937_64& generator);

/// Inverse-CDF sample of the truncated power law of exponent alpha on [a, b] (any real alpha),
/// x = a [1 + v expm1(-beta U)]^(-1/beta); x = a (b/a)^v for beta = 0 (docs/statistics.md
/// section 1a).
double truncatedPowerLawQuantile(double v, double alpha, double a, double b);
std::vector<double> sampleTruncatedPowerLaw(double alpha, double a, double b, std::size_t count,
                                            std::mt19937_64& generator);

/// Event times of a renewal process with unit-mean Weibull intervals of shape 1 + theta scaled
/// to mean_interval (theta = 0: homogeneous Poisson process). Starts at t = 0.
std::vector<double> sampleWeibullRenewalTimes(double theta, double mean_interval, std::size_t count,
                                              std::mt19937_64& generator);

/// Event times of a Poisson-cluster (Neyman-Scott) process: parents at rate 1/parent_interval,
/// each followed by Poisson(mean_offspring) offspring at exponential delays of mean
/// offspring_delay. Sorted, `count` events.
std::vector<double> sampleClusteredTimes(double parent_interval, double mean_offspring,
                                         double offspring_delay, std::size_t count,
                                         std::mt19937_64& generator);

} // namespace gavel::analysis
