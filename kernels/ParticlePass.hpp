#pragma once
/// \file ParticlePass.hpp
/// Pass 2 of a step (the layout and determinism argument is in StepKernel.hpp), per particle:
/// its own row of the pair pass's results in slot order, ball-wall contacts (docs/method.md
/// section 2.2), Cundall local damping (3.1), leapfrog kick and drift in place (3.2), and the
/// block's StepTally (7). Section numbers are those of docs/method.md.
#include "kernels/ContactLaw.hpp"
#include "kernels/Control.hpp"
#include "kernels/Math.hpp"
#include "kernels/PairPass.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepLaunch.hpp"
#include "kernels/StepTally.hpp"
#include "kernels/TeamReduce.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

struct DampingParameters {
  double translational = 0.05; ///< alpha for x, y [1]
  double rotational = 0.05;    ///< alpha for theta [1]
};

/// Pass 2 of a step, per particle: contact results from the pair pass, walls, damping,
/// integration and the step's tallies.
template <class ExecSpace, class MemorySpace>
struct StepFunctor {
  using Vector = typename ParticleState<MemorySpace>::Vector;
  using Scalar = typename ParticleState<MemorySpace>::Scalar;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  static constexpr int chunk = StepLaunch<ExecSpace>::particle_chunk;

  // x^n, v^{n-1/2}, w^{n-1/2}, read; x^{n+1}, v^{n+1/2}, w^{n+1/2} go to the *_out Views. The
  // two passes update in place (the *_out Views are the same as the inputs: the pair pass that
  // read them has finished, and each particle writes only its own); the row step (RowPass.hpp)
  // writes to the other buffer of a pair, since its neighbours still read the inputs.
  Vector position;
  Vector velocity;
  Scalar angular_velocity;
  Vector position_out;
  Vector velocity_out;
  Scalar angular_velocity_out;
  Scalar radius, mass, inertia, reference_radius;
  Vector force, reference_position;
  Scalar torque;
  Kokkos::View<int*, MemorySpace> id;
  Kokkos::View<int*, MemorySpace> row_start, pair_start; ///< compact rows, i's pairs as a (n + 1)
  PairResults<MemorySpace> pair_result;                  ///< written by PairFunctor
  Kokkos::View<ControlState, MemorySpace> control;
  Kokkos::View<StepTally*, MemorySpace> block_tally;
  Kokkos::View<int*, MemorySpace> errors; ///< smallest failing ID per StepErrorKind
  double wall_stiffness;
  DampingParameters damping;
  int n;
  int block_size;
  /// Non-zero: contacts and walls only, for the benchmark's split of a step into forces and
  /// integration. Writes force and torque, stores every F_t back unchanged (the same memory
  /// traffic as a step, no change of state), skips damping, integration and the tallies' use.
  /// The pair pass must run with the same flag.
  int forces_only = 0;

  KOKKOS_INLINE_FUNCTION void flag(int kind, int particle_id) const {
    Kokkos::atomic_fetch_min(&errors(kind), particle_id);
  }

  KOKKOS_INLINE_FUNCTION void operator()(const member_type& team) const {
    const StepKinematics kin = control().kinematics;
    if (kin.stop) return;
    integrate(team, team.league_rank(), kin, 0, 0);
  }

  /// Block m by the team; its results are read from slot k - slot_shift and energy entry
  /// p - energy_shift (WavefrontPlan; 0 for the compact layout).
  KOKKOS_INLINE_FUNCTION void integrate(const member_type& team, int m, const StepKinematics& kin,
                                        int slot_shift, int energy_shift) const {
    const int begin = m * block_size;
    const int end = (begin + block_size < n) ? begin + block_size : n;
    const int chunks = (end - begin + chunk - 1) / chunk;
    StepTally block;
    convergedTeamReduce<ExecSpace>(
        team, chunks,
        [&](int c, StepTally& tally) {
          const int first = begin + c * chunk;
          advance(first, (first + chunk < end ? first + chunk : end) - first, kin, tally,
                  slot_shift, energy_shift);
        },
        block);
    Kokkos::single(Kokkos::PerTeam(team), [&]() { block_tally(m) = block; });
  }

  /// Adds the energies of the pairs [next, end) to the tally, in order; next becomes end.
  KOKKOS_INLINE_FUNCTION void addPairEnergies(int& next, int end, StepTally& tally) const {
    for (; next < end; ++next) {
      tally.elastic_energy += pair_result.energy(next, 0);
      tally.dissipated[kFriction] += pair_result.energy(next, 1);
    }
  }

