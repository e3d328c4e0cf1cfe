#pragma once
/// \file BiTest.hpp
/// The Bi test for Poisson rejection (docs/statistics.md section 5; Bi, Börner & Chu 1989; the
/// 'S'/'Z' reading of Baró et al. 2014). For event i at times (strains) t:
///   delta1_i = min(t_{i+1} - t_i, t_i - t_{i-1})  (ties go backward),
///   delta2_i = t_{i-1} - t_{i-2} if delta1 is the backward interval, t_{i+2} - t_{i+1} otherwise,
///   h_i = delta1_i / (delta1_i + delta2_i/2),
/// which is Uniform(0, 1) for a homogeneous Poisson process. The KS statistic against the uniform
/// CDF, D_n = max(D+, D-) with D+ = max(i/n - h_(i)), D- = max(h_(i) - (i-1)/n), is compared with
/// the exact finite-n Kolmogorov distribution (KolmogorovDistribution). Sign: F_n below the
/// diagonal at the largest deviation (a deficit of small h) is the regular 'S' profile; above it
/// (an excess of small h) the clustered 'Z'. The h_i share intervals, so the critical values are
/// approximate (docs/statistics.md section 5).
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace gavel::analysis {

/// Which events give an h value: `Strict` uses i = 2 ... N-3 (N-4 values, [convention]);
/// `Available` also keeps i = 1 and N-2 when the delta2 they need exists.
enum class BiTestRange { Strict, Available };

std::string toString(BiTestRange range);

/// One-sample KS statistic of values against Uniform(0, 1).
struct UniformKsStatistic {
  std::size_t n = 0;
  double statistic = std::numeric_limits<double>::quiet_NaN(); ///< D_n = max(D+, D-)
  double d_plus = std::numeric_limits<double>::quiet_NaN();    ///< max(i/n - h_(i))
  double d_minus = std::numeric_limits<double>::quiet_NaN();   ///< max(h_(i) - (i-1)/n)
  /// F_n(H) - H at the largest |deviation| (negative: F_n below the diagonal).
  double signed_deviation = std::numeric_limits<double>::quiet_NaN();
  double deviation_location = std::numeric_limits<double>::quiet_NaN(); ///< H there
};

/// Values must lie in [0, 1]; throws gavel::Error otherwise or when empty.
UniformKsStatistic uniformKsStatistic(std::vector<double> values);

/// h_i of sorted event times (see BiTestRange); zero-length pairs (delta1 = delta2 = 0) give no
/// h and are counted in `skipped`.
std::vector<double> biTestValues(const std::vector<double>& sorted_times, BiTestRange range,
                                 std::size_t* skipped = nullptr);

struct BiTestCriticalValue {
  double confidence = 0.0;                                          ///< e.g. 0.95 or 0.9995
  double critical_value = std::numeric_limits<double>::quiet_NaN(); ///< exact D_crit(n, 1-c)
  double asymptotic_critical_value = std::numeric_limits<double>::quiet_NaN(); ///< K/sqrt(n)
  bool rejected = false; ///< Poisson rejected at this confidence (p < 1 - c)
};

struct BiTest {
  BiTestRange range = BiTestRange::Strict;
  std::size_t events = 0;  ///< event times offered
  std::size_t skipped = 0; ///< h values left out (zero-length pairs)
  std::vector<double> h;   ///< h_i in event order
  UniformKsStatistic ks;   ///< KS of the h_i against Uniform(0, 1)
  double p_value = std::numeric_limits<double>::quiet_NaN(); ///< P(D_n >= observed)
  char sign = '?';                                           ///< 'S' (regular) or 'Z' (clustered)
  std::vector<BiTestCriticalValue> critical_values;
};

/// Sorts the times, computes the h_i and the KS test. Throws gavel::Error when fewer than
/// minimum_events h values result, or a time is not finite.
BiTest biTest(std::vector<double> times, BiTestRange range = BiTestRange::Strict,
              const std::vector<double>& confidences = {0.95, 0.9995},
              std::size_t minimum_events = 10);

} // namespace gavel::analysis
