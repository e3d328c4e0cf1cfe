#include "analysis/WindowedMacro.hpp"

#include "analysis/detail/Numerics.hpp"
#include "core/Error.hpp"

#include <cmath>

namespace gavel::analysis {

WindowedMacro windowedMacro(const std::vector<double>& onset_strain,
                            const std::vector<double>& stress_minus,
                            const std::vector<double>& stress_plus, double width,
                            std::size_t minimum_events) {
  const std::string what = "gavel::analysis::windowedMacro";
  const std::size_t n = onset_strain.size();
  if (stress_minus.size() != n || stress_plus.size() != n) {
    throw Error(what + ": columns differ in length (" + std::to_string(n) + ", " +
                std::to_string(stress_minus.size()) + ", " + std::to_string(stress_plus.size()) +
                ")");
  }
  if (!(width > 0.0) || !std::isfinite(width)) {
    throw Error(what + ": window width must be positive, got " + detail::formatNumber(width));
  }
  if (n < 2) throw Error(what + ": " + std::to_string(n) + " events; at least 2 are needed");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(onset_strain[i]) || !std::isfinite(stress_minus[i]) ||
        !std::isfinite(stress_plus[i])) {
      throw Error(what + ": event " + std::to_string(i) + " has a non-finite strain or stress");
    }
    if (i > 0 && onset_strain[i] < onset_strain[i - 1]) {
      throw Error(what + ": onset strains must not decrease (event " + std::to_string(i) + ")");
    }
  }
  WindowedMacro result;
  result.width = width;
  result.minimum_events = minimum_events;
  const double start = onset_strain.front();
  const auto full_windows =
      static_cast<std::size_t>(std::floor((onset_strain.back() - start) / width));
  std::size_t event = 0;
  for (std::size_t w = 0; w < full_windows; ++w) {
    StrainWindow window;
    window.strain_begin = start + static_cast<double>(w) * width;
    window.strain_end = start + static_cast<double>(w + 1) * width;
    const std::size_t first = event;
    while (event < n && onset_strain[event] < window.strain_end) ++event;
    const std::size_t last = event; // one past the window's last event
    window.events = last - first;
    window.rate = static_cast<double>(window.events) / width;
    if (window.events >= std::max<std::size_t>(minimum_events, 2)) {
      const double strain_span = onset_strain[last - 1] - onset_strain[first];
      if (strain_span > 0.0) {
        window.effective_modulus = (stress_plus[last - 1] - stress_minus[first]) / strain_span;
      }
      double reloading = 0.0, change = 0.0;
      std::size_t reloads = 0;
      for (std::size_t k = first; k < last; ++k) {
        change += stress_plus[k] - stress_minus[k];
        if (k > 0) {
          reloading += stress_minus[k] - stress_plus[k - 1];
          ++reloads;
        }
      }
      window.mean_stress_change = change / static_cast<double>(window.events);
      if (reloads > 0) window.mean_reloading = reloading / static_cast<double>(reloads);
    }
    result.windows.push_back(window);
  }
  return result;
}

} // namespace gavel::analysis
