// The avalanche catalog (host/run/AvalancheRecorder) on a scripted sequence of step states: a
// quiet stretch, an onset, relaxation sampled every n_s = 2 steps, a resume, and a second
// avalanche right after the first whose energy never falls (a restart artefact). Every catalog
// value is worked out by hand below from the script and the definitions of the recorder's
// header (docs/method.md sections 8.2-8.3).
#include "host/run/AvalancheRecorder.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

namespace {

using gavel::host::AvalancheRecorder;
using gavel::host::CatalogRow;
using gavel::host::StepState;

/// One scripted step: U, sigma_y, the gated E_K, D_f, D_d, W_x, W_y, the energy residual.
struct Scripted {
  std::int64_t step;
  int transition;
  double elastic, stress_y, kinetic_gate, friction, damping, work_x, work_y, residual;
};

constexpr double kDt = 0.25; // [s], exact: times are multiples of 1/4

StepState stateOf(const Scripted& s) {
  StepState st;
  st.step = s.step;
  st.time = kDt * static_cast<double>(s.step);
  st.dt = kDt;
  st.energy.elastic_energy = s.elastic;
  st.stress_y = s.stress_y;
  st.stress_x = 0.5 * s.stress_y;
  st.energy.kinetic_energy = 2.0 * s.kinetic_gate;
  st.energy.kinetic_energy_gate = s.kinetic_gate;
  st.dissipated[gavel::kernels::kFriction] = s.friction;
  st.dissipated[gavel::kernels::kDamping] = s.damping;
  st.work_x = s.work_x;
  st.work_y = s.work_y;
  st.energy_residual = s.residual;
  st.kinetic_reference = 1.0; // K_D [J]
  st.strain_y = 1.0e-3 * static_cast<double>(s.step);
  st.strain_x = -0.5e-3 * static_cast<double>(s.step);
  st.strain_v = 0.25e-3 * static_cast<double>(s.step);
  st.driving = s.transition < 0 ? 0 : 1;
  st.transition = s.transition;
  return st;
}

// step, transition, U [J], sigma_y [N/m], E_K gate [J], D_f, D_d, W_x, W_y, residual [J]
const std::vector<Scripted> kScript = {
    // quiet driving: the recorder ignores it (an E_K of 1000 J here must not become the peak)
    {0, 0, 9.0, 98.0, 1000.0, 1.0, 0.5, 0.0, 5.0, 0.0},
    {1, 0, 9.2, 98.5, 0.5, 1.2, 0.6, 0.1, 5.5, 0.0},
    {2, 0, 9.5, 99.0, 0.5, 1.4, 0.7, 0.2, 6.0, 0.0},
    {3, 0, 9.7, 99.5, 0.5, 1.6, 0.8, 0.3, 6.5, 0.0},
    {4, 0, 9.9, 99.8, 0.5, 1.8, 0.9, 0.4, 6.8, 0.0},
    // onset at t0 = 1.25 s
    {5, -1, 10.0, 100.0, 3.0, 2.0, 1.0, 0.5, 7.0, 0.01},
    {6, 0, 9.5, 96.0, 6.0, 2.1, 1.1, 0.55, 7.0, 0.01},
    {7, 0, 8.0, 90.0, 20.0, 2.2, 1.15, 0.6, 7.0, 0.02}, // sample 1: dU/dt = -4, sigma falls
    {8, 0, 6.5, 91.0, 50.0, 2.3, 1.2, 0.65, 7.0, 0.02}, // the peak of E_K
    {9, 0, 5.0, 95.0, 30.0, 2.4, 1.25, 0.7, 7.0, 0.02}, // sample 2: dU/dt = -6, sigma rebounds
    {10, 0, 4.5, 94.0, 10.0, 2.45, 1.3, 0.75, 7.0, 0.03},
    {11, 0, 4.0, 93.0, 5.0, 2.5, 1.35, 0.86, 7.0, 0.03}, // sample 3: dU/dt = -2
    {12, 0, 4.2, 92.0, 2.0, 2.55, 1.4, 0.9, 7.0, 0.03},
    {13, 0, 4.5, 92.0, 1.0, 2.6, 1.45, 1.0, 7.0, 0.04}, // sample 4: dU/dt = +1, U rebounds
    {14, 0, 4.6, 92.0, 0.5, 2.7, 1.48, 1.2, 7.0, 0.04},
    {15, 1, 4.7, 92.0, 0.1, 2.75, 1.5, 1.5, 7.0, 0.05}, // resume at t_r = 3.75 s
    {16, 0, 4.8, 93.0, 0.5, 2.8, 1.6, 1.6, 7.5, 0.05},
    {17, 0, 4.9, 94.0, 0.5, 2.9, 1.7, 1.7, 8.0, 0.05},
    {18, 0, 5.0, 95.0, 0.5, 3.0, 1.8, 1.8, 8.5, 0.05},
    {19, 0, 5.0, 95.0, 0.5, 3.1, 1.9, 1.9, 9.0, 0.05},
    // a second onset 5 steps after the resume, whose U rises at once
    {20, -1, 5.0, 95.0, 4.0, 3.2, 2.0, 2.0, 9.5, 0.05},
    {21, 0, 5.1, 95.0, 4.5, 3.25, 2.05, 2.0, 9.5, 0.05},
    {22, 0, 5.2, 95.0, 4.2, 3.3, 2.1, 2.0, 9.5, 0.05}, // sample: dU/dt > 0, sigma flat
    {23, 1, 5.2, 95.0, 0.1, 3.35, 2.15, 2.0, 9.5, 0.05},
    {24, 0, 5.3, 96.0, 0.5, 3.4, 2.2, 2.1, 10.0, 0.05},
};

} // namespace

