#pragma once
/// \file WindowedMacro.hpp
/// Macroscopic quantities over consecutive strain windows of width Delta eps (paper section
/// "Stress correlations", Delta eps = 0.005; docs/statistics.md section 7 for the conventions):
///   rate            r = N_aval / Delta eps  (events with onset strain in the window)
///   effective modulus  E_y = [sigma_y(t+) of the last event - sigma_y(t-) of the first]
///                          / [eps_y of the last - eps_y of the first]           [N/m]
///   mean reloading  <Delta sigma_y^r> = < sigma_k(t-) - sigma_{k-1}(t+) >            [N/m]
///                   over the window's events k whose predecessor k-1 exists (it may lie in the
///                   previous window: the reloading belongs to the event it leads to)
///   mean change     <Delta sigma_y> = < sigma_k(t+) - sigma_k(t-) >  (negative for drops) [N/m]
/// Windows start at the first event's onset strain; only full windows are kept, since a partial
/// last window would bias the rate.
#include <cstddef>
#include <limits>
#include <vector>

namespace gavel::analysis {

struct StrainWindow {
  double strain_begin = 0.0;                                            ///< [1]
  double strain_end = 0.0;                                              ///< [1]
  std::size_t events = 0;                                               ///< N_aval
  double rate = std::numeric_limits<double>::quiet_NaN();               ///< r [1/strain]
  double effective_modulus = std::numeric_limits<double>::quiet_NaN();  ///< E_y hat [N/m]
  double mean_reloading = std::numeric_limits<double>::quiet_NaN();     ///< [N/m]
  double mean_stress_change = std::numeric_limits<double>::quiet_NaN(); ///< [N/m]
};

struct WindowedMacro {
  double width = 0.0;             ///< Delta eps [1]
  std::size_t minimum_events = 0; ///< windows with fewer events have NaN moduli
  std::vector<StrainWindow> windows;
};

/// Events must be in onset order with finite values. Windows with fewer than minimum_events
/// events keep their rate but get NaN for the other quantities.
WindowedMacro windowedMacro(const std::vector<double>& onset_strain,
                            const std::vector<double>& stress_minus,
                            const std::vector<double>& stress_plus, double width,
                            std::size_t minimum_events = 10);

} // namespace gavel::analysis
