#pragma once
/// \file Control.hpp
/// The per-step controller that runs on the device after the particle kernel: it closes the
/// step's reductions, books the energies, measures wall stresses, runs the servo and the
/// kinetic-energy gate, moves the walls and writes one StepRecord. Keeping it on the device
/// lets the host read state back in batches while the gate still acts on the exact step where
/// E_K crosses a threshold (docs/method.md sections 8.2 and 13). Section numbers in the comments
/// below are those of docs/method.md.
#include "kernels/EnergyBook.hpp"
#include "kernels/LoadingReference.hpp"
#include "kernels/Math.hpp"
#include "kernels/StepTally.hpp"
#include "kernels/TeamReduce.hpp"
#include <Kokkos_Core.hpp>
#include <climits>
#include <cstdint>

namespace gavel::kernels {

/// Neumaier-compensated sum, for accumulators over ~1e8 steps (docs/method.md section 10.5).
struct CompensatedSum {
  double sum = 0.0;
  double compensation = 0.0;
  KOKKOS_INLINE_FUNCTION void add(double x) {
    const double t = sum + x;
    if (fabsd(sum) >= fabsd(x))
      compensation += (sum - t) + x;
    else
      compensation += (x - t) + sum;
    sum = t;
  }
  KOKKOS_INLINE_FUNCTION double value() const { return sum + compensation; }
};

enum class WallMode : int {
  Prescribed = 0, ///< moves at wall_prescribed_velocity
  Servo = 1,      ///< servo-controlled at wall_target_stress (docs/method.md section 6.2)
  Platen = 2      ///< driving platen: +-platen_speed while driving, 0 while halted (6.3)
};

enum StopReason : int {
  kStopRebuild = 1, ///< the largest displacement since the last build exceeds s/2
  kStopGate = 2,    ///< the gate changed state (onset or resume) and the host asked to stop
  kStopError = 4    ///< a kernel invariant failed (see StepErrors)
};

/// What the particle kernel needs from the controller, read once per team.
struct StepKinematics {
  double dt = 0.0;                                 ///< timestep [s]
  double wall_position[kWallCount] = {0, 0, 0, 0}; ///< x_l, x_r, y_b, y_t at step n [m]
  int stop = 0; ///< non-zero: skip the remaining steps of the batch
};

struct ControlState {
  StepKinematics kinematics;
  std::int64_t step = 0; ///< n, steps done
  CompensatedSum time;   ///< t [s]

  // walls
  int wall_mode[kWallCount] = {0, 0, 0, 0};
  double wall_velocity[kWallCount] = {0, 0, 0, 0};            ///< over the move n -> n+1 [m/s]
  double wall_prescribed_velocity[kWallCount] = {0, 0, 0, 0}; ///< [m/s]
  double wall_target_stress[kWallCount] = {0, 0, 0, 0};       ///< servo targets [N/m]
  double wall_force[kWallCount] = {0, 0, 0, 0};               ///< |F_w^n| [N]
  double wall_force_prev[kWallCount] = {0, 0, 0, 0};          ///< |F_w^{n-1}| [N]
  double wall_move[kWallCount] = {0, 0, 0, 0};                ///< p^n - p^{n-1} [m]
  int wall_contacts[kWallCount] = {0, 0, 0, 0};
  int have_previous_force = 0;          ///< 0 until one step has measured wall forces
  double wall_stiffness = 1e9;          ///< k_n^bw [N/m]
  double servo_relaxation = 0.5;        ///< alpha of the servo gain [1]
  double servo_reference_overlap = 0.0; ///< delta_ref = (sigma/k_n) <d> [m]
  double servo_cap = 0.1;               ///< |v| dt <= servo_cap delta_ref [1]
  double servo_search = 0.01;           ///< inward step without contacts, in delta_ref [1]
  std::int64_t servo_cap_hits = 0;      ///< steps on which the cap bound

  // gate (docs/method.md section 8)
  int gate_enabled = 0;
  int gate_network = 1;           ///< 1: the gate uses E_K of disks with contacts, 0: all disks
  int driving = 1;                ///< platens move
  int stop_on_gate = 0;           ///< end the batch at a gate transition
  double platen_speed = 0.0;      ///< v_d = eps_dot h0 / 2 [m/s]
  double strain_rate = 0.0;       ///< eps_dot_y [1/s]
  double particle_count = 0.0;    ///< N [1]
  double mean_mass = 0.0;         ///< <m> [kg]
  double halt_factor = 3.0;       ///< K_h = halt_factor K_D
  double resume_factor = 0.15;    ///< K_r = resume_factor K_D
  double kinetic_reference = 0.0; ///< K_D at step n [J]
  std::int64_t gate_transitions = 0;

