#pragma once
/// \file BiaxialRun.hpp
/// The deviatoric stage (docs/method.md sections 6 and 8): platens driven at the strain rate,
/// lateral walls servo-controlled at sigma_x (also while the driving is halted), the kinetic-energy
/// gate on the device, and on the host the catalog, time series, traces, snapshots, checkpoints.
#include "host/System.hpp"
#include "host/config/Config.hpp"
#include "host/run/AvalancheRecorder.hpp"
#include "host/run/Preparation.hpp"
#include "host/run/Progress.hpp"
#include "host/run/RunFile.hpp"
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <limits>
#include <memory>
#include <sstream>

namespace gavel::host {

struct RunLimits {
  std::int64_t stop_at_step = -1; ///< checkpoint and stop once this step is done (-1: none)
  /// checkpoint and stop before this time (steady clock), leaving room for the longest chunk
  /// and checkpoint seen so far
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  /// --until-strain: checkpoint and stop once eps_y reaches it while driving (a stop, not the
  /// end: a resume continues to loading.until_strain)
  double stop_strain = std::numeric_limits<double>::infinity();
};

/// The bound on the energy balance: max |R| / max |W| over the loading stage (R the residual,
/// W the boundary work). The presets stay below 1e-5 (run.ci.h5py checks the ci run against
/// 1e-3); a run beyond it (e.g. contact.friction >= 3: 3e-3 to 5e-2) is flagged in its log, in
/// the root attribute energy_residual_bound_exceeded and by gavel info (docs/runs.md).
constexpr double kEnergyResidualBound = 1e-3;

struct RunOutcome {
  bool finished = false;    ///< reached until_strain or max_avalanches
  bool interrupted = false; ///< stopped by a signal, stop_at_step or deadline, checkpoint written
  bool out_of_time = false; ///< stopped because the deadline (--max-wall-time) came near
  std::int64_t steps = 0, avalanches = 0; ///< step count at the end (all stages), catalog size
  std::int64_t steps_run = 0;             ///< loading steps taken by this invocation
  double strain_y = 0, energy_residual_relative = 0, servo_error_max = 0, servo_error_rms = 0;
  double energy_residual_max_relative = 0; ///< max |R| / max |W| (kEnergyResidualBound)
  double seconds = 0; ///< wall time of the loading steps of this invocation [s]
};

template <class ExecSpace>
class BiaxialRun {
public:
  using SystemType = System<ExecSpace>;

  BiaxialRun(const Config& config, SystemType& system, RunFile& file, Progress& progress)
      : _config(config)
      , _system(system)
      , _file(file)
      , _progress(progress)
      , _recorder(config.output.relaxation_interval, config.loading.restart_window)
      , _snapshot_strains(config.snapshotStrains()) {}

  /// Sets the walls, gate and references at the start of the deviatoric stage: the reference
  /// state of docs/method.md section 5.5, step 4.
  void begin() {
    auto& c = _system.control();
    const auto& k = c.kinematics;
    _d = DriverState();
    _d.reference_width = k.wall_position[kernels::kRight] - k.wall_position[kernels::kLeft];
    _d.reference_height = k.wall_position[kernels::kTop] - k.wall_position[kernels::kBottom];
    _d.reference_area = _d.reference_width * _d.reference_height;
    _d.solid_area = _system.observe().solid_area;
    const double sx = _config.loading.confining_stress;
    c.wall_mode[kernels::kLeft] = c.wall_mode[kernels::kRight] =
        static_cast<int>(kernels::WallMode::Servo);
    c.wall_target_stress[kernels::kLeft] = c.wall_target_stress[kernels::kRight] = sx;
    c.wall_mode[kernels::kBottom] = c.wall_mode[kernels::kTop] =
        static_cast<int>(kernels::WallMode::Platen);
    c.platen_speed = 0.5 * _config.loading.strain_rate * _d.reference_height;
    c.servo_relaxation = _config.loading.servo_gain;
    c.servo_cap = _config.loading.servo_cap;
    c.servo_search = _config.loading.servo_search;
    c.servo_reference_overlap =
        sx / _config.contact.normal_stiffness * 2.0 * _config.sample.mean_radius;
    c.gate_enabled = 1;
    c.gate_network = _config.loading.gate_energy == "network" ? 1 : 0;
    c.driving = 1;
    c.stop_on_gate = 1;
    c.strain_rate = _config.loading.strain_rate;
    c.particle_count = static_cast<double>(_config.sample.particles);
    double mass = 0;
    for (double m : _system.hostParticles().mass) mass += m;
    c.mean_mass = mass / _config.sample.particles;
    c.halt_factor = _config.loading.halt_factor;
    c.resume_factor = _config.loading.resume_factor;
    // reference state: energies and work from zero, time and steps from zero
    for (auto& w : c.work) w = kernels::CompensatedSum();
    c.dissipated = kernels::Dissipation<kernels::CompensatedSum>();
    c.have_previous_force = 0;
    c.step = 0;
    c.time = kernels::CompensatedSum();
    c.servo_cap_hits = 0;
    c.gate_transitions = 0;
    _system.setDamping({_config.damping.alpha, _config.damping.alpha});
    _system.pushControl();
    _reference_pending = true;
  }

