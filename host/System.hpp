#pragma once
/// \file System.hpp
/// The host side of one DEM system on one backend: orders the kernels over its DeviceState
/// (rebuild, steps in batches, controller), reads the per-step records back in batches and
/// turns device flags into errors. The state lives in DeviceState.hpp, the checkpoint codec in
/// SystemState.hpp, the observables' finish in Observables.hpp; the kernels in kernels/.
#include "core/Error.hpp"
#include "host/DeviceState.hpp"
#include "host/Observables.hpp"
#include "host/SampleGroup.hpp"
#include "host/SystemState.hpp"
#include "kernels/Control.hpp"
#include "kernels/FrictionChange.hpp"
#include "kernels/NeighborList.hpp"
#include "kernels/Observables.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/Rescale.hpp"
#include "kernels/ResidentStep.hpp"
#include "kernels/StepKernel.hpp"
#include <Kokkos_Core.hpp>
#ifdef KOKKOS_ENABLE_CUDA
#include <cuda_runtime_api.h>
#endif
#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace gavel::host {

/// How a batch of steps is launched; both give the same bits.
enum class StepPath {
  Launches, ///< per step the passes (StepKernels::launch), then the controller
  Resident, ///< one launch per batch, one team per sample (kernels/ResidentStep.hpp)
  Auto      ///< chooseStepPath's choice for the backend and N
};

/// What StepPath::Auto runs on ExecSpace for `particles` disks (the one owner of the rule;
/// docs/benchmarks.md has the measurements behind it):
/// - Serial: the resident step. Its one thread does the launches' work (one segment of the
///   fused step) without their per-step launch and host controller call: as fast at N = 1593,
///   5 to 37 % faster at N = 200 on the CPU machine.
/// - OpenMP: the launches, which spread a step over every thread (the resident step is one).
/// - Cuda (any device memory space): the launches. On one team per sample the resident step is
///   slower at the paper's N (an H100: 3.7 times at N = 1593, 13 times at 6374); on the chosen
///   teams (run.resident_teams = 0) it is 18 and 15 % faster than the launches at N = 1593 and
///   6374 on an H200 (5.76e4 and 5.39e4 loading steps/s), but it needs every team on the card at
///   once, which a shared card may not give (the batch then waits, gives up and System throws).
template <class ExecSpace>
StepPath chooseStepPath(StepPath requested, [[maybe_unused]] std::int64_t particles) {
  if (requested != StepPath::Auto) return requested;
#ifdef KOKKOS_ENABLE_SERIAL
  if constexpr (std::is_same_v<ExecSpace, Kokkos::Serial>) return StepPath::Resident;
#endif
  return StepPath::Launches;
}

/// How the contacts of a step are evaluated; all give the same bits.
enum class StepLayout {
  Pairs, ///< each pair once, results through memory (two passes, or fused on the host)
  Rows   ///< each particle its own full row, every contact twice (kernels/RowPass.hpp)
};

struct SystemParameters {
  kernels::LinearContactParameters contact; ///< k_n, k_t, mu, k_n^bw
  kernels::DampingParameters damping;       ///< local damping alpha
  double skin = 2.0e-4;       ///< Verlet skin s [m] (docs/method.md section 10.2 default)
  int neighbor_capacity = 16; ///< initial slots per row [1]
  bool reorder = true;        ///< sort particles into cell order at rebuilds
  int batch_steps = 1000;     ///< steps between host synchronisations [1]
  /// Host backends: segments of the fused step (kernels/Wavefront.hpp). 0: one per thread
  /// (two passes when a thread would get fewer than 8 blocks); -1: always two passes. The
  /// trajectory has the same bits for every choice. Ignored on CUDA (two passes).
  int wavefront_segments = 0;
  /// Launches per step or one resident launch per batch (Auto: chooseStepPath). The resident
  /// path on a host backend is one thread walking the fused step as one segment
  /// (wavefront_segments is then ignored).
  StepPath step_path = StepPath::Launches;
  /// Teams per sample on the resident path (kernels/ResidentStep.hpp), run.resident_teams: 0
  /// chooses (System::residentTeams), 1 or more is taken as given. On Cuda at most one per SM
  /// (they must all run at once); on the host backends and in a SampleGroup only 1.
  int resident_teams = 0;
  /// The layout of the launches path (the resident path evaluates pairs). Rows: one pass per
  /// step, no fused step on the host (wavefront_segments is then ignored). Not yet a
  /// configuration key: the benchmark (bench/step) sets it, to measure one against the other.
  StepLayout layout = StepLayout::Pairs;
};