  /// Particles [first, first + width), width <= chunk, in three loops: contacts and walls
  /// (scalar, in particle order), damping and integration (one SIMD loop), then the tallies,
  /// added in particle order. Every particle gets the same IEEE operations, and every tally the
  /// same additions in the same order, as with one particle at a time.
  GAVEL_SIMD_CLONES KOKKOS_INLINE_FUNCTION void advance(int first, int width,
                                                        const StepKinematics& kin,
                                                        StepTally& block_sum, int slot_shift,
                                                        int energy_shift) const {
    // locals, so that the compiler keeps them in registers (the sums keep their order)
    StepTally tally = block_sum;
    const Vector& x = position;
    double fx[chunk], fy[chunk], tau[chunk];
    double network[chunk]; // 1 if the disk has a ball-ball or ball-wall contact, else 0
    // Each pair's energies are booked once, by its lower-ID particle, after the energies of the
    // pairs of the particles before it and before its own wall energies: the pairs of the chunk
    // are contiguous, so they are added in one loop, cut only at a disk that touches a wall
    // (one loop exit per chunk, not one per disk; the sums keep their order and their bits).
    int next_pair = pair_start(first) - energy_shift;

    for (int l = 0; l < width; ++l) {
      const int i = first + l;
      double fxi = 0.0, fyi = 0.0, taui = 0.0;
      // ball-ball contacts: the pair pass's results, in row order (i's compact slots).
      // Branch-free: a pair that does not touch has zero results, and adding +-0 leaves the
      // sums' bits unchanged.
      double touching = 0.0;
      const int row_end = row_start(i + 1) - slot_shift;
      for (int k = row_start(i) - slot_shift; k < row_end; ++k) {
        fxi += pair_result.slot_force(k, 0);
        fyi += pair_result.slot_force(k, 1);
        taui += pair_result.slot_force(k, 2);
        touching += pair_result.slot_force(k, 3);
      }

      const WallDistances walls(x(i, 0), x(i, 1), kin);
      if (walls.nearest() < radius(i)) {
        addPairEnergies(next_pair, pair_start(i + 1) - energy_shift,
                        tally); // i's, before its walls
        addWalls(i, walls, fxi, fyi, touching, tally);
      }
      fx[l] = fxi;
      fy[l] = fyi;
      tau[l] = taui;
      network[l] = touching > 0.0 ? 1.0 : 0.0;
    }
    addPairEnergies(next_pair, pair_start(first + width) - energy_shift, tally);
    finishChunk(first, width, kin, fx, fy, tau, network, tally);
    block_sum = tally;
  }

  /// The distances of a disk's centre to the four walls (inward normals +x, -x, +y, -y) [m].
  struct WallDistances {
    double d[kWallCount];
    KOKKOS_INLINE_FUNCTION WallDistances(double xi, double yi, const StepKinematics& kin)
        : d{xi - kin.wall_position[kLeft], kin.wall_position[kRight] - xi,
            yi - kin.wall_position[kBottom], kin.wall_position[kTop] - yi} {}
    /// The distance to the nearest wall [m]: a disk of radius r touches a wall only if this is
    /// below r (exact: r - d > 0 iff r > d in IEEE arithmetic), so one test skips the wall loop
    /// for most disks.
    KOKKOS_INLINE_FUNCTION double nearest() const {
      const double nx = d[kLeft] < d[kRight] ? d[kLeft] : d[kRight];
      const double ny = d[kBottom] < d[kTop] ? d[kBottom] : d[kTop];
      return nx < ny ? nx : ny;
    }
  };

  /// Frictionless walls on disk i (docs/method.md section 2.2): their forces to fxi, fyi, their
  /// contacts to `touching`, their forces and energies to the tally, in wall order.
  KOKKOS_FORCEINLINE_FUNCTION void addWalls(int i, const WallDistances& walls, double& fxi,
                                            double& fyi, double& touching, StepTally& tally) const {
    const double ri = radius(i);
    for (int k = 0; k < kWallCount; ++k) {
      const double fn = wallNormalForce(walls.d[k], ri, wall_stiffness);
      if (fn > 0.0) {
        if (k == kLeft)
          fxi += fn;
        else if (k == kRight)
          fxi -= fn;
        else if (k == kBottom)
          fyi += fn;
        else
          fyi -= fn;
        tally.addWallForce(k, fn);
        tally.wall_contacts[k] += 1;
        touching += 1.0;
        tally.elastic_energy += 0.5 * fn * fn / wall_stiffness;
        if (walls.d[k] < 0.0) flag(kErrorEscaped, id(i));
      }
    }
  }