  /// Continues from a checkpoint (a finished run continues when until_strain was raised).
  void resume(const Checkpoint& checkpoint) {
    _system.restoreState(checkpoint.system);
    _recorder.restore(checkpoint.recorder);
    _d = checkpoint.driver;
    _d.finished = 0;
    _trace_buffer.assign(checkpoint.trace_buffer.begin(), checkpoint.trace_buffer.end());
    // the strains up to the last snapshot kept (RunFile::truncateTo) are done
    _last_snapshot_strain = _d.snapshots > 0 ? _file.snapshotStrain(_d.snapshots - 1)
                                             : -std::numeric_limits<double>::infinity();
    // a checkpoint from the start of loading precedes the first step, which sets U_0 and E_K0
    _reference_pending = checkpoint.driver.seen_any == 0;
  }

  RunOutcome run(const RunLimits& limits) {
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t first_step = _system.control().step;
    auto last_flush = start, last_checkpoint = start;
    RunOutcome out;
    const std::int64_t ts = _config.output.timeseries_interval;
    auto sink = [this](const kernels::StepRecord* rows, std::size_t count) {
      for (std::size_t i = 0; i < count; ++i) consume(rows[i]);
    };
    // the longest chunk and checkpoint so far: what must still fit before the deadline
    double chunk_seconds_max = 0, checkpoint_seconds_max = 0;
    // the prepared sample is resumable from the first step of loading on
    if (!_d.seen_any) {
      checkpoint();
      checkpoint_seconds_max =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    for (;;) {
      if (finishedCondition()) {
        _d.finished = 1;
        out.finished = true;
        break;
      }
      if (g_stop_requested ||
          (limits.stop_at_step >= 0 && _system.control().step >= limits.stop_at_step) ||
          (_d.seen_any && _d.last.driving && _d.last.strain_y >= limits.stop_strain)) {
        out.interrupted = true;
        break;
      }
      const auto chunk_start = std::chrono::steady_clock::now();
      if (limits.deadline != std::chrono::steady_clock::time_point::max() &&
          chunk_start + seconds(2.0 * (chunk_seconds_max + checkpoint_seconds_max) + 1.0) >=
              limits.deadline) {
        out.interrupted = out.out_of_time = true;
        break;
      }
      // the next chunk ends on a time-series row step (n % ts == 0) or at a gate transition
      const std::int64_t next = _system.control().step;
      std::int64_t row_step = ((next + ts - 1) / ts) * ts;
      std::int64_t chunk = row_step - next + 1;
      if (limits.stop_at_step >= 0) chunk = std::min(chunk, limits.stop_at_step - next);
      const auto result = _system.advance(chunk, sink);
      afterChunk(result);
      // a new run that replaces a file (--overwrite) takes its name with this checkpoint, once
      // it has run a time-series interval of loading steps
      if (_file.isPartial() && _system.control().step >= _config.output.timeseries_interval)
        checkpoint();
      const auto now = std::chrono::steady_clock::now();
      chunk_seconds_max =
          std::max(chunk_seconds_max, std::chrono::duration<double>(now - chunk_start).count());
      if (std::chrono::duration<double>(now - last_flush).count() > _config.output.flush_interval) {
        _file.flush();
        last_flush = now;
      }
      if (std::chrono::duration<double>(now - last_checkpoint).count() >
          _config.output.checkpoint_interval) {
        checkpoint();
        last_checkpoint = std::chrono::steady_clock::now();
        checkpoint_seconds_max = std::max(
            checkpoint_seconds_max, std::chrono::duration<double>(last_checkpoint - now).count());
      }
      showProgress(std::min(_config.loading.until_strain, limits.stop_strain));
    }
    checkpoint();
    // a run that replaces a file and stops as asked before its first time-series interval
    // (--stop-at-step 0, --max-wall-time, a signal) takes the name now: its checkpoint is the
    // run the user asked for, and a resume of the name must continue it, not the old run
    _file.promote();
    writeSummary();
    _progress.clear();
    out.steps = _system.control().step;
    out.steps_run = out.steps - first_step;
    out.avalanches = _recorder.count();
    out.strain_y = _d.last.strain_y;
    out.energy_residual_relative =
        _d.work_total_max > 0 ? _d.last.energy_residual / _d.work_total_max : 0.0;
    out.energy_residual_max_relative =
        _d.work_total_max > 0 ? _d.residual_max / _d.work_total_max : 0.0;
    out.servo_error_max = _d.servo_error_max;
    out.servo_error_rms =
        _d.servo_error_samples > 0 ? std::sqrt(_d.servo_error_sum2 / _d.servo_error_samples) : 0.0;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }

  const DriverState& driverState() const { return _d; }

private:
  static std::chrono::steady_clock::duration seconds(double s) {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(s));
  }