struct AdvanceResult {
  std::int64_t steps = 0; ///< steps done
  int stop_reason = 0; ///< kernels::StopReason bits of the stop that ended the call (0: all done)
};

using RecordSink = std::function<void(const kernels::StepRecord*, std::size_t)>;

template <class ExecSpace>
class System {
public:
  using execution_space = ExecSpace;
  using memory_space = typename ExecSpace::memory_space;
  using Launch = kernels::StepLaunch<ExecSpace>;

  System(const ExecSpace& space, const SystemParameters& parameters, const HostParticles& init)
      : _space(space)
      , _parameters(parameters) {
    const int n = static_cast<int>(init.size());
    if (parameters.layout == StepLayout::Rows) {
      if (parameters.step_path == StepPath::Resident)
        throw Error("gavel::System: the row layout (StepLayout::Rows) runs on the launches path "
                    "only, got the resident step path");
      _parameters.step_path = StepPath::Launches;
    } else {
      _parameters.step_path = chooseStepPath<ExecSpace>(parameters.step_path, n);
    }
    if (n < 1) throw Error("gavel::System: at least one particle is needed, got 0");
    _multiprocessors = multiprocessors();
    checkResidentTeams(parameters.resident_teams);
    _state = DeviceState<ExecSpace>(n, parameters.batch_steps);
    _arrivals = Kokkos::View<unsigned long long*, memory_space>(
        Kokkos::view_alloc(std::string("gavel::System::arrivals"), _space), 2);
    _arrivals_host = Kokkos::create_mirror_view(_arrivals);
    if (std::getenv("GAVEL_RESIDENT_CYCLES") != nullptr)
      _cycles = Kokkos::View<unsigned long long*, memory_space>(
          Kokkos::view_alloc(std::string("gavel::System::cycles"), _space),
          kernels::kResidentPhases + _state.blocks + kMaxTimedTeams);
    _state.list.skin = _state.old_list.skin = parameters.skin;
    setParticles(init);
  }