  /// Particles [first, first + width) once their contact and wall forces are known (fx, fy,
  /// tau, network per lane): damping and integration in one SIMD loop, then the tallies, added
  /// in particle order to `tally`. With forces_only, the forces only. Forced inline (as is
  /// addWalls): the SIMD clones of advance (GAVEL_SIMD_CLONES) must compile this loop for their
  /// own target; called out of line, GCC 12 runs it at the x86-64 baseline width.
  KOKKOS_FORCEINLINE_FUNCTION void finishChunk(int first, int width, const StepKinematics& kin,
                                               const double* fx, const double* fy,
                                               const double* tau, const double* network,
                                               StepTally& tally) const {
    const double dt = kin.dt;
    const Vector& x = position;
    const Vector& v = velocity;
    const Scalar& w = angular_velocity;
    if (forces_only) {
      for (int l = 0; l < width; ++l) {
        force(first + l, 0) = fx[l];
        force(first + l, 1) = fy[l];
        torque(first + l) = tau[l];
      }
      return;
    }

    double damping_term[chunk], kinetic[chunk], power[chunk], moved[chunk], finite[chunk];
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
    for (int l = 0; l < width; ++l) {
      const int i = first + l;
      const double xi = x(i, 0), yi = x(i, 1);
      const double vxi = v(i, 0), vyi = v(i, 1), wi = w(i);
      const double fxi = fx[l], fyi = fy[l], taui = tau[l];
      // Cundall local damping, the sign from the predicted on-step velocity (section 3.1)
      const double mi = mass(i), inertia_i = inertia(i);
      const double dt_over_m = dt / mi, dt_over_inertia = dt / inertia_i;
      const double dfx =
          -damping.translational * fabsd(fxi) * signOrZero(vxi + 0.5 * dt_over_m * fxi);
      const double dfy =
          -damping.translational * fabsd(fyi) * signOrZero(vyi + 0.5 * dt_over_m * fyi);
      const double dtau =
          -damping.rotational * fabsd(taui) * signOrZero(wi + 0.5 * dt_over_inertia * taui);
      // leapfrog kick and drift (docs/method.md section 3.2)
      const double vx_new = vxi + dt_over_m * (fxi + dfx);
      const double vy_new = vyi + dt_over_m * (fyi + dfy);
      const double w_new = wi + dt_over_inertia * (taui + dtau);
      const double x_new = xi + dt * vx_new;
      const double y_new = yi + dt * vy_new;
      // damping dissipation, exact for the discrete kinetic-energy theorem (section 7.3)
      damping_term[l] = dt * (dfx * 0.5 * (vxi + vx_new) + dfy * 0.5 * (vyi + vy_new) +
                              dtau * 0.5 * (wi + w_new));
      kinetic[l] = 0.5 * mi * (vx_new * vx_new + vy_new * vy_new) + 0.5 * inertia_i * w_new * w_new;
      power[l] = fxi * vx_new + fyi * vy_new + taui * w_new;
      finite[l] =
          (isFinite(x_new) && isFinite(y_new) && isFinite(w_new) && isFinite(fxi) && isFinite(fyi))
              ? 1.0
              : 0.0;

      position_out(i, 0) = x_new;
      position_out(i, 1) = y_new;
      velocity_out(i, 0) = vx_new;
      velocity_out(i, 1) = vy_new;
      angular_velocity_out(i) = w_new;
      force(i, 0) = fxi;
      force(i, 1) = fyi;
      torque(i) = taui;

      const double ddx = x_new - reference_position(i, 0);
      const double ddy = y_new - reference_position(i, 1);
      moved[l] = sqrtd(ddx * ddx + ddy * ddy) + (radius(i) - reference_radius(i));
    }

    for (int l = 0; l < width; ++l) {
      tally.dissipated[kDamping] -= damping_term[l];
      tally.kinetic_energy += kinetic[l];
      // disks in free flight (rattlers) feel no local damping: the gate may leave them out
      tally.kinetic_energy_network += network[l] != 0.0 ? kinetic[l] : 0.0;
      tally.power += power[l];
      if (finite[l] == 0.0) flag(kErrorNotFinite, id(first + l));
      if (moved[l] > tally.max_displacement) tally.max_displacement = moved[l];
    }
  }
};

} // namespace gavel::kernels