  bool finishedCondition() const {
    if (_d.seen_any && _d.last.driving && _d.last.strain_y >= _config.loading.until_strain)
      return true;
    if (_config.loading.max_avalanches > 0 && _recorder.count() >= _config.loading.max_avalanches &&
        !_recorder.active())
      return true;
    return _d.finished != 0;
  }

  StepState derive(const kernels::StepRecord& r) const {
    StepState s;
    s.step = r.step;
    s.time = r.time;
    s.dt = r.dt;
    const double lx = r.wall_position[kernels::kRight] - r.wall_position[kernels::kLeft];
    const double ly = r.wall_position[kernels::kTop] - r.wall_position[kernels::kBottom];
    s.strain_x = (_d.reference_width - lx) / _d.reference_width;
    s.strain_y = (_d.reference_height - ly) / _d.reference_height;
    s.strain_v = 1.0 - lx * ly / _d.reference_area;
    s.stress_x = (r.wall_force[kernels::kLeft] + r.wall_force[kernels::kRight]) / (2.0 * ly);
    s.stress_y = (r.wall_force[kernels::kBottom] + r.wall_force[kernels::kTop]) / (2.0 * lx);
    s.porosity = 1.0 - _d.solid_area / (lx * ly);
    s.energy = r.energy;
    s.dissipated = r.dissipated;
    s.work_x = r.work[kernels::kLeft] + r.work[kernels::kRight];
    s.work_y = r.work[kernels::kBottom] + r.work[kernels::kTop];
    // R = W - (dU + D_f + D_d + dE_K), summed in this order
    double change = r.energy.elastic_energy - _d.elastic_energy0;
    for (int k = 0; k < kernels::kDissipationChannels; ++k) change += s.dissipated[k];
    change += r.energy.kinetic_energy_onstep - _d.kinetic_energy0;
    s.energy_residual = (s.work_x + s.work_y) - change;
    s.kinetic_reference = r.kinetic_reference;
    s.driving = r.driving;
    s.transition = r.transition;
    return s;
  }