  /// With GAVEL_RESIDENT_CYCLES set (a benchmark's diagnostic, docs/benchmarks.md), prints the
  /// resident batches' clock cycles per step by phase (kernels/ResidentStep.hpp PhaseClock).
  ~System() {
    if (_cycles.extent(0) == 0) return;
    try {
      auto c = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _cycles);
      const double steps = static_cast<double>(c(kernels::kPhaseSteps));
      if (steps <= 0) return;
      unsigned long long any = 0;
      for (int k = 0; k < kernels::kPhaseSteps; ++k) any += c(k);
      if (any == 0) { // no clock on the host backends
        std::fprintf(stderr, "gavel: resident step: no clock cycles on %s\n", ExecSpace::name());
        return;
      }
      const char* names[] = {"pairs",          "pairs wait", "particles",      "particles wait",
                             "controller sum", "controller", "controller wait"};
      static_assert(sizeof(names) / sizeof(names[0]) == kernels::kPhaseSteps);
      std::ostringstream line;
      line << "gavel: resident step, first team, clock cycles per step over " << steps << " steps ("
           << _last_teams << " teams):";
      for (int k = 0; k < kernels::kPhaseSteps; ++k)
        line << " " << names[k] << " " << static_cast<double>(c(k)) / steps;
      const std::size_t blocks_end = kernels::kResidentPhases + _state.blocks;
      line << "; particle blocks (the first thread of the team that ran each):";
      for (std::size_t m = kernels::kResidentPhases; m < blocks_end; ++m)
        if (c(m) > 0)
          line << " " << (m - kernels::kResidentPhases) << ":" << static_cast<double>(c(m)) / steps;
      line << "; pair blocks per team:";
      for (std::size_t m = blocks_end; m < c.extent(0); ++m)
        if (c(m) > 0) line << " " << (m - blocks_end) << ":" << static_cast<double>(c(m)) / steps;
      std::fprintf(stderr, "%s\n", line.str().c_str());
    } catch (...) {
    }
  }
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  int size() const { return _state.size(); }
  const ExecSpace& space() const { return _space; }
  const SystemParameters& parameters() const { return _parameters; }
  const kernels::ParticleState<memory_space>& particles() const { return _state.particles; }
  const kernels::NeighborList<memory_space>& neighbors() const { return _state.list; }
  /// The fused step's plan (segments == 0: two passes), rebuilt with the half list.
  const kernels::WavefrontPlan<memory_space>& wavefront() const { return _state.plan; }
  std::int64_t rebuilds() const { return _rebuilds; }

  /// The controller state as last synchronised; modify it, then call pushControl().
  kernels::ControlState& control() { return _state.control_host(); }
  const kernels::ControlState& control() const { return _state.control_host(); }
  void pushControl() {
    Kokkos::deep_copy(_space, _state.control, _state.control_host);
    _space.fence();
  }

  void setTimestep(double dt) {
    if (!(dt > 0.0) || !std::isfinite(dt))
      throw Error("gavel::System: timestep must be positive and finite, got " + std::to_string(dt));
    control().kinematics.dt = dt;
    pushControl();
  }

  void setWalls(double x_left, double x_right, double y_bottom, double y_top) {
    auto& k = control().kinematics;
    k.wall_position[kernels::kLeft] = x_left;
    k.wall_position[kernels::kRight] = x_right;
    k.wall_position[kernels::kBottom] = y_bottom;
    k.wall_position[kernels::kTop] = y_top;
    control().wall_stiffness = _parameters.contact.wall_stiffness;
    pushControl();
  }

  /// Replaces the particle state (positions, radii, masses; velocities, spins and IDs where
  /// given, else zero and the index) and rebuilds the lists; forces and tangential history are
  /// cleared.
  void setParticles(const HostParticles& p) {
    const int n = size();
    if (static_cast<int>(p.size()) != n)
      throw Error("gavel::System: " + std::to_string(p.size()) + " particles given, expected " +
                  std::to_string(n));
    HostParticles full = p;
    if (full.vx.empty()) full.vx.assign(n, 0.0);
    if (full.vy.empty()) full.vy.assign(n, 0.0);
    if (full.omega.empty()) full.omega.assign(n, 0.0);
    full.fx.assign(n, 0.0);
    full.fy.assign(n, 0.0);
    full.torque.assign(n, 0.0);
    full.id.resize(n);
    std::vector<char> seen(n, 0);
    double radius_sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const int id = p.id.empty() ? i : p.id[i];
      if (id < 0 || id >= n || seen[id])
        throw Error("gavel::System: particle IDs must be a permutation of 0.." +
                    std::to_string(n - 1) + ", got " + std::to_string(id) + " at index " +
                    std::to_string(i));
      seen[id] = 1;
      if (!(p.radius[i] > 0.0) || !(p.mass[i] > 0.0) || !(p.inertia[i] > 0.0))
        throw Error("gavel::System: particle " + std::to_string(id) +
                    " needs positive radius, mass and inertia");
      full.id[i] = id;
      radius_sum += p.radius[i];
    }
    _mean_diameter = 2.0 * radius_sum / n;
    _state.setParticles(full);
    _state.list = kernels::NeighborList<memory_space>();
    _state.old_list = kernels::NeighborList<memory_space>();
    _state.list.skin = _state.old_list.skin = _parameters.skin;
    rebuildNeighbors();
  }

  /// Copies the current state to the host, in memory order.
  HostParticles hostParticles() const { return _state.hostParticles(); }

  /// Cell list, optional reordering, Verlet rows (growing them until every row fits), history
  /// transfer by partner ID, reference positions reset.
  void rebuildNeighbors(bool allow_reorder = true) {
    const int n = size();
    auto& st = _state;
    const auto& k = control().kinematics;
    const double r_max = kernels::maxRadius(_space, st.particles);
    double x_lo = k.wall_position[kernels::kLeft], x_hi = k.wall_position[kernels::kRight];
    double y_lo = k.wall_position[kernels::kBottom], y_hi = k.wall_position[kernels::kTop];
    if (!(x_hi > x_lo) || !(y_hi > y_lo)) { // walls not set yet: cover the particles
      auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), st.particles.position);
      x_lo = y_lo = 1e300;
      x_hi = y_hi = -1e300;
      for (int i = 0; i < n; ++i) {
        x_lo = std::min(x_lo, pos(i, 0));
        x_hi = std::max(x_hi, pos(i, 0));
        y_lo = std::min(y_lo, pos(i, 1));
        y_hi = std::max(y_hi, pos(i, 1));
      }
    }
    const double cell = 2.0 * r_max + _parameters.skin;
    const auto grid = kernels::CellGrid::cover(x_lo, x_hi, y_lo, y_hi, cell);
    kernels::buildCellList(_space, st.particles, grid, st.cells);
    const bool reorder = allow_reorder && _parameters.reorder;
    if (reorder) {
      kernels::reorderParticles(_space, st.cells, st.particles, st.scratch, st.old_index);
      kernels::fillIdentity(_space, st.cells.cell_particles, n, "gavel::System::identityCells");
    } else {
      kernels::fillIdentity(_space, st.old_index, n, "gavel::System::identityIndex");
    }
    std::swap(st.list, st.old_list);
    int capacity =
        std::max(st.list.capacity, std::max(st.old_list.capacity, _parameters.neighbor_capacity));
    for (;;) {
      if (st.list.capacity != capacity || st.list.size() != n) st.list.allocate(n, capacity);
      st.list.skin = _parameters.skin;
      const int needed = kernels::buildVerletRows(_space, st.particles, st.cells, st.list);
      if (needed <= capacity) break;
      capacity = ((needed + 3) / 4) * 4 + 4; // grow with headroom, then build again
    }
    kernels::transferHistory(_space, st.old_list, st.old_index, st.list);
    buildPairs();
    kernels::resetReference(_space, st.particles);
    control().rebuild_distance = 0.5 * _parameters.skin;
    control().max_displacement = 0.0;
    pushControl();
    ++_rebuilds;
  }

  /// In a SampleGroup: whether this sample's batches cap the others' in a shared launch
  /// (host/SampleGroup.hpp; the preparation's short batches). No effect outside a group, and
  /// none on the trajectory.
  void setGroupPace(bool pace) { _group_pace = pace; }

  /// Advances up to `steps` steps in batches. Stops early after a gate transition when
  /// control().stop_on_gate is set. Every step's record goes to `sink` (may be empty).
  AdvanceResult advance(std::int64_t steps, const RecordSink& sink = RecordSink()) {
    AdvanceResult result;
    auto& st = _state;
    // in a group, the host work between batches by phase (SampleGroup::addHostSeconds)
    using Clock = std::chrono::steady_clock;
    const bool timed = SampleGroup::member();
    auto mark = timed ? Clock::now() : Clock::time_point();
    const auto phase = [&](SampleGroup::Phase p) {
      if (!timed) return;
      const auto now = Clock::now();
      SampleGroup::addHostSeconds(p, std::chrono::duration<double>(now - mark).count());
      mark = now;
    };
    while (result.steps < steps) {
      const std::int64_t batch = std::min<std::int64_t>(steps - result.steps, st.records.extent(0));
      auto& c = control();
      c.batch_base = c.step;
      c.kinematics.stop = 0;
      c.stop_reason = 0;
      pushControl();
      const kernels::StepKernels<ExecSpace, memory_space> step = makeStepKernels();
      kernels::ControlFunctor<ExecSpace, memory_space> controller{st.control, st.block_tally,
                                                                  st.records, st.errors, st.blocks};
      int teams = 1;
      if (_parameters.step_path == StepPath::Resident) {
        teams = residentTeams(step);
        _last_teams = teams;
        const kernels::ResidentStep<ExecSpace, memory_space> resident{step,  controller, batch,
                                                                      teams, _arrivals,  _cycles};
        if (SampleGroup::member()) {
          phase(SampleGroup::kControlUp);
          SampleGroup::active()->launch(resident, _space, _group_pace); // one for the group
          if (timed) mark = Clock::now();                               // the wait is not host work
        } else {
          resident.launch(_space);
        }
      } else {
        const auto control_policy = kernels::stepPolicy<decltype(controller)>(_space, 1);
        constexpr bool host_controller =
            Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible;
        for (std::int64_t s = 0; s < batch; ++s) {
          step.launch(_space, static_cast<int>(s & 1));
          if constexpr (host_controller) {
            _space.fence();
            controller.runOnHost();
          } else {
            Kokkos::parallel_for("gavel::Controller", control_policy, controller);
          }
        }
      }
      Kokkos::deep_copy(_space, st.control_host, st.control);
      if (teams > 1) Kokkos::deep_copy(_space, _arrivals_host, _arrivals);
      _space.fence();
      if (teams > 1 && _arrivals_host(1) != 0)
        throw Error("gavel::System: the resident step's " + std::to_string(teams) +
                    " teams (run.resident_teams) did not all run on the card at once: a team "
                    "waited seconds at a barrier for the others (does another process use the "
                    "card?); run with run.resident_teams = 1 or run.step_kernel = \"launches\"");
      phase(SampleGroup::kControlDown);
      const std::int64_t done = c.step - c.batch_base;
      if (step.by_rows) {
        // the row step wrote the other buffers at odd steps: after an odd number they are current
        if (done % 2 == 1) {
          std::swap(st.particles.position, st.scratch.position);
          std::swap(st.particles.velocity, st.scratch.velocity);
          std::swap(st.particles.angular_velocity, st.scratch.angular_velocity);
        }
        if (done > 0) kernels::loadPairHistory(_space, st.list); // F_t was kept in the rows
      } else if (done > 0) {
        kernels::syncSlotHistory(_space, st.list); // the rows' F_t, for everything else
      }
      phase(SampleGroup::kHistorySync);
      if (sink && done > 0) {
        auto rows = Kokkos::subview(st.records, std::pair<std::int64_t, std::int64_t>(0, done));
        auto rows_host =
            Kokkos::subview(st.records_host, std::pair<std::int64_t, std::int64_t>(0, done));
        Kokkos::deep_copy(rows_host, rows);
        phase(SampleGroup::kRecordsCopy);
        sink(st.records_host.data(), static_cast<std::size_t>(done));
        phase(SampleGroup::kRecordsProcessing);
      }
      result.steps += done;
      const int reason = c.stop_reason;
      if (reason & kernels::kStopError) throwKernelError();
      if (reason & kernels::kStopRebuild) {
        rebuildNeighbors();
        phase(SampleGroup::kRebuild);
      }
      if (reason & kernels::kStopGate) {
        result.stop_reason = reason;
        break;
      }
    }
    return result;
  }

  /// Multiplies every radius by `factor` (mass by factor^2, inertia by factor^4: constant density).
  void scaleRadii(double factor) {
    kernels::scaleRadii(_space, _state.particles, factor);
    _space.fence();
    _mean_diameter *= factor;
  }

  /// Scales every position, radius, wall position and stored F_t by `factor` and the masses to
  /// keep the density (docs/method.md section 5.5 step 2): stresses and porosity are unchanged.
  void scaleGeometry(double factor, double mass_factor) {
    kernels::scaleGeometry(_space, _state.particles, _state.list, factor, mass_factor);
    kernels::loadPairHistory(_space, _state.list);
    _space.fence();
    _mean_diameter *= factor;
    auto& k = control().kinematics;
    for (double& p : k.wall_position) p *= factor;
    pushControl();
  }

  /// Changes the local damping coefficients (e.g. from the preparation's to the loading's).
  void setDamping(const kernels::DampingParameters& damping) { _parameters.damping = damping; }

  /// Sets the translational velocities [m/s] (memory order, as hostParticles() lists them);
  /// positions, spins, lists and tangential history are kept.
  void setVelocities(const std::vector<double>& vx, const std::vector<double>& vy) {
    const int n = size();
    if (static_cast<int>(vx.size()) != n || static_cast<int>(vy.size()) != n)
      throw Error("gavel::System: " + std::to_string(vx.size()) + " velocities given, expected " +
                  std::to_string(n));
    copyToDevice(std::make_tuple(columns(_state.particles.velocity, vx, vy)));
    _space.fence();
  }

  /// Sets all velocities and angular velocities to zero.
  void zeroVelocities() {
    Kokkos::deep_copy(_space, _state.particles.velocity, 0.0);
    Kokkos::deep_copy(_space, _state.particles.angular_velocity, 0.0);
    _space.fence();
  }

  /// Changes the friction coefficient; stored tangential forces are clipped to mu F_n at once,
  /// and the spring energy that the clipping releases is booked as friction dissipation.
  void setFriction(double mu) {
    if (!(mu >= 0.0) || !std::isfinite(mu))
      throw Error("gavel::System: friction must be >= 0, got " + std::to_string(mu));
    _parameters.contact.friction = mu;
    const double released = kernels::clipTangentialHistory(
        _space, _state.particles, _state.list, kernels::LinearSpringCoulomb{_parameters.contact});
    kernels::loadPairHistory(_space, _state.list);
    control().dissipated[kernels::kFriction].add(released);
    pushControl();
  }

  /// Observables of the current state (positions x^n, stored F_t, last force array).
  Observables observe() const {
    const auto& p = _state.particles;
    const auto& l = _state.list;
    kernels::ObservableEvaluator<memory_space> f;
    f.position = p.position;
    f.force = p.force;
    f.radius = p.radius;
    f.id = p.id;
    f.count = l.count;
    f.partner = l.partner;
    f.partner_id = l.partner_id;
    f.tangential_force = l.tangential_force;
    f.contact = _parameters.contact;
    for (int w = 0; w < kernels::kWallCount; ++w)
      f.wall_position[w] = control().kinematics.wall_position[w];
    const auto t = kernels::reduceObservables(_space, f, size());
    return finishObservables(t, control().kinematics, size(), _mean_diameter);
  }

  /// Diagnostics of the last batch: rebuild count, neighbour capacity.
  int neighborCapacity() const { return _state.list.capacity; }

  /// The complete state, for checkpoints (SystemState.hpp).
  SystemState captureState() const {
    SystemState s;
    captureArrays(_state, s);
    s.friction = _parameters.contact.friction;
    s.damping = _parameters.damping;
    s.mean_diameter = _mean_diameter;
    s.rebuilds = _rebuilds;
    return s;
  }

  /// Restores a state captured by captureState (same particle count); nothing is rebuilt, so
  /// the run continues bitwise.
  void restoreState(const SystemState& s) {
    restoreArrays(s, _state);
    _state.list.skin = _parameters.skin;
    buildPairs();
    _state.old_list = kernels::NeighborList<memory_space>();
    _state.old_list.skin = _parameters.skin;
    _parameters.contact.friction = s.friction;
    _parameters.damping = s.damping;
    _mean_diameter = s.mean_diameter;
    _rebuilds = s.rebuilds;
    pushControl();
  }

  /// The two passes of a step wired to this system's state (System::advance launches them; the
  /// benchmark launches them alone with its own controller copy).
  kernels::StepKernels<ExecSpace, memory_space> makeStepKernels() const {
    const auto& st = _state;
    kernels::StepKernels<ExecSpace, memory_space> k;
    kernels::PairFunctor<ExecSpace, memory_space>& p = k.pairs;
    kernels::StepFunctor<ExecSpace, memory_space>& f = k.particles;
    p.position = f.position = st.particles.position;
    p.velocity = f.velocity = st.particles.velocity;
    p.angular_velocity = f.angular_velocity = st.particles.angular_velocity;
    p.radius = f.radius = st.particles.radius;
    p.id = f.id = st.particles.id;
    p.pair = st.list.pair;
    k.plan = st.plan;
    p.target = st.plan.segments > 0 ? st.plan.target : st.list.pair_target;
    p.tangential_force = st.list.pair_tangential;
    p.result = f.pair_result = st.pair_result;
    p.law = kernels::LinearSpringCoulomb{_parameters.contact};
    p.pairs = st.list.pairs;
    f.mass = st.particles.mass;
    f.inertia = st.particles.inertia;
    f.reference_radius = st.particles.reference_radius;
    f.force = st.particles.force;
    f.reference_position = st.particles.reference_position;
    f.torque = st.particles.torque;
    f.row_start = st.list.row_start;
    f.pair_start = st.list.pair_start;
    f.wall_stiffness = _parameters.contact.wall_stiffness;
    f.damping = _parameters.damping;
    f.n = size();
    f.block_size = Launch::block_size;
    f.position_out = f.position;
    f.velocity_out = f.velocity;
    f.angular_velocity_out = f.angular_velocity;
    if (_parameters.layout == StepLayout::Rows) {
      k.by_rows = 1;
      for (int parity = 0; parity < 2; ++parity) {
        kernels::RowStep<ExecSpace, memory_space>& r = k.rows[parity];
        const auto& in = parity == 0 ? st.particles : st.scratch;
        const auto& out = parity == 0 ? st.scratch : st.particles;
        r.base = f;
        r.base.position = in.position;
        r.base.velocity = in.velocity;
        r.base.angular_velocity = in.angular_velocity;
        r.base.position_out = out.position;
        r.base.velocity_out = out.velocity;
        r.base.angular_velocity_out = out.angular_velocity;
        r.count = st.list.count;
        r.split = st.list.split;
        r.partner = st.list.partner;
        r.tangential_force = st.list.tangential_force;
        r.law = p.law;
      }
    }
    k.setControl(st.control, st.block_tally, st.errors);
    return k;
  }

