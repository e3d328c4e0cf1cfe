#pragma once
/// \file KolmogorovDistribution.hpp
/// Exact finite-n distribution of the two-sided one-sample Kolmogorov-Smirnov statistic
/// D_n = sup |F_n - F| (docs/statistics.md section 5), following the algorithm choice of
/// R. Simard & P. L'Ecuyer, "Computing the two-sided Kolmogorov-Smirnov distribution",
/// J. Stat. Softw. 39(11) (2011), which scipy.stats.kstwo also follows:
///   - Ruben-Gambino closed forms for n d <= 1 and n d >= n - 1;
///   - Durbin's matrix (1968), evaluated as in G. Marsaglia, W. W. Tsang & J. Wang, "Evaluating
///     Kolmogorov's distribution", J. Stat. Softw. 8(18) (2003), for small n d^2 (n <= 140) or
///     n d^1.5 <= 1.4 (n <= 1e5). Durbin's matrix also replaces Pomeranz's recursion for n <= 140,
///     n d^2 in (0.754693, 4]: both are exact, Pomeranz is only Simard-L'Ecuyer's faster choice;
///   - the Pelz-Good (1976) asymptotic series to O(n^-2) otherwise (lower tail);
///   - for the upper tail (n d^2 >= 2.2, or n <= 140 and n d^2 > 4, or d >= 1/2),
///     P(D_n >= d) = 2 P(D_n^+ >= d) - P(D_n^+ >= d and D_n^- >= d), where the one-sided
///     probability is Smirnov's exact sum (Birnbaum & Tingey 1951)
///       P(D_n^+ >= d) = d sum_{j=0}^{floor(n(1-d))} C(n,j) (1-d-j/n)^(n-j) (d+j/n)^(j-1)
///     and the intersection term (0 for d >= 1/2) is below 1e-9 of the result there.
/// Critical values solve P(D_n >= d) = significance by safeguarded Newton iteration.
#include <cstddef>
#include <vector>

namespace gavel::analysis {

class KolmogorovDistribution {
public:
  explicit KolmogorovDistribution(std::size_t sample_size);
  std::size_t sampleSize() const { return _n; }
  /// P(D_n <= d).
  double cdf(double d) const;
  /// P(D_n >= d): the p-value of an observed D_n = d.
  double sf(double d) const;
  /// The d with P(D_n >= d) = significance (e.g. 0.05 for the 95 % band), 0 < significance < 1.
  double criticalValue(double significance) const;
  /// K_{1-alpha}/sqrt(n) from Kolmogorov's limit law 1 - 2 sum (-1)^(k-1) exp(-2 k^2 z^2).
  static double asymptoticCriticalValue(std::size_t sample_size, double significance);
  /// P(sqrt(n) D_n >= z) as n -> inf.
  static double limitSf(double z);

private:
  double durbinMatrixCdf(double d) const;
  double pelzGoodCdf(double d) const;
  double smirnovSf(double d) const; ///< exact one-sided P(D_n^+ >= d)

  std::size_t _n;
  mutable std::vector<double> _log_factorial; ///< ln j!, j = 0..n, built on first use
};

} // namespace gavel::analysis
