#pragma once
/// \file AvalancheRecorder.hpp
/// Builds the avalanche catalog from the per-step states (docs/method.md sections 8.2-8.3): the
/// gate on the device marks the onset (E_K first >= K_h) and the resume (E_K < K_r); this class
/// measures the avalanche between them.
///
/// - U and sigma_y are sampled every n_s steps from the onset; with forward differences
///   dU/dt_s = (U_{s+1} - U_s)/(n_s dt), T is the time of the first sample whose dU/dt >= 0
///   (the end of the first release); T_sigma likewise from sigma_y.
/// - Delta U = U(t0) - U(t0 + T), Delta sigma_y = sigma_y(t0) - sigma_y(t0 + T_sigma),
///   Delta(U^2) = sum over samples before T of (dU/dt)^2 n_s dt, W_x over [t0, t0 + T].
/// - D_f, D_d, W_x (relax) over [t0, t_r]; K = max E_K over [t0, t_r] - K_D(t0), with the
///   E_K the gate uses (loading.gate_energy).
/// - If U has not rebounded when driving resumes, T ends at the resume.
/// - restart_artefact: the onset lies within restart_window steps of the previous resume and
///   Delta U <= 0 (docs/method.md section 8.2).
/// Its whole state is one trivially copyable struct, stored in checkpoints.
#include "host/run/Rows.hpp"
#include <cstdint>
#include <functional>
#include <type_traits>

namespace gavel::host {

struct AvalancheRecorderState {
  std::int64_t next_index = 0;
  std::int64_t last_resume_step = -1000000000; ///< step of the previous resume
  int active = 0;                              ///< an avalanche is being measured
  int duration_found = 0, duration_stress_found = 0;
  int reserved = 0; ///< the padding before `row`, named so that checkpoint bytes are deterministic
  CatalogRow row;   ///< the avalanche being measured
  // onset reference values
  kernels::Dissipation<double> dissipated0; ///< D_f, D_d [J]
  double work_x0 = 0, work_y0 = 0, residual0 = 0;
  // sampling every n_s steps
  double previous_energy = 0, previous_stress = 0, previous_time = 0, previous_work_x = 0;
  std::int64_t previous_sample_step = 0;
};
static_assert(std::is_trivially_copyable<AvalancheRecorderState>::value,
              "the recorder state is stored as bytes in checkpoints");

class AvalancheRecorder {
public:
  using RowSink = std::function<void(const CatalogRow&)>;

  AvalancheRecorder(std::int64_t sample_interval, std::int64_t restart_window)
      : _sample_interval(sample_interval)
      , _restart_window(restart_window) {}

  /// Consumes the next step (in step order); calls `sink` when an avalanche closes.
  void consume(const StepState& s, const RowSink& sink);

  /// SES variables observed right after the onset / the resume step of the current avalanche.
  void setOnsetObservables(double coordination, double coordination_mechanical, double rigidity,
                           double anisotropy);
  void setResumeObservables(double coordination, double rigidity, double anisotropy,
                            const RowSink& sink);

  bool active() const { return _s.active != 0; }
  std::int64_t count() const { return _s.next_index; }
  /// The closed avalanche waiting for its resume observables (if any) is emitted by
  /// setResumeObservables; pending() tells whether one waits.
  bool pending() const { return _pending; }

  const AvalancheRecorderState& state() const { return _s; }
  void restore(const AvalancheRecorderState& s) {
    _s = s;
    _pending = false;
  }

private:
  void sample(const StepState& s);
  void close(const StepState& s);

  std::int64_t _sample_interval;
  std::int64_t _restart_window;
  AvalancheRecorderState _s;
  bool _pending = false;
  CatalogRow _closed;
};

} // namespace gavel::host