  // energies (docs/method.md section 7, kernels/EnergyBook.hpp)
  CompensatedSum work[kWallCount];        ///< boundary work of each wall, W = W_x + W_y [J]
  Dissipation<CompensatedSum> dissipated; ///< D_f, D_d since the reference state [J]
  EnergyLevels energy;                    ///< U^n, E_K^{n+1/2} [J]

  // neighbour list
  double rebuild_distance = 0.0; ///< s/2 [m]
  double max_displacement = 0.0; ///< [m]

  int stop_reason = 0;         ///< StopReason bits of the last stop
  std::int64_t batch_base = 0; ///< step at the start of the batch (record index origin)
};

/// One row per step, written by the controller and read by the host in batches.
struct StepRecord {
  std::int64_t step;                ///< n
  double time;                      ///< t^n [s]
  double dt;                        ///< [s]
  EnergyLevels energy;              ///< U^n, E_K^{n+1/2} [J]
  Dissipation<double> dissipated;   ///< D_f, D_d up to n [J]
  double work[kWallCount];          ///< W of each wall up to p^n [J]
  double wall_position[kWallCount]; ///< p^n [m]
  double wall_force[kWallCount];    ///< |F_w^n| [N]
  double kinetic_reference;         ///< K_D^n [J]
  int wall_contacts[kWallCount];
  int driving;    ///< platens moved on n -> n+1
  int transition; ///< +1 resume, -1 onset at this step, 0 none
};

/// Error flags of the particle kernel: the smallest global ID that failed each invariant
/// (INT_MAX when none), so that the report is deterministic.
enum StepErrorKind : int {
  kErrorNotFinite = 0,
  kErrorOverlap = 1,
  kErrorEscaped = 2,
  kErrorKinds = 3
};

/// The controller's work for step n, given the tally of the particle kernel.
KOKKOS_INLINE_FUNCTION void controlStep(ControlState& c, const StepTally& t, StepRecord& record,
                                        bool errors) {
  const double dt = c.kinematics.dt;
  double* p = c.kinematics.wall_position;
  // energies of step n
  c.energy.elastic_energy = t.elastic_energy;
  c.energy.kinetic_energy = t.kinetic_energy;
  c.energy.kinetic_energy_gate = c.gate_network ? t.kinetic_energy_network : t.kinetic_energy;
  c.energy.kinetic_energy_onstep = t.kinetic_energy - 0.5 * dt * t.power;
  c.dissipated.add(t.dissipated);
  // boundary work of the move n-1 -> n, trapezoid (docs/method.md section 7.5):
  // dW_w = -(F_w^{n-1} + F_w^n)/2 . dp_w; particles push left/bottom walls towards -axis.
  for (int w = 0; w < kWallCount; ++w) {
    c.wall_force[w] = t.wallForce(w);
    c.wall_contacts[w] = t.wall_contacts[w];
    if (c.have_previous_force) {
      const double side = (w == kLeft || w == kBottom) ? 1.0 : -1.0;
      c.work[w].add(side * 0.5 * (c.wall_force_prev[w] + c.wall_force[w]) * c.wall_move[w]);
    }
  }
  c.have_previous_force = 1;
  const double lx = p[kRight] - p[kLeft];
  const double ly = p[kTop] - p[kBottom];

  // the gate (docs/method.md section 8.2), on this step's E_K^{n+1/2}
  int transition = 0;
  c.kinetic_reference =
      referenceKineticEnergy(c.particle_count, c.mean_mass, ly * c.strain_rate); // K_D^n
  if (c.gate_enabled) {
    if (c.driving && c.energy.kinetic_energy_gate >= c.halt_factor * c.kinetic_reference) {
      c.driving = 0;
      transition = -1;
    } else if (!c.driving && c.energy.kinetic_energy_gate < c.resume_factor * c.kinetic_reference) {
      c.driving = 1;
      transition = 1;
    }
    if (transition != 0) {
      ++c.gate_transitions;
      if (c.stop_on_gate) c.stop_reason |= kStopGate;
    }
  }

  record.step = c.step;
  record.time = c.time.value();
  record.dt = dt;
  record.energy = c.energy;
  record.dissipated = c.dissipated.value();
  for (int w = 0; w < kWallCount; ++w) {
    record.work[w] = c.work[w].value();
    record.wall_position[w] = p[w];
    record.wall_force[w] = c.wall_force[w];
    record.wall_contacts[w] = c.wall_contacts[w];
  }
  record.kinetic_reference = c.kinetic_reference;
  record.driving = c.driving;
  record.transition = transition;

  // wall velocities for the move n -> n+1
  for (int w = 0; w < kWallCount; ++w) {
    double v = 0.0;
    const int mode = c.wall_mode[w];
    const double inward = (w == kLeft || w == kBottom) ? 1.0 : -1.0; // axis sign of "inwards"
    if (mode == static_cast<int>(WallMode::Prescribed)) {
      v = c.wall_prescribed_velocity[w];
    } else if (mode == static_cast<int>(WallMode::Platen)) {
      v = c.driving ? inward * c.platen_speed : 0.0;
    } else { // servo (docs/method.md section 6.2): per step the wall closes half the force error
      const double length = (w == kLeft || w == kRight) ? ly : lx;
      const double target_force = c.wall_target_stress[w] * length;
      const double cap = c.servo_cap * c.servo_reference_overlap;
      double outward_step;
      if (c.wall_contacts[w] > 0) {
        outward_step = c.servo_relaxation * (c.wall_force[w] - target_force) /
                       (c.wall_stiffness * c.wall_contacts[w]);
      } else {
        outward_step = -c.servo_search * c.servo_reference_overlap;
      }
      if (outward_step > cap || outward_step < -cap) {
        outward_step = outward_step > 0.0 ? cap : -cap;
        ++c.servo_cap_hits;
      }
      v = -inward * outward_step / dt;
    }
    c.wall_velocity[w] = v;
    c.wall_force_prev[w] = c.wall_force[w];
    const double before = p[w];
    p[w] += v * dt;
    c.wall_move[w] = p[w] - before; // the displacement as represented (exact by Sterbenz)
  }

  c.max_displacement = t.max_displacement;
  if (t.max_displacement > c.rebuild_distance) c.stop_reason |= kStopRebuild;
  if (errors) c.stop_reason |= kStopError;
  c.step += 1;
  c.time.add(dt);
  if (c.stop_reason != 0) c.kinematics.stop = 1;
}

/// Reduces the block tallies in block order and runs the controller (one team).
template <class ExecSpace, class MemorySpace>
struct ControlFunctor {
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  Kokkos::View<ControlState, MemorySpace> control;
  Kokkos::View<StepTally*, MemorySpace> block_tally;
  Kokkos::View<StepRecord*, MemorySpace> records;
  Kokkos::View<int*, MemorySpace> errors;
  int blocks;

