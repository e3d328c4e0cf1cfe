#include "host/run/AvalancheRecorder.hpp"

namespace gavel::host {

void AvalancheRecorder::consume(const StepState& s, const RowSink& sink) {
  if (_pending) { // resume observables never came (the caller did not stop): emit as is
    _pending = false;
    sink(_closed);
  }
  if (s.transition < 0 && !_s.active) {
    // onset: E_K first reached K_h at this step
    _s.active = 1;
    _s.duration_found = _s.duration_stress_found = 0;
    CatalogRow& r = _s.row;
    r = CatalogRow();
    r.index = _s.next_index;
    r.step0 = s.step;
    r.time0 = s.time;
    r.strain_y0 = s.strain_y;
    r.strain_x0 = s.strain_x;
    r.strain_v0 = s.strain_v;
    r.stress_y_minus = s.stress_y;
    r.stress_x0 = s.stress_x;
    r.kinetic_reference = s.kinetic_reference;
    r.kinetic_max = s.energy.kinetic_energy_gate;
    r.elastic_energy0 = s.energy.elastic_energy;
    r.kinetic_energy0 = s.energy.kinetic_energy_gate;
    _s.dissipated0 = s.dissipated;
    _s.work_x0 = s.work_x;
    _s.work_y0 = s.work_y;
    _s.residual0 = s.energy_residual;
    _s.previous_energy = s.energy.elastic_energy;
    _s.previous_stress = s.stress_y;
    _s.previous_time = s.time;
    _s.previous_work_x = s.work_x;
    _s.previous_sample_step = s.step;
    return;
  }
  if (!_s.active) return;
  CatalogRow& r = _s.row;
  if (s.energy.kinetic_energy_gate > r.kinetic_max) r.kinetic_max = s.energy.kinetic_energy_gate;
  if (s.step - _s.previous_sample_step == _sample_interval) sample(s);
  if (s.transition > 0) {
    close(s);
    _closed = _s.row;
    _pending = true;
  }
}

void AvalancheRecorder::sample(const StepState& s) {
  CatalogRow& r = _s.row;
  const double span = s.time - _s.previous_time;
  const double rate = (s.energy.elastic_energy - _s.previous_energy) / span;
  if (!_s.duration_found) {
    if (rate >= 0.0) { // the previous sample ends the first release
      _s.duration_found = 1;
      r.duration = _s.previous_time - r.time0;
      r.energy_drop = r.elastic_energy0 - _s.previous_energy;
      r.work_x = _s.previous_work_x - _s.work_x0;
    } else {
      r.energy_drop_squared += rate * rate * span;
    }
  }
  if (!_s.duration_stress_found && s.stress_y - _s.previous_stress >= 0.0) {
    _s.duration_stress_found = 1;
    r.duration_stress = _s.previous_time - r.time0;
    r.stress_y_plus = _s.previous_stress;
    r.stress_drop = r.stress_y_minus - _s.previous_stress;
  }
  _s.previous_energy = s.energy.elastic_energy;
  _s.previous_stress = s.stress_y;
  _s.previous_time = s.time;
  _s.previous_work_x = s.work_x;
  _s.previous_sample_step = s.step;
}

void AvalancheRecorder::close(const StepState& s) {
  CatalogRow& r = _s.row;
  if (!_s.duration_found) { // no rebound before the resume: the release lasts until t_r
    r.duration = _s.previous_time - r.time0;
    r.energy_drop = r.elastic_energy0 - _s.previous_energy;
    r.work_x = _s.previous_work_x - _s.work_x0;
  }
  if (!_s.duration_stress_found) {
    r.duration_stress = _s.previous_time - r.time0;
    r.stress_y_plus = _s.previous_stress;
    r.stress_drop = r.stress_y_minus - _s.previous_stress;
  }
  // sigma_y(t+) and the stress drop were taken in sample() at t0 + T_sigma, the first rebound of
  // sigma_y itself (docs/method.md section 8.3); sigma_y(t_r) is kept beside them
  r.stress_y_resume = s.stress_y;
  r.kinetic_peak = r.kinetic_max - r.kinetic_reference;
  r.dissipated = s.dissipated - _s.dissipated0;
  r.dissipation = r.dissipated.total();
  r.work_x_relax = s.work_x - _s.work_x0;
  r.work_y_relax = s.work_y - _s.work_y0;
  r.relaxation_time = s.time - r.time0;
  r.elastic_energy_resume = s.energy.elastic_energy;
  r.energy_residual = s.energy_residual - _s.residual0;
  r.step_resume = s.step;
  r.restart_artefact =
      (r.step0 - _s.last_resume_step <= _restart_window && r.energy_drop <= 0.0) ? 1 : 0;
  _s.last_resume_step = s.step;
  _s.next_index += 1;
  _s.active = 0;
}

void AvalancheRecorder::setOnsetObservables(double coordination, double coordination_mechanical,
                                            double rigidity, double anisotropy) {
  if (!_s.active) return;
  _s.row.coordination0 = coordination;
  _s.row.coordination_mechanical0 = coordination_mechanical;
  _s.row.rigidity_ratio0 = rigidity;
  _s.row.anisotropy0 = anisotropy;
}

void AvalancheRecorder::setResumeObservables(double coordination, double rigidity,
                                             double anisotropy, const RowSink& sink) {
  if (!_pending) return;
  _closed.coordination_resume = coordination;
  _closed.rigidity_ratio_resume = rigidity;
  _closed.anisotropy_resume = anisotropy;
  _pending = false;
  sink(_closed);
}

} // namespace gavel::host
