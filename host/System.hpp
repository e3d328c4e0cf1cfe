#pragma once
/// \file System.hpp
/// The host side of one DEM system on one backend: owns the device state (particles, neighbour
/// lists, controller), orders the kernels (rebuild, steps in batches, controller), reads the
/// per-step records back in batches and turns device flags into errors.
#include "core/Error.hpp"
#include "kernels/BlockReduce.hpp"
#include "kernels/Control.hpp"
#include "kernels/NeighborList.hpp"
#include "kernels/Observables.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepKernel.hpp"
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace gavel {
namespace host {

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
};

/// Particle data on the host, in any order; `id` is the global ID.
struct HostParticles {
  std::vector<double> x, y;    ///< [m]
  std::vector<double> vx, vy;  ///< [m/s]
  std::vector<double> omega;   ///< [rad/s]
  std::vector<double> radius;  ///< [m]
  std::vector<double> mass;    ///< [kg]
  std::vector<double> inertia; ///< [kg m^2]
  std::vector<double> fx, fy;  ///< last computed contact + wall force [N]
  std::vector<double> torque;  ///< [N m]
  std::vector<int> id;
  std::size_t size() const { return radius.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &radius, &mass, &inertia, &fx, &fy, &torque})
      v->assign(n, 0.0);
    id.assign(n, 0);
  }
};

/// Observables of docs/method.md section 9 and the internal stress tensor (section 6.1).
struct Observables {
  double stress_xx = 0, stress_xy = 0, stress_yx = 0, stress_yy = 0; ///< internal stress [N/m]
  double fabric_xx = 0, fabric_xy = 0, fabric_yy = 0;                ///< Satake fabric, trace 1 [1]
  double anisotropy = 0;                                             ///< a = 2 (Phi_1 - Phi_2) [1]
  double anisotropy_signed = 0;       ///< a_s = 2 (Phi_yy - Phi_xx) [1]
  double anisotropy_direction = 0;    ///< theta_a, principal direction of Phi [rad]
  double coordination = 0;            ///< Z = 2 C / N [1]
  double coordination_mechanical = 0; ///< Z_m = (2C - N_1)/(N - N_0 - N_1) [1]
  double mean_overlap = 0;            ///< <delta> over ball-ball contacts [m]
  double rigidity_ratio = 0;          ///< <delta>/<d> [1]
  double porosity = 0;                ///< 1 - sum pi r^2 / (l_x l_y) [1]
  double solid_area = 0;              ///< sum pi r^2 [m^2]
  double unbalanced_force_ratio = 0;  ///< <|F_i|> / <|f_c|> [1]
  double tangential_energy = 0;       ///< stored tangential spring energy [J]
  long contacts = 0, wall_contacts = 0, with_zero = 0, with_one = 0, sliding = 0;
};

struct AdvanceResult {
  std::int64_t steps = 0; ///< steps done
  int stop_reason = 0; ///< kernels::StopReason bits of the stop that ended the call (0: all done)
};

using RecordSink = std::function<void(kernels::StepRecord const*, std::size_t)>;

/// Everything a System needs to continue bitwise as if never stopped: particle arrays in memory
/// order, neighbour rows with their tangential history, the controller state, the parameters
/// that change during a run. Written to /checkpoint by the run file.
struct SystemState {
  HostParticles particles;                      ///< memory order, with forces
  std::vector<double> reference_x, reference_y; ///< positions at the last build [m]
  std::vector<double> reference_radius;         ///< [m]
  int capacity = 0;                             ///< slots per neighbour row
  std::vector<int> neighbor_count;              ///< per particle
  std::vector<int> neighbor_partner;            ///< n x capacity, row-major (local indices)
  std::vector<int> neighbor_partner_id;         ///< n x capacity, row-major (global IDs)
  std::vector<double> tangential_force;         ///< n x capacity, row-major [N]
  kernels::ControlState control;                ///< controller, walls, accumulators
  double friction = 0.0;                        ///< current mu [1]
  kernels::DampingParameters damping;           ///< current local damping
  double mean_diameter = 0.0;                   ///< <d> [m]
  std::int64_t rebuilds = 0;
};