  void consume(const kernels::StepRecord& r) {
    if (_reference_pending) {
      _d.elastic_energy0 = r.energy.elastic_energy;
      _d.kinetic_energy0 = r.energy.kinetic_energy_onstep;
      _reference_pending = false;
    }
    const StepState s = derive(r);
    _d.last = s;
    _d.seen_any = 1;
    // the catalog
    const bool onset = s.transition < 0;
    _recorder.consume(s, [this](const CatalogRow& row) { _file.appendCatalog(row); });
    // the time series: every timeseries_interval steps while driving, every
    // timeseries_relaxation_interval while halted, and at every gate transition
    const std::int64_t interval = s.driving && !onset
                                      ? _config.output.timeseries_interval
                                      : _config.output.timeseries_relaxation_interval;
    if (s.step % interval == 0 || s.transition != 0) {
      TimeseriesRow row;
      row.state = s;
      _pending_rows.push_back(row);
    }
    // traces: a rolling buffer of the last trace_before steps, written out around traced ones
    if (s.step % _config.output.trace_stride == 0 || s.transition != 0) {
      TraceRow t;
      t.step = s.step;
      t.time = s.time;
      t.kinetic_energy = s.energy.kinetic_energy;
      t.kinetic_energy_gate = s.energy.kinetic_energy_gate;
      t.elastic_energy = s.energy.elastic_energy;
      t.dissipated = s.dissipated;
      t.work_x = s.work_x;
      t.work_y = s.work_y;
      t.stress_y = s.stress_y;
      t.strain_y = s.strain_y;
      t.kinetic_reference = s.kinetic_reference;
      t.driving = s.driving;
      if (onset && traced(_recorder.state().row.index)) {
        _trace_buffer.push_back(t);
        _file.beginTrace(_recorder.state().row.index,
                         std::vector<TraceRow>(_trace_buffer.begin(), _trace_buffer.end()));
        _trace_buffer.clear();
      } else if (_file.traceOpen()) {
        _file.appendTrace(t);
        if (s.transition > 0) _file.endTrace();
      } else {
        _trace_buffer.push_back(t);
        const auto keep =
            static_cast<std::size_t>(_config.output.trace_before / _config.output.trace_stride + 1);
        while (_trace_buffer.size() > keep) _trace_buffer.pop_front();
      }
    }
    // servo error while driving, energy balance
    if (s.driving && s.step > 0) {
      const double target = _config.loading.confining_stress;
      const double e = std::fabs(s.stress_x - target) / target;
      _d.servo_error_max = std::max(_d.servo_error_max, e);
      _d.servo_error_sum2 += e * e;
      _d.servo_error_samples += 1;
    }
    _d.work_total_max = std::max(_d.work_total_max, std::fabs(s.work_x + s.work_y));
    _d.residual_max = std::max(_d.residual_max, std::fabs(s.energy_residual));
  }

  bool traced(std::int64_t index) const {
    for (auto k : _config.output.traces)
      if (k == index) return true;
    return false;
  }

