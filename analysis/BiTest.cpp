#include "analysis/BiTest.hpp"

#include "analysis/KolmogorovDistribution.hpp"
#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <algorithm>
#include <cmath>

namespace gavel::analysis {

std::string toString(BiTestRange range) {
  return range == BiTestRange::Strict ? "strict" : "available";
}

UniformKsStatistic uniformKsStatistic(std::vector<double> values) {
  if (values.empty()) throw Error("gavel::analysis::uniformKsStatistic: no values");
  for (double value : values) {
    if (!(value >= 0.0 && value <= 1.0)) {
      throw Error("gavel::analysis::uniformKsStatistic: values must lie in [0, 1], got " +
                  detail::formatNumber(value));
    }
  }
  std::sort(values.begin(), values.end());
  UniformKsStatistic ks;
  ks.n = values.size();
  const double count = static_cast<double>(ks.n);
  ks.d_plus = 0.0;
  ks.d_minus = 0.0;
  double plus_location = 0.0, minus_location = 0.0;
  for (std::size_t i = 0; i < ks.n; ++i) {
    const double above = static_cast<double>(i + 1) / count - values[i]; // F_n(h+) - h
    const double below = values[i] - static_cast<double>(i) / count;     // h - F_n(h-)
    if (above > ks.d_plus) {
      ks.d_plus = above;
      plus_location = values[i];
    }
    if (below > ks.d_minus) {
      ks.d_minus = below;
      minus_location = values[i];
    }
  }
  ks.statistic = std::max(ks.d_plus, ks.d_minus);
  if (ks.d_minus >= ks.d_plus) {
    ks.signed_deviation = -ks.d_minus;
    ks.deviation_location = minus_location;
  } else {
    ks.signed_deviation = ks.d_plus;
    ks.deviation_location = plus_location;
  }
  return ks;
}

std::vector<double> biTestValues(const std::vector<double>& t, BiTestRange range,
                                 std::size_t* skipped) {
  std::vector<double> h;
  std::size_t zero_pairs = 0;
  const std::size_t count = t.size();
  if (count >= 3) {
    const std::size_t first = range == BiTestRange::Strict ? 2 : 1;
    const std::size_t end = range == BiTestRange::Strict ? (count >= 3 ? count - 2 : 0) : count - 1;
    h.reserve(end > first ? end - first : 0);
    for (std::size_t i = first; i < end; ++i) {
      const double backward = t[i] - t[i - 1];
      const double forward = t[i + 1] - t[i];
      double delta1, delta2;
      if (backward <= forward) { // ties go backward
        if (i < 2) continue;     // the delta2 it needs does not exist
        delta1 = backward;
        delta2 = t[i - 1] - t[i - 2];
      } else {
        if (i + 2 >= count) continue;
        delta1 = forward;
        delta2 = t[i + 2] - t[i + 1];
      }
      const double denominator = delta1 + 0.5 * delta2;
      if (!(denominator > 0.0)) {
        ++zero_pairs;
        continue;
      }
      h.push_back(delta1 / denominator);
    }
  }
  if (skipped != nullptr) *skipped = zero_pairs;
  return h;
}

BiTest biTest(std::vector<double> times, BiTestRange range, const std::vector<double>& confidences,
              std::size_t minimum_events) {
  for (double time : times) {
    if (!std::isfinite(time)) {
      throw Error("gavel::analysis::biTest: event times must be finite, got " +
                  detail::formatNumber(time));
    }
  }
  std::sort(times.begin(), times.end());
  BiTest test;
  test.range = range;
  test.events = times.size();
  test.h = biTestValues(times, range, &test.skipped);
  const std::size_t needed = std::max<std::size_t>(minimum_events, 1);
  if (test.h.size() < needed) {
    throw Error("gavel::analysis::biTest: " + std::to_string(times.size()) + " events give " +
                std::to_string(test.h.size()) + " h values; at least " + std::to_string(needed) +
                " are needed");
  }
  test.ks = uniformKsStatistic(test.h);
  test.sign = test.ks.signed_deviation < 0.0 ? 'S' : 'Z';
  const KolmogorovDistribution distribution(test.ks.n);
  test.p_value = distribution.sf(test.ks.statistic);
  for (double confidence : confidences) {
    if (!(confidence > 0.0) || !(confidence < 1.0)) {
      throw Error("gavel::analysis::biTest: confidence must be in (0, 1), got " +
                  detail::formatNumber(confidence));
    }
    BiTestCriticalValue level;
    level.confidence = confidence;
    level.critical_value = distribution.criticalValue(1.0 - confidence);
    level.asymptotic_critical_value =
        KolmogorovDistribution::asymptoticCriticalValue(test.ks.n, 1.0 - confidence);
    level.rejected = test.p_value < 1.0 - confidence;
    test.critical_values.push_back(level);
  }
  return test;
}

} // namespace gavel::analysis
