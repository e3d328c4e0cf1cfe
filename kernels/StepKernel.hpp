#pragma once
/// \file StepKernel.hpp
/// One fused DEM step per particle (method spec 11): ball-ball contacts from the Verlet list
/// (2.1), ball-wall contacts (2.2), Cundall local damping (3.1), leapfrog kick and drift (3.2),
/// and the step's tallies (7), then the controller (Control.hpp).
///
/// Layout and determinism (method spec 10.4): full neighbour rows; every contact is evaluated in
/// its canonical frame (lower global ID first) by both of its particles with identical
/// arithmetic, so both copies of F_t stay bitwise equal and each particle accumulates only its
/// own force and torque: no atomics. Particles are processed in fixed blocks (one team each);
/// the block tallies are reduced in block order by the controller, so results do not depend on
/// the thread count. Positions and velocities are double-buffered; the buffer read at a step is
/// chosen from the parity of the device-side step count, so a step skipped because the batch
/// was stopped leaves the buffers consistent.
#include "kernels/ContactLaw.hpp"
#include "kernels/Control.hpp"
#include "kernels/NeighborList.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepTally.hpp"
#include <Kokkos_Core.hpp>
#include <climits>

namespace gavel {
namespace kernels {

/// Team and block sizes per backend: host teams have one thread that walks a block in order.
template <class ExecSpace>
struct StepLaunch {
  static constexpr int team_size = 1;
  static constexpr int block_size = 256; ///< particles per block (host)
};
#ifdef KOKKOS_ENABLE_CUDA
template <>
struct StepLaunch<Kokkos::Cuda> {
  static constexpr int team_size = 128;
  static constexpr int block_size = 128; ///< one particle per thread
};
#endif

struct DampingParameters {
  double translational = 0.05; ///< alpha for x, y [1]
  double rotational = 0.05;    ///< alpha for theta [1]
};

template <class ExecSpace, class MemorySpace>
struct StepFunctor {
  using Vector = typename ParticleState<MemorySpace>::Vector;
  using Scalar = typename ParticleState<MemorySpace>::Scalar;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;

  // buffer 0 holds the state at the batch start
  Vector position[2];
  Vector velocity[2];
  Scalar angular_velocity[2];
  Scalar radius, mass, inertia, reference_radius;
  Vector force, reference_position;
  Scalar torque;
  Kokkos::View<int*, MemorySpace> id;
  Kokkos::View<int*, MemorySpace> count;
  Kokkos::View<int**, MemorySpace> partner, partner_id;
  Kokkos::View<double**, MemorySpace> tangential_force;
  Kokkos::View<ControlState, MemorySpace> control;
  Kokkos::View<StepTally*, MemorySpace> block_tally;
  Kokkos::View<int*, MemorySpace> errors; ///< smallest failing ID per StepErrorKind
  LinearSpringCoulomb law;
  double wall_stiffness;
  DampingParameters damping;
  int n;
  int block_size;
  std::int64_t batch_base;
  /// Non-zero: contacts and walls only, for the benchmark's split of a step into forces and
  /// integration. Writes force and torque, stores every F_t back unchanged (the same memory
  /// traffic as a step, no change of state), skips damping, integration and the tallies' use.
  int forces_only = 0;

  KOKKOS_INLINE_FUNCTION void flag(int kind, int particle_id) const {
    Kokkos::atomic_fetch_min(&errors(kind), particle_id);
  }

  KOKKOS_INLINE_FUNCTION void operator()(member_type const& team) const {
    const StepKinematics kin = control().kinematics;
    if (kin.stop) return;
    const int cur = static_cast<int>((control().step - batch_base) & 1);
    const int nxt = 1 - cur;
    const int begin = team.league_rank() * block_size;
    const int end = (begin + block_size < n) ? begin + block_size : n;
    StepTally block;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, begin, end),
        [&](int i, StepTally& tally) { advance(i, cur, nxt, kin, tally); }, block);
    Kokkos::single(Kokkos::PerTeam(team), [&]() { block_tally(team.league_rank()) = block; });
  }