template <class ExecSpace>
class System {
public:
  using execution_space = ExecSpace;
  using memory_space = typename ExecSpace::memory_space;
  using Launch = kernels::StepLaunch<ExecSpace>;

  System(ExecSpace const& space, SystemParameters const& parameters, HostParticles const& init)
      : _space(space)
      , _parameters(parameters) {
    const int n = static_cast<int>(init.size());
    if (n < 1) throw Error("gavel::System: at least one particle is needed, got 0");
    _particles.allocate(n);
    _scratch.allocate(n);
    _old_index = Kokkos::View<int*, memory_space>("gavel::System::old_index", n);
    _control = Kokkos::View<kernels::ControlState, memory_space>("gavel::System::control");
    _control_host = Kokkos::create_mirror_view(_control);
    _errors = Kokkos::View<int*, memory_space>("gavel::System::errors", kernels::kErrorKinds);
    Kokkos::deep_copy(_errors, INT_MAX);
    _blocks = (n + Launch::block_size - 1) / Launch::block_size;
    _block_tally =
        Kokkos::View<kernels::StepTally*, memory_space>("gavel::System::block_tally", _blocks);
    resizeRecords(parameters.batch_steps);
    _list.skin = _old_list.skin = parameters.skin;
    setParticles(init);
  }

  int size() const { return _particles.size(); }
  ExecSpace const& space() const { return _space; }
  SystemParameters const& parameters() const { return _parameters; }
  kernels::ParticleState<memory_space> const& particles() const { return _particles; }
  kernels::NeighborList<memory_space> const& neighbors() const { return _list; }
  /// The fused step's plan (segments == 0: two passes), rebuilt with the half list.
  kernels::WavefrontPlan<memory_space> const& wavefront() const { return _plan; }
  std::int64_t rebuilds() const { return _rebuilds; }

  /// The controller state as last synchronised; modify it, then call pushControl().
  kernels::ControlState& control() { return _control_host(); }
  kernels::ControlState const& control() const { return _control_host(); }
  void pushControl() {
    Kokkos::deep_copy(_space, _control, _control_host);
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

  /// Replaces the particle state (positions, velocities, radii, masses) and rebuilds the lists;
  /// tangential history is cleared.
  void setParticles(HostParticles const& p) {
    const int n = size();
    if (static_cast<int>(p.size()) != n)
      throw Error("gavel::System: " + std::to_string(p.size()) + " particles given, expected " +
                  std::to_string(n));
    auto pos = Kokkos::create_mirror_view(_particles.position);
    auto vel = Kokkos::create_mirror_view(_particles.velocity);
    auto om = Kokkos::create_mirror_view(_particles.angular_velocity);
    auto rad = Kokkos::create_mirror_view(_particles.radius);
    auto mas = Kokkos::create_mirror_view(_particles.mass);
    auto ine = Kokkos::create_mirror_view(_particles.inertia);
    auto ids = Kokkos::create_mirror_view(_particles.id);
    auto frc = Kokkos::create_mirror_view(_particles.force);
    auto trq = Kokkos::create_mirror_view(_particles.torque);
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
      pos(i, 0) = p.x[i];
      pos(i, 1) = p.y[i];
      vel(i, 0) = p.vx.empty() ? 0.0 : p.vx[i];
      vel(i, 1) = p.vy.empty() ? 0.0 : p.vy[i];
      om(i) = p.omega.empty() ? 0.0 : p.omega[i];
      rad(i) = p.radius[i];
      radius_sum += p.radius[i];
      mas(i) = p.mass[i];
      ine(i) = p.inertia[i];
      ids(i) = id;
      frc(i, 0) = frc(i, 1) = 0.0;
      trq(i) = 0.0;
    }
    _mean_diameter = 2.0 * radius_sum / n;
    Kokkos::deep_copy(_particles.position, pos);
    Kokkos::deep_copy(_particles.velocity, vel);
    Kokkos::deep_copy(_particles.angular_velocity, om);
    Kokkos::deep_copy(_particles.radius, rad);
    Kokkos::deep_copy(_particles.mass, mas);
    Kokkos::deep_copy(_particles.inertia, ine);
    Kokkos::deep_copy(_particles.id, ids);
    Kokkos::deep_copy(_particles.force, frc);
    Kokkos::deep_copy(_particles.torque, trq);
    _list = kernels::NeighborList<memory_space>();
    _old_list = kernels::NeighborList<memory_space>();
    _list.skin = _old_list.skin = _parameters.skin;
    rebuildNeighbors();
  }