private:
  /// The half list of the current rows, and a result buffer that holds it.
  void buildPairs() {
    auto& st = _state;
    const int missing = kernels::buildPairList(_space, st.particles.id, st.list);
    if (missing != 0)
      throw Error("gavel::System: " + std::to_string(missing) +
                  " neighbour-list slots have no mirror slot in their partner's row (the rows "
                  "must list every pair on both sides)");
    if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible)
      kernels::planWavefront(_space, st.list, Launch::block_size, wavefrontSegments(), st.plan);
    if (_parameters.layout == StepLayout::Rows) return; // no pair results go through memory
    if (st.plan.segments > 0)
      st.pair_result.allocate(st.plan.energies, st.plan.slots);
    else
      st.pair_result.allocate(static_cast<int>(st.list.pair.extent(0)),
                              static_cast<int>(st.list.slot_pair.extent(0)));
  }

  /// Segments of the fused step for this backend and size (0: two passes).
  int wavefrontSegments() const {
    if (_parameters.step_path == StepPath::Resident) return 1; // the one thread of the team
    if (_parameters.layout == StepLayout::Rows) return 0;      // one pass, no plan
    const int requested = _parameters.wavefront_segments;
    if (requested != 0) return requested < 0 ? 0 : requested;
    const int threads = static_cast<int>(_space.concurrency());
    if (threads <= 1) return 1;
    const int segments = std::min(threads, _state.blocks / 8);
    return segments >= 2 ? segments : 0;
  }

  /// The teams of a resident batch (kernels/ResidentStep.hpp) of `step`: the requested number,
  /// or for 0 on Cuda one per pair block, at most one per SM; 1 on the host backends and in a
  /// group.
  int residentTeams(const kernels::StepKernels<ExecSpace, memory_space>& step) const {
    const int requested = _parameters.resident_teams;
    if (SampleGroup::member()) {
      if (requested > 1)
        throw Error("gavel::System: run.resident_teams = " + std::to_string(requested) +
                    ", but a group (gavel run --group) runs one team per sample; expected 0 "
                    "(choose) or 1");
      return 1;
    }
    if (requested > 0) return requested;
    if (_multiprocessors <= 1) return 1;
    return std::max(1, std::min(step.pairBlocks(), _multiprocessors));
  }

  /// The card's SMs on Cuda (the most teams that surely run at once), 1 on the host backends.
  int multiprocessors() const {
#ifdef KOKKOS_ENABLE_CUDA
    if constexpr (std::is_same_v<ExecSpace, Kokkos::Cuda>) {
      int sms = 0;
      if (cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, _space.cuda_device()) !=
              cudaSuccess ||
          sms < 1)
        throw Error("gavel::System: cannot read the card's number of SMs");
      return sms;
    }