  KOKKOS_INLINE_FUNCTION void advance(int i, int cur, int nxt, StepKinematics const& kin,
                                      StepTally& tally) const {
    const double dt = kin.dt;
    const Vector& x = position[cur];
    const Vector& v = velocity[cur];
    const Scalar& w = angular_velocity[cur];
    const double xi = x(i, 0), yi = x(i, 1);
    const double vxi = v(i, 0), vyi = v(i, 1), wi = w(i);
    const double ri = radius(i);
    const int idi = id(i);
    double fx = 0.0, fy = 0.0, tau = 0.0;
    int contacts = 0; // ball-ball and ball-wall contacts of i at this step

    // ball-ball contacts, canonical frame (a = lower ID)
    const int m = count(i);
    for (int s = 0; s < m; ++s) {
      const int j = partner(i, s);
      const int idj = partner_id(i, s);
      const double xj = x(j, 0), yj = x(j, 1), rj = radius(j);
      const double vxj = v(j, 0), vyj = v(j, 1), wj = w(j);
      const double ft_old = tangential_force(i, s);
      // canonical operands by selects, one evaluation, no data-dependent branch
      const bool i_is_a = idi < idj;
      const PairContact c = law.evaluate(
          i_is_a ? xi : xj, i_is_a ? yi : yj, i_is_a ? xj : xi, i_is_a ? yj : yi, i_is_a ? ri : rj,
          i_is_a ? rj : ri, i_is_a ? vxi : vxj, i_is_a ? vyi : vyj, i_is_a ? vxj : vxi,
          i_is_a ? vyj : vyi, i_is_a ? wi : wj, i_is_a ? wj : wi, ft_old, dt);
      if (!c.touching) {
        if (ft_old != 0.0 && !forces_only) tangential_force(i, s) = 0.0; // contact opened: reset
        continue;
      }
      tangential_force(i, s) = forces_only ? ft_old : c.tangential_force;
      ++contacts;
      const double sign = i_is_a ? 1.0 : -1.0;
      fx += sign * c.force_x;
      fy += sign * c.force_y;
      tau += i_is_a ? c.torque_a : c.torque_b;
      // the pair's energies are booked once, by its lower-ID particle
      tally.elastic_energy += i_is_a ? c.elastic_energy : 0.0;
      tally.friction_increment += i_is_a ? c.slip_dissipation : 0.0;
      if (i_is_a && c.overlap > mind(ri, rj)) flag(kErrorOverlap, idi);
    }

    // frictionless walls, inward normals +x, -x, +y, -y
    {
      const double distance[kWallCount] = {
          xi - kin.wall_position[kLeft], kin.wall_position[kRight] - xi,
          yi - kin.wall_position[kBottom], kin.wall_position[kTop] - yi};
      for (int k = 0; k < kWallCount; ++k) {
        const double fn = wallNormalForce(distance[k], ri, wall_stiffness);
        if (fn > 0.0) {
          if (k == kLeft)
            fx += fn;
          else if (k == kRight)
            fx -= fn;
          else if (k == kBottom)
            fy += fn;
          else
            fy -= fn;
          tally.addWallForce(k, fn);
          tally.wall_contacts[k] += 1;
          ++contacts;
          tally.elastic_energy += 0.5 * fn * fn / wall_stiffness;
          if (distance[k] < 0.0) flag(kErrorEscaped, idi);
        }
      }
    }

    if (forces_only) {
      force(i, 0) = fx;
      force(i, 1) = fy;
      torque(i) = tau;
      return;
    }

    // Cundall local damping with the sign of the predicted on-step velocity (3.1, O5)
    const double mi = mass(i), inertia_i = inertia(i);
    const double dt_over_m = dt / mi, dt_over_inertia = dt / inertia_i;
    const double dfx = -damping.translational * fabsd(fx) * signOrZero(vxi + 0.5 * dt_over_m * fx);
    const double dfy = -damping.translational * fabsd(fy) * signOrZero(vyi + 0.5 * dt_over_m * fy);
    const double dtau =
        -damping.rotational * fabsd(tau) * signOrZero(wi + 0.5 * dt_over_inertia * tau);
    // leapfrog kick and drift (3.2)
    const double vx_new = vxi + dt_over_m * (fx + dfx);
    const double vy_new = vyi + dt_over_m * (fy + dfy);
    const double w_new = wi + dt_over_inertia * (tau + dtau);
    const double x_new = xi + dt * vx_new;
    const double y_new = yi + dt * vy_new;
    // damping dissipation, exact for the discrete kinetic-energy theorem (7.3)
    tally.damping_increment -=
        dt * (dfx * 0.5 * (vxi + vx_new) + dfy * 0.5 * (vyi + vy_new) + dtau * 0.5 * (wi + w_new));
    const double kinetic =
        0.5 * mi * (vx_new * vx_new + vy_new * vy_new) + 0.5 * inertia_i * w_new * w_new;
    tally.kinetic_energy += kinetic;
    // disks in free flight (rattlers) feel no local damping: the gate may leave them out
    tally.kinetic_energy_network += contacts > 0 ? kinetic : 0.0;
    tally.power += fx * vx_new + fy * vy_new + tau * w_new;

    if (!(isFinite(x_new) && isFinite(y_new) && isFinite(w_new) && isFinite(fx) && isFinite(fy)))
      flag(kErrorNotFinite, idi);

    position[nxt](i, 0) = x_new;
    position[nxt](i, 1) = y_new;
    velocity[nxt](i, 0) = vx_new;
    velocity[nxt](i, 1) = vy_new;
    angular_velocity[nxt](i) = w_new;
    force(i, 0) = fx;
    force(i, 1) = fy;
    torque(i) = tau;

    const double ddx = x_new - reference_position(i, 0);
    const double ddy = y_new - reference_position(i, 1);
    const double moved = sqrtd(ddx * ddx + ddy * ddy) + (ri - reference_radius(i));
    if (moved > tally.max_displacement) tally.max_displacement = moved;
  }
};

/// Reduces the block tallies in block order and runs the controller (one team).
template <class ExecSpace, class MemorySpace>
struct ControlFunctor {
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  Kokkos::View<ControlState, MemorySpace> control;
  Kokkos::View<StepTally*, MemorySpace> block_tally;
  Kokkos::View<StepRecord*, MemorySpace> records;
  Kokkos::View<int*, MemorySpace> errors;
  int blocks;

  KOKKOS_INLINE_FUNCTION void operator()(member_type const& team) const {
    if (control().kinematics.stop) return;
    StepTally total;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, 0, blocks),
        [&](int b, StepTally& acc) { acc += block_tally(b); }, total);
    Kokkos::single(Kokkos::PerTeam(team), [&]() { finish(total); });
  }

  /// The same on the host thread, for host memory spaces (saves a parallel launch per step).
  void runOnHost() const {
    if (control().kinematics.stop) return;
    StepTally total;
    for (int b = 0; b < blocks; ++b) total += block_tally(b);
    finish(total);
  }

  KOKKOS_INLINE_FUNCTION void finish(StepTally const& total) const {
    ControlState& c = control();
    bool failed = false;
    for (int k = 0; k < kErrorKinds; ++k) failed = failed || errors(k) != INT_MAX;
    controlStep(c, total, records(c.step - c.batch_base), failed);
  }
};

} // namespace kernels
} // namespace gavel