TEST_CASE("AvalancheRecorder: a scripted avalanche gives the catalog row worked out by hand") {
  AvalancheRecorder recorder(/*sample_interval=*/2, /*restart_window=*/100);
  std::vector<CatalogRow> rows;
  auto sink = [&](const CatalogRow& row) { rows.push_back(row); };
  for (const auto& s : kScript) {
    recorder.consume(stateOf(s), sink);
    if (s.step == 5) {
      CHECK(recorder.active());
      recorder.setOnsetObservables(3.9, 4.1, 1.2e-3, 0.05);
    }
    if (s.step == 15) {
      CHECK(!recorder.active());
      REQUIRE(recorder.pending());
      CHECK(rows.empty()); // the row waits for the resume observables
      recorder.setResumeObservables(3.7, 1.1e-3, 0.04, sink);
      REQUIRE(rows.size() == 1);
    }
    // the second avalanche's resume observables never come: the next step emits its row
    if (s.step == 23) CHECK(rows.size() == 1);
  }
  REQUIRE(rows.size() == 2);
  CHECK(recorder.count() == 2);

  const CatalogRow& a = rows[0];
  const double t0 = 5 * kDt, tr = 15 * kDt;
  CHECK(a.index == 0);
  CHECK(a.step0 == 5);
  CHECK(a.step_resume == 15);
  CHECK(a.time0 == t0);
  CHECK(a.strain_y0 == Approx(5.0e-3));
  CHECK(a.stress_y_minus == 100.0);
  CHECK(a.stress_x0 == 50.0);
  // U falls until the sample at step 11 (U = 4) and has risen by the sample at step 13:
  // T = t_11 - t_0, Delta U = U(t0) - U(t_11), W_x over [t0, t_11]
  CHECK(a.duration == Approx(6 * kDt).epsilon(1e-15));
  CHECK(a.energy_drop == Approx(10.0 - 4.0).epsilon(1e-15));
  CHECK(a.work_x == Approx(0.86 - 0.5).epsilon(1e-14));
  // the sum of (dU/dt)^2 n_s dt over the falling samples: (16 + 36 + 4) * 0.5 s
  CHECK(a.energy_drop_squared == Approx((16.0 + 36.0 + 4.0) * 2 * kDt).epsilon(1e-15));
  // sigma_y falls to 90 at the sample of step 7 and has rebounded by step 9
  CHECK(a.duration_stress == Approx(2 * kDt).epsilon(1e-15));
  CHECK(a.stress_y_plus == 90.0);
  CHECK(a.stress_drop == Approx(100.0 - 90.0).epsilon(1e-15));
  CHECK(a.stress_y_resume == 92.0);
  // kinetic: the largest gated E_K over [t0, t_r] (50 J at step 8) less K_D(t0) = 1 J
  CHECK(a.kinetic_max == 50.0);
  CHECK(a.kinetic_reference == 1.0);
  CHECK(a.kinetic_peak == Approx(49.0).epsilon(1e-15));
  CHECK(a.kinetic_energy0 == 3.0);
  // dissipation and work over [t0, t_r]
  CHECK(a.dissipated[gavel::kernels::kFriction] == Approx(2.75 - 2.0).epsilon(1e-14));
  CHECK(a.dissipated[gavel::kernels::kDamping] == Approx(1.5 - 1.0).epsilon(1e-14));
  CHECK(a.dissipation == Approx(0.75 + 0.5).epsilon(1e-14));
  CHECK(a.work_x_relax == Approx(1.5 - 0.5).epsilon(1e-14));
  CHECK(a.work_y_relax == 0.0); // platens halted
  CHECK(a.relaxation_time == Approx(tr - t0).epsilon(1e-15));
  CHECK(a.elastic_energy0 == 10.0);
  CHECK(a.elastic_energy_resume == 4.7);
  CHECK(a.energy_residual == Approx(0.05 - 0.01).epsilon(1e-12));
  CHECK(a.restart_artefact == 0);
  CHECK(a.coordination0 == 3.9);
  CHECK(a.coordination_mechanical0 == 4.1);
  CHECK(a.rigidity_ratio0 == 1.2e-3);
  CHECK(a.anisotropy0 == 0.05);
  CHECK(a.coordination_resume == 3.7);
  CHECK(a.rigidity_ratio_resume == 1.1e-3);
  CHECK(a.anisotropy_resume == 0.04);

  // the second: U rises at its first sample, so T = 0 and Delta U = 0 <= 0, with the onset 5
  // steps after the previous resume (within restart_window): a restart artefact
  const CatalogRow& b = rows[1];
  CHECK(b.index == 1);
  CHECK(b.step0 == 20);
  CHECK(b.step_resume == 23);
  CHECK(b.duration == 0.0);
  CHECK(b.energy_drop == 0.0);
  CHECK(b.energy_drop_squared == 0.0);
  CHECK(b.stress_drop == 0.0);
  CHECK(b.kinetic_peak == Approx(4.5 - 1.0).epsilon(1e-15));
  CHECK(b.restart_artefact == 1);
  CHECK(std::isnan(b.coordination_resume)); // not observed
}

