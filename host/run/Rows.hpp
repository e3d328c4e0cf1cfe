#pragma once
/// \file Rows.hpp
/// The rows the biaxial run produces (docs/format.md): one time-series row per sample
/// interval, one catalog row per avalanche, one trace row every few steps. Plain host data; the
/// energies are the step's energy book (kernels/EnergyBook.hpp), copied from each StepRecord.
#include "kernels/EnergyBook.hpp"
#include <cstdint>
#include <limits>

namespace gavel::host {

constexpr double kNotObserved = std::numeric_limits<double>::quiet_NaN();

/// Per-step values derived from a StepRecord and the reference state of the deviatoric stage.
struct StepState {
  std::int64_t step = 0;                   ///< n (counted from the start of the deviatoric stage)
  double time = 0;                         ///< t^n [s]
  double dt = 0;                           ///< [s]
  double strain_x = 0;                     ///< (l_x0 - l_x)/l_x0 [1]
  double strain_y = 0;                     ///< (h_0 - h)/h_0 [1]
  double strain_v = 0;                     ///< 1 - V/V_0 [1]
  double stress_x = 0;                     ///< (|F_l| + |F_r|)/(2 l_y) [N/m]
  double stress_y = 0;                     ///< (|F_b| + |F_t|)/(2 l_x) [N/m]
  double porosity = 0;                     ///< 1 - sum pi r^2 / (l_x l_y) [1]
  kernels::EnergyLevels energy;            ///< U, E_K^{n+1/2} (the gate's: loading.gate_energy) [J]
  kernels::Dissipation<double> dissipated; ///< D_f, D_d since the reference state [J]
  double work_x = 0;                       ///< W_x, lateral walls [J]
  double work_y = 0;                       ///< W_y, platens [J]
  double energy_residual = 0;              ///< (W_x + W_y) - (dU + D_f + D_d + dE_K) [J]
  double kinetic_reference = 0;            ///< K_D [J]
  int driving = 1;                         ///< 1 while the platens move
  int transition = 0;                      ///< -1 onset, +1 resume at this step
};

struct TimeseriesRow {
  StepState state;
  double coordination = kNotObserved;            ///< Z [1]
  double coordination_mechanical = kNotObserved; ///< Z_m [1]
  double rigidity_ratio = kNotObserved;          ///< <delta>/<d> [1]
  double anisotropy = kNotObserved;              ///< a_s = 2 (Phi_yy - Phi_xx) [1]
};

/// One avalanche (docs/method.md section 8.3, docs/format.md section 6).
struct CatalogRow {
  std::int64_t index = 0;
  std::int64_t step0 = 0;
  double time0 = 0;                                   ///< [s]
  double strain_y0 = 0, strain_x0 = 0, strain_v0 = 0; ///< [1]
  double stress_y_minus = 0;                          ///< sigma_y(t0) [N/m]
  double stress_y_plus = 0;                           ///< sigma_y(t0 + T) [N/m]
  double stress_y_resume = 0;                         ///< sigma_y(t_r) [N/m]
  double stress_x0 = 0;                               ///< [N/m]
  double duration = 0;                                ///< T from U [s]
  double duration_stress = 0;                         ///< T_sigma from sigma_y [s]
  double energy_drop = 0;                             ///< Delta U = U(t0) - U(t0 + T) [J]
  double stress_drop = 0;                  ///< Delta sigma_y = sigma_y(t0) - sigma_y(t0 + T) [N/m]
  double kinetic_peak = 0;                 ///< K = max E_K - K_D [J] (the gated E_K)
  double kinetic_max = 0;                  ///< max E_K over [t0, t_r] [J] (the gated E_K)
  double kinetic_reference = 0;            ///< K_D(t0) [J]
  kernels::Dissipation<double> dissipated; ///< D_f, D_d over [t0, t_r] [J]
  double dissipation = 0;                  ///< D, their sum [J]
  double work_x = 0;                       ///< W_x over [t0, t0 + T] [J]
  double work_x_relax = 0;                 ///< W_x over [t0, t_r] [J]
  double work_y_relax = 0;                 ///< W_y over [t0, t_r] (0: platens halted) [J]
  double energy_drop_squared = 0;          ///< integral (dU/dt)^2 dt over [t0, t0 + T] [J^2/s]
  double relaxation_time = 0;              ///< t_r - t0 [s]
  double elastic_energy0 = 0;              ///< U(t0) [J]
  double elastic_energy_resume = 0;        ///< U(t_r) [J]
  double kinetic_energy0 = 0;              ///< E_K(t0) [J]
  double energy_residual = 0;              ///< residual change over [t0, t_r] [J]
  double coordination0 = kNotObserved, rigidity_ratio0 = kNotObserved, anisotropy0 = kNotObserved;
  double coordination_mechanical0 = kNotObserved;
  double coordination_resume = kNotObserved, rigidity_ratio_resume = kNotObserved,
         anisotropy_resume = kNotObserved;
  std::int64_t step_resume = 0;
  std::int64_t restart_artefact = 0;
};

/// High-rate trace row around an avalanche (docs/format.md section 7).
struct TraceRow {
  std::int64_t step = 0;
  double time = 0;                         ///< [s]
  double kinetic_energy = 0;               ///< E_K^{n+1/2}, all disks [J]
  double kinetic_energy_gate = 0;          ///< the E_K^{n+1/2} the gate compares [J]
  double elastic_energy = 0;               ///< U [J]
  kernels::Dissipation<double> dissipated; ///< D_f, D_d since the reference state [J]
  double work_x = 0, work_y = 0;           ///< W_x, W_y since the reference state [J]
  double stress_y = 0;                     ///< [N/m]
  double strain_y = 0;                     ///< [1]
  double kinetic_reference = 0;            ///< K_D [J]
  std::int64_t driving = 1;
};

} // namespace gavel::host