  void afterChunk(const AdvanceResult& result) {
    const bool gate = (result.stop_reason & kernels::kStopGate) != 0;
    const bool row_observed =
        !_pending_rows.empty() && _pending_rows.back().state.step == _d.last.step;
    if (gate || row_observed) {
      const auto begin = std::chrono::steady_clock::now();
      const Observables o = _system.observe();
      SampleGroup::addHostSeconds(
          SampleGroup::kObservables,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
      if (row_observed) {
        auto& row = _pending_rows.back();
        row.coordination = o.coordination;
        row.coordination_mechanical = o.coordination_mechanical;
        row.rigidity_ratio = o.rigidity_ratio;
        row.anisotropy = o.anisotropy_signed;
      }
      if (gate && _d.last.transition < 0)
        _recorder.setOnsetObservables(o.coordination, o.coordination_mechanical, o.rigidity_ratio,
                                      o.anisotropy_signed);
      if (gate && _d.last.transition > 0)
        _recorder.setResumeObservables(o.coordination, o.rigidity_ratio, o.anisotropy_signed,
                                       [this](const CatalogRow& row) { _file.appendCatalog(row); });
    }
    for (const auto& row : _pending_rows) _file.appendTimeseries(row);
    _pending_rows.clear();
    takeSnapshot();
  }

  /// A snapshot (/snapshots/<k>) for the next strain of Config::snapshotStrains() not yet
  /// taken, once eps_y has reached it. Only on a time-series row step (every multiple of
  /// output.timeseries_interval ends a chunk, see run()) while the platens drive, or at the
  /// step at which the run finishes: other chunk ends (gate transitions, --stop-at-step) would
  /// depend on where a run was stopped and resumed, these steps do not. Several strains reached
  /// at one step share its snapshot (attribute target_strain: the largest of them).
  void takeSnapshot() {
    if (!_d.seen_any || !_d.last.driving) return;
    const bool row_step = _d.last.step % _config.output.timeseries_interval == 0;
    if (!row_step && !finishedCondition()) return;
    double target = std::numeric_limits<double>::quiet_NaN();
    for (const double strain : _snapshot_strains)
      if (strain > _last_snapshot_strain && _d.last.strain_y >= strain) target = strain;
    if (std::isnan(target)) return;
    _file.writeSnapshot(_d.snapshots, _d.last.strain_y, target, _d.last.step,
                        _system.hostParticles(), _system.captureState());
    _d.snapshots += 1;
    _last_snapshot_strain = _d.last.strain_y;
  }

  void checkpoint() {
    Checkpoint c;
    c.system = _system.captureState();
    c.recorder = _recorder.state();
    c.driver = _d;
    c.trace_buffer.assign(_trace_buffer.begin(), _trace_buffer.end());
    _file.writeCheckpoint(c);
  }

  void writeSummary() {
    _file.writeSummary("steps", _system.control().step);
    _file.writeSummary("avalanches", _recorder.count());
    _file.writeSummary("final_strain_y", _d.last.strain_y);
    _file.writeSummary("energy_residual", _d.last.energy_residual);
    _file.writeSummary("energy_residual_relative",
                       _d.work_total_max > 0 ? _d.last.energy_residual / _d.work_total_max : 0.0);
    const double residual_max_relative =
        _d.work_total_max > 0 ? _d.residual_max / _d.work_total_max : 0.0;
    _file.writeSummary("energy_residual_max_relative", residual_max_relative);
    _file.writeSummary("energy_residual_bound", kEnergyResidualBound);
    _file.writeSummary("energy_residual_bound_exceeded",
                       static_cast<std::int64_t>(residual_max_relative > kEnergyResidualBound));
    _file.writeSummary("servo_error_max", _d.servo_error_max);
    _file.writeSummary(
        "servo_error_rms",
        _d.servo_error_samples > 0 ? std::sqrt(_d.servo_error_sum2 / _d.servo_error_samples) : 0.0);
    _file.writeSummary("servo_cap_hits", _system.control().servo_cap_hits);
    _file.writeSummary("neighbor_rebuilds", _system.rebuilds());
    _file.writeSummary("finished", static_cast<std::int64_t>(_d.finished));
    _file.flush();
  }

  /// \param end the strain this invocation stops at: loading.until_strain or --until-strain
  void showProgress(double end) {
    std::ostringstream detail;
    detail.precision(4);
    detail << "eps_y " << std::fixed << _d.last.strain_y << " / " << end << " | avalanches "
           << _recorder.count() << (_d.last.driving ? "" : " (relaxing)");
    _progress.status("loading", detail.str(), static_cast<long long>(_system.control().step),
                     _d.last.strain_y / end, _d.last.strain_y,
                     static_cast<long long>(_recorder.count()));
  }

  const Config& _config;
  SystemType& _system;
  RunFile& _file;
  Progress& _progress;
  AvalancheRecorder _recorder;
  std::vector<double> _snapshot_strains; ///< Config::snapshotStrains() [1]
  DriverState _d;
  bool _reference_pending = false;
  /// eps_y of the last snapshot written [1]; the schedule's strains up to it are done
  double _last_snapshot_strain = -std::numeric_limits<double>::infinity();
  std::vector<TimeseriesRow> _pending_rows;
  std::deque<TraceRow> _trace_buffer;
};

} // namespace gavel::host