TEST_CASE("AvalancheRecorder: without a rebound before the resume, T ends at the last sample") {
  AvalancheRecorder recorder(2, 0);
  std::vector<CatalogRow> rows;
  auto sink = [&](const CatalogRow& row) { rows.push_back(row); };
  // U and sigma_y fall on every sample up to the resume at step 4 (samples at 2 and 4)
  const std::vector<Scripted> script = {
      {0, -1, 10.0, 100.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {1, 0, 9.0, 99.0, 6.0, 0.1, 0.1, 0.1, 0.0, 0.0},
      {2, 0, 8.0, 98.0, 7.0, 0.2, 0.2, 0.2, 0.0, 0.0},
      {3, 0, 7.0, 97.0, 2.0, 0.3, 0.3, 0.3, 0.0, 0.0},
      {4, 1, 6.0, 96.0, 0.1, 0.4, 0.4, 0.4, 0.0, 0.0},
  };
  for (const auto& s : script) recorder.consume(stateOf(s), sink);
  recorder.setResumeObservables(1.0, 1.0, 1.0, sink);
  REQUIRE(rows.size() == 1);
  const CatalogRow& a = rows[0];
  CHECK(a.duration == Approx(4 * kDt).epsilon(1e-15));
  CHECK(a.energy_drop == Approx(10.0 - 6.0).epsilon(1e-15));
  CHECK(a.duration_stress == Approx(4 * kDt).epsilon(1e-15));
  CHECK(a.stress_drop == Approx(100.0 - 96.0).epsilon(1e-15));
  CHECK(a.work_x == Approx(0.4).epsilon(1e-15));
  // dU/dt = -2/(2 kDt) = -4 J/s at both samples, each over 2 kDt = 0.5 s
  CHECK(a.energy_drop_squared == Approx(2 * 16.0 * 0.5).epsilon(1e-15));
  CHECK(a.kinetic_peak == Approx(7.0 - 1.0).epsilon(1e-15));
}