  /// Copies the current state to the host, in memory order.
  HostParticles hostParticles() const {
    HostParticles p;
    const int n = size();
    p.resize(n);
    auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.position);
    auto vel = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.velocity);
    auto om = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.angular_velocity);
    auto rad = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.radius);
    auto mas = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.mass);
    auto ine = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.inertia);
    auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.id);
    auto frc = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.force);
    auto trq = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.torque);
    for (int i = 0; i < n; ++i) {
      p.x[i] = pos(i, 0);
      p.y[i] = pos(i, 1);
      p.vx[i] = vel(i, 0);
      p.vy[i] = vel(i, 1);
      p.omega[i] = om(i);
      p.radius[i] = rad(i);
      p.mass[i] = mas(i);
      p.inertia[i] = ine(i);
      p.fx[i] = frc(i, 0);
      p.fy[i] = frc(i, 1);
      p.torque[i] = trq(i);
      p.id[i] = ids(i);
    }
    return p;
  }

  /// Cell list, optional reordering, Verlet rows (growing them until every row fits), history
  /// transfer by partner ID, reference positions reset.
  void rebuildNeighbors(bool allow_reorder = true) {
    const int n = size();
    auto const& k = control().kinematics;
    double r_max = 0.0;
    auto radius = _particles.radius;
    Kokkos::parallel_reduce(
        "gavel::System::maxRadius", Kokkos::RangePolicy<ExecSpace>(_space, 0, n),
        KOKKOS_LAMBDA(int i, double& m) {
          if (radius(i) > m) m = radius(i);
        },
        Kokkos::Max<double>(r_max));
    double x_lo = k.wall_position[kernels::kLeft], x_hi = k.wall_position[kernels::kRight];
    double y_lo = k.wall_position[kernels::kBottom], y_hi = k.wall_position[kernels::kTop];
    if (!(x_hi > x_lo) || !(y_hi > y_lo)) { // walls not set yet: cover the particles
      auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.position);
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
    kernels::buildCellList(_space, _particles, grid, _cells);

    const bool reorder = allow_reorder && _parameters.reorder;
    if (reorder) {
      kernels::reorderParticles(_space, _cells, _particles, _scratch, _old_index);
      auto cell_particles = _cells.cell_particles;
      Kokkos::parallel_for(
          "gavel::System::identityCells", Kokkos::RangePolicy<ExecSpace>(_space, 0, n),
          KOKKOS_LAMBDA(int i) { cell_particles(i) = i; });
    } else {
      auto old_index = _old_index;
      Kokkos::parallel_for(
          "gavel::System::identityIndex", Kokkos::RangePolicy<ExecSpace>(_space, 0, n),
          KOKKOS_LAMBDA(int i) { old_index(i) = i; });
    }
    std::swap(_list, _old_list);
    int capacity =
        std::max(_list.capacity, std::max(_old_list.capacity, _parameters.neighbor_capacity));
    for (;;) {
      if (_list.capacity != capacity || _list.size() != n) _list.allocate(n, capacity);
      _list.skin = _parameters.skin;
      const int needed = kernels::buildVerletRows(_space, _particles, _cells, _list);
      if (needed <= capacity) break;
      capacity = ((needed + 3) / 4) * 4 + 4; // grow with headroom, then build again
    }
    kernels::transferHistory(_space, _old_list, _old_index, _list);
    buildPairs();
    kernels::resetReference(_space, _particles);
    control().rebuild_distance = 0.5 * _parameters.skin;
    control().max_displacement = 0.0;
    pushControl();
    ++_rebuilds;
  }

  /// Advances up to `steps` steps in batches. Stops early after a gate transition when
  /// control().stop_on_gate is set. Every step's record goes to `sink` (may be empty).
  AdvanceResult advance(std::int64_t steps, RecordSink const& sink = RecordSink()) {
    AdvanceResult result;
    while (result.steps < steps) {
      const std::int64_t batch = std::min<std::int64_t>(steps - result.steps, _records.extent(0));
      auto& c = control();
      c.batch_base = c.step;
      c.kinematics.stop = 0;
      c.stop_reason = 0;
      pushControl();
      const kernels::StepKernels<ExecSpace, memory_space> step = makeStepKernels();
      kernels::ControlFunctor<ExecSpace, memory_space> controller{_control, _block_tally, _records,
                                                                  _errors, _blocks};
      const Kokkos::TeamPolicy<ExecSpace> control_policy(_space, 1, Launch::team_size);
      constexpr bool host_controller =
          Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible;
      for (std::int64_t s = 0; s < batch; ++s) {
        step.launch(_space);
        if constexpr (host_controller) {
          _space.fence();
          controller.runOnHost();
        } else {
          Kokkos::parallel_for("gavel::Controller", control_policy, controller);
        }
      }
      Kokkos::deep_copy(_space, _control_host, _control);
      _space.fence();
      const std::int64_t done = c.step - c.batch_base;
      if (done > 0) kernels::syncSlotHistory(_space, _list); // the rows' F_t, for everything else
      if (sink && done > 0) {
        auto rows = Kokkos::subview(_records, std::pair<std::int64_t, std::int64_t>(0, done));
        auto rows_host =
            Kokkos::subview(_records_host, std::pair<std::int64_t, std::int64_t>(0, done));
        Kokkos::deep_copy(rows_host, rows);
        sink(_records_host.data(), static_cast<std::size_t>(done));
      }
      result.steps += done;
      const int reason = c.stop_reason;
      if (reason & kernels::kStopError) throwKernelError();
      if (reason & kernels::kStopRebuild) rebuildNeighbors();
      if (reason & kernels::kStopGate) {
        result.stop_reason = reason;
        break;
      }
    }
    return result;
  }

  /// Multiplies every radius by `factor` (mass by factor^2, inertia by factor^4: constant density).
  void scaleRadii(double factor) {
    auto radius = _particles.radius;
    auto mass = _particles.mass;
    auto inertia = _particles.inertia;
    const double f2 = factor * factor;
    Kokkos::parallel_for(
        "gavel::System::scaleRadii", Kokkos::RangePolicy<ExecSpace>(_space, 0, size()),
        KOKKOS_LAMBDA(int i) {
          radius(i) *= factor;
          mass(i) *= f2;
          inertia(i) *= f2 * f2;
        });
    _space.fence();
    _mean_diameter *= factor;
  }

  /// Scales every position, radius, wall position and stored F_t by `factor` and the masses to
  /// keep the density (docs/method.md section 5.5 step 2): stresses and porosity are unchanged.
  void scaleGeometry(double factor, double mass_factor) {
    auto pos = _particles.position;
    auto ref = _particles.reference_position;
    auto radius = _particles.radius;
    auto ref_r = _particles.reference_radius;
    auto mass = _particles.mass;
    auto inertia = _particles.inertia;
    auto ft = _list.tangential_force;
    const int cap = _list.capacity;
    Kokkos::parallel_for(
        "gavel::System::scaleGeometry", Kokkos::RangePolicy<ExecSpace>(_space, 0, size()),
        KOKKOS_LAMBDA(int i) {
          pos(i, 0) *= factor;
          pos(i, 1) *= factor;
          ref(i, 0) *= factor;
          ref(i, 1) *= factor;
          radius(i) *= factor;
          ref_r(i) *= factor;
          mass(i) *= mass_factor;
          inertia(i) *= mass_factor * factor * factor;
          for (int s = 0; s < cap; ++s) ft(i, s) *= factor;
        });
    kernels::loadPairHistory(_space, _list);
    _space.fence();
    _mean_diameter *= factor;
    auto& k = control().kinematics;
    for (double& p : k.wall_position) p *= factor;
    pushControl();
  }

  /// Changes the local damping coefficients (e.g. from the preparation's to the loading's).
  void setDamping(kernels::DampingParameters const& damping) { _parameters.damping = damping; }

  /// Sets the translational velocities [m/s] (memory order, as hostParticles() lists them);
  /// positions, spins, lists and tangential history are kept.
  void setVelocities(std::vector<double> const& vx, std::vector<double> const& vy) {
    const int n = size();
    if (static_cast<int>(vx.size()) != n || static_cast<int>(vy.size()) != n)
      throw Error("gavel::System: " + std::to_string(vx.size()) + " velocities given, expected " +
                  std::to_string(n));
    auto vel = Kokkos::create_mirror_view(_particles.velocity);
    for (int i = 0; i < n; ++i) {
      vel(i, 0) = vx[i];
      vel(i, 1) = vy[i];
    }
    Kokkos::deep_copy(_space, _particles.velocity, vel);
    _space.fence();
  }

  /// Sets all velocities and angular velocities to zero.
  void zeroVelocities() {
    Kokkos::deep_copy(_space, _particles.velocity, 0.0);
    Kokkos::deep_copy(_space, _particles.angular_velocity, 0.0);
    _space.fence();
  }

  /// Changes the friction coefficient; stored tangential forces are clipped to mu F_n at once,
  /// and the spring energy that the clipping releases is booked as friction dissipation.
  void setFriction(double mu) {
    if (!(mu >= 0.0) || !std::isfinite(mu))
      throw Error("gavel::System: friction must be >= 0, got " + std::to_string(mu));
    _parameters.contact.friction = mu;
    const auto law = kernels::LinearSpringCoulomb{_parameters.contact};
    auto pos = _particles.position;
    auto radius = _particles.radius;
    auto id = _particles.id;
    auto count = _list.count;
    auto partner = _list.partner;
    auto partner_id = _list.partner_id;
    auto ft = _list.tangential_force;
    const double kn = law.p.normal_stiffness, kt = law.p.tangential_stiffness;
    const double released = kernels::blockReduce<double>(
        _space, size(),
        KOKKOS_LAMBDA(int i, double& sum) {
          for (int s = 0; s < count(i); ++s) {
            const int j = partner(i, s);
            const double dx = pos(j, 0) - pos(i, 0), dy = pos(j, 1) - pos(i, 1);
            const double rsum = radius(i) + radius(j);
            const double d2 = dx * dx + dy * dy;
            double fn = 0.0;
            if (d2 < rsum * rsum) fn = kn * (rsum - kernels::sqrtd(d2));
            const double cap = mu * fn;
            const double old = ft(i, s);
            if (kernels::fabsd(old) > cap) {
              const double clipped = old > 0.0 ? cap : -cap;
              ft(i, s) = clipped;
              if (id(i) < partner_id(i, s)) sum += 0.5 * (old * old - clipped * clipped) / kt;
            }
          }
        },
        "gavel::System::setFriction");
    kernels::loadPairHistory(_space, _list);
    control().friction_dissipation.add(released);
    pushControl();
  }

  /// Observables of the current state (positions x^n, stored F_t, last force array).
  Observables observe() const {
    kernels::ObservableEvaluator<memory_space> f;
    f.position = _particles.position;
    f.force = _particles.force;
    f.radius = _particles.radius;
    f.id = _particles.id;
    f.count = _list.count;
    f.partner = _list.partner;
    f.partner_id = _list.partner_id;
    f.tangential_force = _list.tangential_force;
    f.contact = _parameters.contact;
    for (int w = 0; w < kernels::kWallCount; ++w)
      f.wall_position[w] = control().kinematics.wall_position[w];
    const auto t = kernels::blockReduce<kernels::ObservableTally>(
        _space, size(),
        KOKKOS_LAMBDA(int i, kernels::ObservableTally& acc) { f.accumulate(i, acc); },
        "gavel::System::observe");
    return finishObservables(t);
  }

  /// Diagnostics of the last batch: rebuild count, neighbour capacity.
  int neighborCapacity() const { return _list.capacity; }

  /// The complete state, for checkpoints.
  SystemState captureState() const {
    SystemState s;
    s.particles = hostParticles();
    const int n = size();
    auto ref =
        Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.reference_position);
    auto ref_r =
        Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _particles.reference_radius);
    s.reference_x.resize(n);
    s.reference_y.resize(n);
    s.reference_radius.resize(n);
    for (int i = 0; i < n; ++i) {
      s.reference_x[i] = ref(i, 0);
      s.reference_y[i] = ref(i, 1);
      s.reference_radius[i] = ref_r(i);
    }
    s.capacity = _list.capacity;
    auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _list.count);
    auto partner = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _list.partner);
    auto partner_id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _list.partner_id);
    auto ft = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _list.tangential_force);
    s.neighbor_count.resize(n);
    s.neighbor_partner.resize(static_cast<std::size_t>(n) * s.capacity);
    s.neighbor_partner_id.resize(s.neighbor_partner.size());
    s.tangential_force.resize(s.neighbor_partner.size());
    for (int i = 0; i < n; ++i) {
      s.neighbor_count[i] = count(i);
      for (int k = 0; k < s.capacity; ++k) {
        const std::size_t at = static_cast<std::size_t>(i) * s.capacity + k;
        s.neighbor_partner[at] = partner(i, k);
        s.neighbor_partner_id[at] = partner_id(i, k);
        s.tangential_force[at] = ft(i, k);
      }
    }
    s.control = control();
    s.friction = _parameters.contact.friction;
    s.damping = _parameters.damping;
    s.mean_diameter = _mean_diameter;
    s.rebuilds = _rebuilds;
    return s;
  }

  /// Restores a state captured by captureState (same particle count); nothing is rebuilt, so
  /// the run continues bitwise.
  void restoreState(SystemState const& s) {
    const int n = size();
    if (static_cast<int>(s.particles.size()) != n ||
        static_cast<int>(s.neighbor_count.size()) != n || s.capacity < 1 ||
        s.neighbor_partner.size() != static_cast<std::size_t>(n) * s.capacity)
      throw Error("gavel::System: checkpoint holds " + std::to_string(s.particles.size()) +
                  " particles and " + std::to_string(s.neighbor_count.size()) +
                  " neighbour rows, expected " + std::to_string(n));
    auto pos = Kokkos::create_mirror_view(_particles.position);
    auto vel = Kokkos::create_mirror_view(_particles.velocity);
    auto om = Kokkos::create_mirror_view(_particles.angular_velocity);
    auto rad = Kokkos::create_mirror_view(_particles.radius);
    auto mas = Kokkos::create_mirror_view(_particles.mass);
    auto ine = Kokkos::create_mirror_view(_particles.inertia);
    auto ids = Kokkos::create_mirror_view(_particles.id);
    auto frc = Kokkos::create_mirror_view(_particles.force);
    auto trq = Kokkos::create_mirror_view(_particles.torque);
    auto ref = Kokkos::create_mirror_view(_particles.reference_position);
    auto ref_r = Kokkos::create_mirror_view(_particles.reference_radius);
    const auto& p = s.particles;
    for (int i = 0; i < n; ++i) {
      pos(i, 0) = p.x[i];
      pos(i, 1) = p.y[i];
      vel(i, 0) = p.vx[i];
      vel(i, 1) = p.vy[i];
      om(i) = p.omega[i];
      rad(i) = p.radius[i];
      mas(i) = p.mass[i];
      ine(i) = p.inertia[i];
      ids(i) = p.id[i];
      frc(i, 0) = p.fx[i];
      frc(i, 1) = p.fy[i];
      trq(i) = p.torque[i];
      ref(i, 0) = s.reference_x[i];
      ref(i, 1) = s.reference_y[i];
      ref_r(i) = s.reference_radius[i];
    }
    Kokkos::deep_copy(_particles.position, pos);
    Kokkos::deep_copy(_particles.velocity, vel);
    Kokkos::deep_copy(_particles.angular_velocity, om);
    Kokkos::deep_copy(_particles.radius, rad);
    Kokkos::deep_copy(_particles.mass, mas);
    Kokkos::deep_copy(_particles.inertia, ine);
    Kokkos::deep_copy(_particles.id, ids);
    Kokkos::deep_copy(_particles.force, frc);
    Kokkos::deep_copy(_particles.torque, trq);
    Kokkos::deep_copy(_particles.reference_position, ref);
    Kokkos::deep_copy(_particles.reference_radius, ref_r);
    _list.allocate(n, s.capacity);
    _list.skin = _parameters.skin;
    auto count = Kokkos::create_mirror_view(_list.count);
    auto partner = Kokkos::create_mirror_view(_list.partner);
    auto partner_id = Kokkos::create_mirror_view(_list.partner_id);
    auto ft = Kokkos::create_mirror_view(_list.tangential_force);
    for (int i = 0; i < n; ++i) {
      count(i) = s.neighbor_count[i];
      for (int k = 0; k < s.capacity; ++k) {
        const std::size_t at = static_cast<std::size_t>(i) * s.capacity + k;
        partner(i, k) = s.neighbor_partner[at];
        partner_id(i, k) = s.neighbor_partner_id[at];
        ft(i, k) = s.tangential_force[at];
      }
    }
    Kokkos::deep_copy(_list.count, count);
    Kokkos::deep_copy(_list.partner, partner);
    Kokkos::deep_copy(_list.partner_id, partner_id);
    Kokkos::deep_copy(_list.tangential_force, ft);
    buildPairs();
    _old_list = kernels::NeighborList<memory_space>();
    _old_list.skin = _parameters.skin;
    _parameters.contact.friction = s.friction;
    _parameters.damping = s.damping;
    _mean_diameter = s.mean_diameter;
    _rebuilds = s.rebuilds;
    control() = s.control;
    pushControl();
  }

  /// The two passes of a step wired to this system's state (System::advance launches them; the
  /// benchmark launches them alone with its own controller copy).
  kernels::StepKernels<ExecSpace, memory_space> makeStepKernels() const {
    kernels::StepKernels<ExecSpace, memory_space> k;
    kernels::PairFunctor<ExecSpace, memory_space>& p = k.pairs;
    kernels::StepFunctor<ExecSpace, memory_space>& f = k.particles;
    p.position = f.position = _particles.position;
    p.velocity = f.velocity = _particles.velocity;
    p.angular_velocity = f.angular_velocity = _particles.angular_velocity;
    p.radius = f.radius = _particles.radius;
    p.id = f.id = _particles.id;
    p.pair = _list.pair;
    k.plan = _plan;
    p.target = _plan.segments > 0 ? _plan.target : _list.pair_target;
    p.tangential_force = _list.pair_tangential;
    p.result = f.pair_result = _pair_result;
    p.law = kernels::LinearSpringCoulomb{_parameters.contact};
    p.pairs = _list.pairs;
    f.mass = _particles.mass;
    f.inertia = _particles.inertia;
    f.reference_radius = _particles.reference_radius;
    f.force = _particles.force;
    f.reference_position = _particles.reference_position;
    f.torque = _particles.torque;
    f.row_start = _list.row_start;
    f.pair_start = _list.pair_start;
    f.wall_stiffness = _parameters.contact.wall_stiffness;
    f.damping = _parameters.damping;
    f.n = size();
    f.block_size = Launch::block_size;
    k.setControl(_control, _block_tally, _errors);
    return k;
  }