  KOKKOS_INLINE_FUNCTION void operator()(const member_type& team) const {
    if (control().kinematics.stop) return;
    const StepTally total = sum(team);
    Kokkos::single(Kokkos::PerTeam(team), [&]() { finish(total); });
  }

  /// The block tallies reduced by the team (every thread has the total).
  KOKKOS_INLINE_FUNCTION StepTally sum(const member_type& team) const {
    StepTally total;
    convergedTeamReduce<ExecSpace>(
        team, blocks, [&](int b, StepTally& acc) { acc += block_tally(b); }, total);
    return total;
  }

  /// The same on the host thread, for host memory spaces (saves a parallel launch per step).
  void runOnHost() const {
    if (control().kinematics.stop) return;
    StepTally total;
    for (int b = 0; b < blocks; ++b) total += block_tally(b);
    finish(total);
  }

  /// controlStep on a copy of the state in the thread's registers (or local memory), written
  /// back with the step's record at the end: through references into global memory the
  /// compiler must assume that every store to the record might change the state, and it loads
  /// the state's fields again, one round trip to the L2 after another, where the copy loads
  /// them once, all together. The same operations on the same values: the same bits.
  KOKKOS_INLINE_FUNCTION void finish(const StepTally& total) const {
    ControlState c = control();
    bool failed = false;
    for (int k = 0; k < kErrorKinds; ++k) failed = failed || errors(k) != INT_MAX;
    const std::int64_t row = c.step - c.batch_base;
    StepRecord record{};
    controlStep(c, total, record, failed);
    records(row) = record;
    control() = c;
  }
};

} // namespace gavel::kernels