#endif
    return 1;
  }

  /// run.resident_teams must be >= 0, 1 on the host backends, at most the SMs on Cuda.
  void checkResidentTeams(int requested) const {
    const int most = _multiprocessors;
    if (requested < 0 || requested > most)
      throw Error("gavel::System: run.resident_teams = " + std::to_string(requested) + " on " +
                  ExecSpace::name() + ": expected 0 (choose) to " + std::to_string(most) +
                  (most == 1 ? " (a host backend runs the resident step of a sample on one thread)"
                             : " (one team per SM of the card: the teams must all run at once)"));
  }

  void throwKernelError() const {
    auto e = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _state.errors);
    std::ostringstream msg;
    msg << "gavel::System: kernel invariant failed at step " << control().step << ":";
    if (e(kernels::kErrorNotFinite) != INT_MAX)
      msg << " particle " << e(kernels::kErrorNotFinite) << " has a non-finite force or position;";
    if (e(kernels::kErrorOverlap) != INT_MAX)
      msg << " particle " << e(kernels::kErrorOverlap)
          << " overlaps a neighbour by more than its radius;";
    if (e(kernels::kErrorEscaped) != INT_MAX)
      msg << " particle " << e(kernels::kErrorEscaped) << " has its centre beyond a wall;";
    msg << " (timestep too large, stiffness or loading inconsistent?)";
    throw Error(msg.str());
  }

  ExecSpace _space;
  SystemParameters _parameters;
  DeviceState<ExecSpace> _state;
  /// The resident step's barrier across teams (kernels/ResidentStep.hpp ResidentStep::arrivals)
  Kokkos::View<unsigned long long*, memory_space> _arrivals;
  Kokkos::View<unsigned long long*, memory_space> _cycles; ///< GAVEL_RESIDENT_CYCLES: PhaseClock
  int _last_teams = 1;                                     ///< of the last resident batch
  /// GAVEL_RESIDENT_CYCLES: teams whose pair blocks are timed (more than any card's SMs) [1]
  static constexpr int kMaxTimedTeams = 1024;
  int _multiprocessors = 1; ///< multiprocessors(), read once
  typename Kokkos::View<unsigned long long*, memory_space>::host_mirror_type _arrivals_host;
  std::int64_t _rebuilds = 0;
  bool _group_pace = false;       ///< see setGroupPace
  double _mean_diameter = 2.0e-3; ///< <d> = 2 <r>, for the rigidity ratio [m]
};

} // namespace gavel::host