private:
  /// The half list of the current rows, and a result buffer that holds it.
  void buildPairs() {
    const int missing = kernels::buildPairList(_space, _particles.id, _list);
    if (missing != 0)
      throw Error("gavel::System: " + std::to_string(missing) +
                  " neighbour-list slots have no mirror slot in their partner's row (the rows "
                  "must list every pair on both sides)");
    if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, memory_space>::accessible)
      kernels::planWavefront(_space, _list, Launch::block_size, wavefrontSegments(), _plan);
    if (_plan.segments > 0)
      _pair_result.allocate(_plan.energies, _plan.slots);
    else
      _pair_result.allocate(static_cast<int>(_list.pair.extent(0)),
                            static_cast<int>(_list.slot_pair.extent(0)));
  }

  /// Segments of the fused step for this backend and size (0: two passes).
  int wavefrontSegments() const {
    const int requested = _parameters.wavefront_segments;
    if (requested != 0) return requested < 0 ? 0 : requested;
    const int threads = static_cast<int>(_space.concurrency());
    if (threads <= 1) return 1;
    const int segments = std::min(threads, _blocks / 8);
    return segments >= 2 ? segments : 0;
  }

  void resizeRecords(int steps) {
    if (steps < 1)
      throw Error("gavel::System: batch_steps must be >= 1, got " + std::to_string(steps));
    _records = Kokkos::View<kernels::StepRecord*, memory_space>("gavel::System::records", steps);
    _records_host = Kokkos::create_mirror_view(_records);
  }

  Observables finishObservables(kernels::ObservableTally const& t) const {
    Observables o;
    const auto& k = control().kinematics;
    const double lx = k.wall_position[kernels::kRight] - k.wall_position[kernels::kLeft];
    const double ly = k.wall_position[kernels::kTop] - k.wall_position[kernels::kBottom];
    const double area = lx * ly;
    const double n = size();
    o.stress_xx = t.stress[0] / area;
    o.stress_xy = t.stress[1] / area;
    o.stress_yx = t.stress[2] / area;
    o.stress_yy = t.stress[3] / area;
    o.contacts = t.contacts;
    o.wall_contacts = t.wall_contacts;
    o.with_zero = t.with_zero;
    o.with_one = t.with_one;
    o.sliding = t.sliding;
    o.coordination = 2.0 * t.contacts / n;
    const double active = n - t.with_zero - t.with_one;
    o.coordination_mechanical = active > 0 ? (2.0 * t.contacts - t.with_one) / active : 0.0;
    o.solid_area = t.solid_area;
    o.porosity = 1.0 - t.solid_area / area;
    o.mean_overlap = t.contacts > 0 ? t.overlap_sum / t.contacts : 0.0;
    o.rigidity_ratio = o.mean_overlap / _mean_diameter;
    if (t.contacts > 0) {
      o.fabric_xx = t.fabric[0] / t.contacts;
      o.fabric_xy = t.fabric[1] / t.contacts;
      o.fabric_yy = t.fabric[2] / t.contacts;
    }
    const double half_diff = 0.5 * (o.fabric_xx - o.fabric_yy);
    const double radius = std::sqrt(half_diff * half_diff + o.fabric_xy * o.fabric_xy);
    o.anisotropy = 4.0 * radius; // Phi_1 - Phi_2 = 2 radius; a = 2 (Phi_1 - Phi_2)
    o.anisotropy_signed = 2.0 * (o.fabric_yy - o.fabric_xx);
    o.anisotropy_direction = 0.5 * std::atan2(2.0 * o.fabric_xy, o.fabric_xx - o.fabric_yy);
    const long all_contacts = t.contacts + t.wall_contacts;
    o.unbalanced_force_ratio = (all_contacts > 0 && t.contact_force_sum > 0)
                                   ? (t.net_force_sum / n) / (t.contact_force_sum / all_contacts)
                                   : 0.0;
    o.tangential_energy = t.tangential_energy;
    return o;
  }

  void throwKernelError() const {
    auto e = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), _errors);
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
  kernels::ParticleState<memory_space> _particles, _scratch;
  kernels::CellList<memory_space> _cells;
  kernels::NeighborList<memory_space> _list, _old_list;
  kernels::PairResults<memory_space> _pair_result; ///< what the pair pass leaves for the particles
  kernels::WavefrontPlan<memory_space> _plan;      ///< the fused step's layout (host backends)
  Kokkos::View<int*, memory_space> _old_index;
  Kokkos::View<kernels::ControlState, memory_space> _control;
  typename Kokkos::View<kernels::ControlState, memory_space>::host_mirror_type _control_host;
  Kokkos::View<int*, memory_space> _errors;
  Kokkos::View<kernels::StepTally*, memory_space> _block_tally;
  Kokkos::View<kernels::StepRecord*, memory_space> _records;
  typename Kokkos::View<kernels::StepRecord*, memory_space>::host_mirror_type _records_host;
  int _blocks = 0;
  std::int64_t _rebuilds = 0;
  double _mean_diameter = 2.0e-3; ///< <d> = 2 <r>, for the rigidity ratio [m]
};

} // namespace host
} // namespace gavel
