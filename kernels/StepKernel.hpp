#pragma once
/// \file StepKernel.hpp
/// One fused DEM step per particle (docs/method.md section 11): ball-ball contacts from the
/// Verlet list (section 2.1 there), ball-wall contacts (2.2), Cundall local damping (3.1),
/// leapfrog kick and drift (3.2), and the step's tallies (7), then the controller (Control.hpp).
/// Section numbers in this file are those of docs/method.md.
///
/// Layout and determinism (docs/method.md section 10.4): full neighbour rows plus a half list of
/// the same pairs (NeighborList.hpp). A step is two passes. The pair pass evaluates every listed
/// pair once, in its canonical frame (a = lower global ID), stores the new F_t (kept per pair
/// between rebuilds) and the energies per pair, and writes the forces and torques into both slots
/// of the pair in the compact rows (f_a to a's slot, f_b = -f_a to b's). The particle pass reads
/// its own row in slot order, with no indirection, and integrates; after each batch the host writes
/// F_t back into both slots of the rows. Each particle accumulates only its own force and torque,
/// in the order of its row, with no atomics; the sums are the same IEEE operations, in the same
/// order, as when each particle evaluated its contacts itself. Particles are processed in fixed
/// blocks (one team each); the block tallies are reduced in block order by the controller, so
/// results do not depend on the thread count. Positions and velocities are updated in place by the
/// particle pass (no pair still to be evaluated reads them, and each particle writes only its own);
/// a step skipped because the batch was stopped writes nothing.
///
/// On CUDA the two passes are two launches over all pairs and all particles. On the host
/// backends they are fused (WavefrontStep, plan in Wavefront.hpp): each thread walks its
/// segment of blocks, evaluates the pairs of a block and integrates every block whose last
/// pair is done, so the pair results are read back from cache; blocks shared by two segments
/// are integrated by a second launch. The arithmetic and its order are the same either way.
#include "kernels/ContactLaw.hpp"
#include "kernels/Control.hpp"
#include "kernels/NeighborList.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepTally.hpp"
#include "kernels/Wavefront.hpp"
#include <Kokkos_Core.hpp>
#include <climits>
#include <type_traits>

/// GAVEL_SIMD_CLONES: the two SIMD loops of a step (the contact law over a chunk of pairs, the
/// integration over a chunk of disks) are compiled for AVX-512, AVX2 and the x86-64 baseline,
/// and the loader picks the widest the CPU has (GCC function multiversioning), so a portable
/// build runs as wide as a -march=native one. The clones give the same bits: the operations
/// are the same IEEE ones lane by lane, with no contraction and no reassociation (GavelWarnings
/// .cmake). Not for CUDA builds, nor when the target already has AVX2 (GAVEL_NATIVE).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__) &&       \
    !defined(KOKKOS_ENABLE_CUDA) && !defined(GAVEL_NO_SIMD_CLONES)
#define GAVEL_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define GAVEL_SIMD_CLONES
#endif

namespace gavel {
namespace kernels {

/// Team and block sizes per backend: host teams have one thread that walks a block in order.
template <class ExecSpace>
struct StepLaunch {
  static constexpr int team_size = 1;
  static constexpr int block_size = 256;      ///< particles per block (host)
  static constexpr int pair_block_size = 512; ///< pairs per block of the pair pass (host)
  static constexpr int pair_chunk = 16;       ///< pairs evaluated together (one SIMD loop, host)
  static constexpr int particle_chunk = 16;   ///< particles integrated together (host)
};
#ifdef KOKKOS_ENABLE_CUDA
template <>
struct StepLaunch<Kokkos::Cuda> {
  static constexpr int team_size = 128;
  static constexpr int block_size = 128;      ///< one particle per thread
  static constexpr int pair_block_size = 128; ///< one pair per thread
  static constexpr int pair_chunk = 1;
  static constexpr int particle_chunk = 1;
};
#endif

struct DampingParameters {
  double translational = 0.05; ///< alpha for x, y [1]
  double rotational = 0.05;    ///< alpha for theta [1]
};

/// What the pair pass leaves for the particle pass. Forces go to both slots of the pair in the
/// compact rows (NeighborList::pair_target), so that each particle then reads its own row in
/// order, without indirection; the energies are kept per pair, booked by the a side.
template <class MemorySpace>
struct PairResults {
  /// per compact slot of particle i: the force on i from the partner, x and y [N], the torque
  /// on i [N m], 1 if the disks touch (else 0) [1]
  Kokkos::View<double* [4], MemorySpace> slot_force;
  Kokkos::View<double* [2], MemorySpace> energy; ///< per pair: elastic energy, dD_f [J]

  void allocate(int pairs, int slots) {
    if (pairCapacity() < pairs)
      energy = Kokkos::View<double* [2], MemorySpace>("gavel::PairResults::energy", pairs);
    if (slotCapacity() < slots)
      slot_force = Kokkos::View<double* [4], MemorySpace>("gavel::PairResults::slot_force", slots);
  }
  int pairCapacity() const { return static_cast<int>(energy.extent(0)); }
  int slotCapacity() const { return static_cast<int>(slot_force.extent(0)); }
};

/// Pass 1 of a step: every pair of the half list once, in its canonical frame (a = lower ID).
/// Reads x^n, v^{n-1/2}, w^{n-1/2} and the pair's F_t; writes F_t back and the pair's results
/// into `result`: the energies in pair order, f_a, tau_a into a's slot and f_b = -f_a, tau_b into
/// b's slot of the compact rows. On the host, blocks
/// of pairs are cut into chunks whose operands are gathered into local arrays, so the branch-free
/// contact law runs as a SIMD loop.
template <class ExecSpace, class MemorySpace>
struct PairFunctor {
  using Vector = typename ParticleState<MemorySpace>::Vector;
  using Scalar = typename ParticleState<MemorySpace>::Scalar;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  using Launch = StepLaunch<ExecSpace>;
  static constexpr int chunk = Launch::pair_chunk;

  Vector position;         ///< x^n [m]
  Vector velocity;         ///< v^{n-1/2} [m/s]
  Scalar angular_velocity; ///< w^{n-1/2} [rad/s]
  Scalar radius;
  Kokkos::View<int*, MemorySpace> id;
  Kokkos::View<int* [2], MemorySpace> pair;
  Kokkos::View<int* [2], MemorySpace> target;          ///< compact slots of a and b
  Kokkos::View<double*, MemorySpace> tangential_force; ///< F_t per pair [N]
  PairResults<MemorySpace> result;
  Kokkos::View<ControlState, MemorySpace> control;
  Kokkos::View<int*, MemorySpace> errors;
  LinearSpringCoulomb law;
  int pairs = 0;
  int forces_only = 0; ///< non-zero: F_t is stored back unchanged (StepFunctor::forces_only)

  KOKKOS_INLINE_FUNCTION void operator()(member_type const& team) const {
    const StepKinematics kin = control().kinematics;
    if (kin.stop) return;
    const int begin = team.league_rank() * Launch::pair_block_size;
    const int end =
        (begin + Launch::pair_block_size < pairs) ? begin + Launch::pair_block_size : pairs;
    evaluate(team, begin, end, kin.dt, 0);
  }

  /// Pairs [begin, end) by the team, in chunks; their energies go to entries p - energy_shift.
  KOKKOS_INLINE_FUNCTION void evaluate(member_type const& team, int begin, int end, double dt,
                                       int energy_shift) const {
    const int chunks = (end - begin + chunk - 1) / chunk;
    Kokkos::parallel_for(Kokkos::TeamThreadRange(team, 0, chunks), [&](int k) {
      const int first = begin + k * chunk;
      evaluateChunk(first, (first + chunk < end ? first + chunk : end) - first, dt, energy_shift);
    });
  }

  /// Pairs [first, first + width), width <= chunk.
  GAVEL_SIMD_CLONES KOKKOS_INLINE_FUNCTION void evaluateChunk(int first, int width, double dt,
                                                              int energy_shift) const {
    const Vector& x = position;
    const Vector& v = velocity;
    const Scalar& w = angular_velocity;
    // gather: lanes past `width` repeat the last pair (their results are not stored)
    // x and y (vx and vy) of a lane side by side, as in the Views: one 16-byte load and store
    double xa[chunk][2], xb[chunk][2], va[chunk][2], vb[chunk][2];
    double ra[chunk], rb[chunk], wa[chunk], wb[chunk], ft[chunk];
    for (int l = 0; l < chunk; ++l) {
      const int p = first + (l < width ? l : width - 1);
      const int a = pair(p, 0), b = pair(p, 1);
      xa[l][0] = x(a, 0);
      xa[l][1] = x(a, 1);
      xb[l][0] = x(b, 0);
      xb[l][1] = x(b, 1);
      ra[l] = radius(a);
      rb[l] = radius(b);
      va[l][0] = v(a, 0);
      va[l][1] = v(a, 1);
      vb[l][0] = v(b, 0);
      vb[l][1] = v(b, 1);
      wa[l] = w(a);
      wb[l] = w(b);
      ft[l] = tangential_force(p);
    }
    double fx[chunk], fy[chunk], ta[chunk], tb[chunk], ft_new[chunk], elastic[chunk], slip[chunk];
    double overlap[chunk];
    double touching[chunk];
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
    for (int l = 0; l < chunk; ++l) {
      const PairContact c =
          law.evaluate(xa[l][0], xa[l][1], xb[l][0], xb[l][1], ra[l], rb[l], va[l][0], va[l][1],
                       vb[l][0], vb[l][1], wa[l], wb[l], ft[l], dt);
      fx[l] = c.force_x;
      fy[l] = c.force_y;
      ta[l] = c.torque_a;
      tb[l] = c.torque_b;
      ft_new[l] = forces_only ? ft[l] : c.tangential_force;
      elastic[l] = c.elastic_energy;
      slip[l] = c.slip_dissipation;
      touching[l] = c.touching ? 1.0 : 0.0;
      overlap[l] = c.overlap - (ra[l] < rb[l] ? ra[l] : rb[l]); // > 0: overlap beyond a radius
    }
    // what is kept per pair (F_t, the energies) is contiguous in p: a full chunk stores it as
    // vectors (host layouts)
    using EnergyView = decltype(result.energy);
    if constexpr (chunk > 1 &&
                  std::is_same<typename EnergyView::array_layout, Kokkos::LayoutRight>::value) {
      if (width == chunk) {
        double* const kept_ft = &tangential_force(first);
        double* const kept_energy = &result.energy(first - energy_shift, 0);
#if defined(_OPENMP) && !defined(__CUDA_ARCH__)
#pragma omp simd
#endif
        for (int l = 0; l < chunk; ++l) {
          kept_ft[l] = ft_new[l];
          kept_energy[2 * l] = elastic[l];
          kept_energy[2 * l + 1] = slip[l];
        }
      } else {
        storeKept(first, width, energy_shift, ft_new, elastic, slip);
      }
    } else {
      storeKept(first, width, energy_shift, ft_new, elastic, slip);
    }
    double worst_overlap = 0.0; // one test per chunk for the rare overlap beyond a radius
    for (int l = 0; l < width; ++l) {
      const int p = first + l;
      const int ka = target(p, 0), kb = target(p, 1);
      result.slot_force(ka, 0) = fx[l];
      result.slot_force(ka, 1) = fy[l];
      result.slot_force(ka, 2) = ta[l];
      result.slot_force(ka, 3) = touching[l];
      result.slot_force(kb, 0) = -fx[l];
      result.slot_force(kb, 1) = -fy[l];
      result.slot_force(kb, 2) = tb[l];
      result.slot_force(kb, 3) = touching[l];
      worst_overlap = overlap[l] > worst_overlap ? overlap[l] : worst_overlap;
    }
    if (worst_overlap > 0.0)
      for (int l = 0; l < width; ++l)
        if (overlap[l] > 0.0)
          Kokkos::atomic_fetch_min(&errors(kErrorOverlap), id(pair(first + l, 0)));
  }

  /// F_t and the energies of pairs [first, first + width), one at a time.
  KOKKOS_INLINE_FUNCTION void storeKept(int first, int width, int energy_shift,
                                        double const* ft_new, double const* elastic,
                                        double const* slip) const {
    for (int l = 0; l < width; ++l) {
      const int p = first + l;
      result.energy(p - energy_shift, 0) = elastic[l];
      result.energy(p - energy_shift, 1) = slip[l];
      tangential_force(p) = ft_new[l];
    }
  }
};

/// Pass 2 of a step, per particle: contact results from the pair pass, walls, damping,
/// integration and the step's tallies.
template <class ExecSpace, class MemorySpace>
struct StepFunctor {
  using Vector = typename ParticleState<MemorySpace>::Vector;
  using Scalar = typename ParticleState<MemorySpace>::Scalar;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  static constexpr int chunk = StepLaunch<ExecSpace>::particle_chunk;

  // x^n, v^{n-1/2}, w^{n-1/2}, updated in place to x^{n+1}, v^{n+1/2}, w^{n+1/2} (the pair pass
  // that read them has finished; each particle writes only its own)
  Vector position;
  Vector velocity;
  Scalar angular_velocity;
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

  KOKKOS_INLINE_FUNCTION void operator()(member_type const& team) const {
    const StepKinematics kin = control().kinematics;
    if (kin.stop) return;
    integrate(team, team.league_rank(), kin, 0, 0);
  }

  /// Block m by the team; its results are read from slot k - slot_shift and energy entry
  /// p - energy_shift (WavefrontPlan; 0 for the compact layout).
  KOKKOS_INLINE_FUNCTION void integrate(member_type const& team, int m, StepKinematics const& kin,
                                        int slot_shift, int energy_shift) const {
    const int begin = m * block_size;
    const int end = (begin + block_size < n) ? begin + block_size : n;
    const int chunks = (end - begin + chunk - 1) / chunk;
    StepTally block;
    Kokkos::parallel_reduce(
        Kokkos::TeamThreadRange(team, 0, chunks),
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
      tally.friction_increment += pair_result.energy(next, 1);
    }
  }

  /// Particles [first, first + width), width <= chunk, in three loops: contacts and walls
  /// (scalar, in particle order), damping and integration (one SIMD loop), then the tallies,
  /// added in particle order. Every particle gets the same IEEE operations, and every tally the
  /// same additions in the same order, as with one particle at a time.
  GAVEL_SIMD_CLONES KOKKOS_INLINE_FUNCTION void advance(int first, int width,
                                                        StepKinematics const& kin,
                                                        StepTally& block_sum, int slot_shift,
                                                        int energy_shift) const {
    const double dt = kin.dt;
    // locals, so that the compiler keeps them in registers (the sums keep their order)
    StepTally tally = block_sum;
    const double wall_left = kin.wall_position[kLeft], wall_right = kin.wall_position[kRight];
    const double wall_bottom = kin.wall_position[kBottom], wall_top = kin.wall_position[kTop];
    const Vector& x = position;
    const Vector& v = velocity;
    const Scalar& w = angular_velocity;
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

      // frictionless walls, inward normals +x, -x, +y, -y. Most disks touch none: one test on
      // the nearest wall skips the loop (exact: r - d > 0 iff r > d in IEEE arithmetic).
      const double xi = x(i, 0), yi = x(i, 1), ri = radius(i);
      const double distance[kWallCount] = {xi - wall_left, wall_right - xi, yi - wall_bottom,
                                           wall_top - yi};
      const double nearest_x =
          distance[kLeft] < distance[kRight] ? distance[kLeft] : distance[kRight];
      const double nearest_y =
          distance[kBottom] < distance[kTop] ? distance[kBottom] : distance[kTop];
      if ((nearest_x < nearest_y ? nearest_x : nearest_y) < ri) {
        addPairEnergies(next_pair, pair_start(i + 1) - energy_shift,
                        tally); // i's, before its walls
        for (int k = 0; k < kWallCount; ++k) {
          const double fn = wallNormalForce(distance[k], ri, wall_stiffness);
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
            if (distance[k] < 0.0) flag(kErrorEscaped, id(i));
          }
        }
      }
      fx[l] = fxi;
      fy[l] = fyi;
      tau[l] = taui;
      network[l] = touching > 0.0 ? 1.0 : 0.0;
    }
    addPairEnergies(next_pair, pair_start(first + width) - energy_shift, tally);

    if (forces_only) {
      for (int l = 0; l < width; ++l) {
        force(first + l, 0) = fx[l];
        force(first + l, 1) = fy[l];
        torque(first + l) = tau[l];
      }
      block_sum = tally;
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

      position(i, 0) = x_new;
      position(i, 1) = y_new;
      velocity(i, 0) = vx_new;
      velocity(i, 1) = vy_new;
      angular_velocity(i) = w_new;
      force(i, 0) = fxi;
      force(i, 1) = fyi;
      torque(i) = taui;

      const double ddx = x_new - reference_position(i, 0);
      const double ddy = y_new - reference_position(i, 1);
      moved[l] = sqrtd(ddx * ddx + ddy * ddy) + (radius(i) - reference_radius(i));
    }

    for (int l = 0; l < width; ++l) {
      tally.damping_increment -= damping_term[l];
      tally.kinetic_energy += kinetic[l];
      // disks in free flight (rattlers) feel no local damping: the gate may leave them out
      tally.kinetic_energy_network += network[l] != 0.0 ? kinetic[l] : 0.0;
      tally.power += power[l];
      if (finite[l] == 0.0) flag(kErrorNotFinite, id(first + l));
      if (moved[l] > tally.max_displacement) tally.max_displacement = moved[l];
    }
    block_sum = tally;
  }
};

/// The fused step of the host backends (Wavefront.hpp): one team per segment walks its pair
/// blocks in order and integrates each block as soon as its last pair block is done; a second
/// launch integrates the deferred blocks. The pair and particle code is PairFunctor's and
/// StepFunctor's, with the plan's result layout.
template <class ExecSpace, class MemorySpace>
struct WavefrontStep {
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  struct Segments {};
  struct Deferred {};
  PairFunctor<ExecSpace, MemorySpace> pairs;
  StepFunctor<ExecSpace, MemorySpace> particles;
  WavefrontPlan<MemorySpace> plan;

  KOKKOS_INLINE_FUNCTION void operator()(Segments, member_type const& team) const {
    const StepKinematics kin = particles.control().kinematics;
    if (kin.stop) return;
    const int t = team.league_rank();
    const int block_size = particles.block_size, n = particles.n;
    for (int j = plan.segment_start(t); j < plan.segment_start(t + 1); ++j) {
      prefetchBlock(j + plan.lookahead);
      const int end = (j + 1) * block_size < n ? (j + 1) * block_size : n;
      pairs.evaluate(team, particles.pair_start(j * block_size), particles.pair_start(end), kin.dt,
                     plan.energy_shift(j));
      for (int q = plan.after_start(j); q < plan.after_start(j + 1); ++q) {
        const int m = plan.after(q);
        particles.integrate(team, m, kin, plan.slot_shift(m), plan.energy_shift(m));
      }
    }
  }

  /// Asks for the particles of block m that the pair pass gathers (x, v, w, r): the first pair
  /// block that touches them comes `lookahead` blocks later, and in cell order they are not read
  /// in a pattern the hardware prefetcher follows.
  KOKKOS_INLINE_FUNCTION void prefetchBlock(int m) const {
#if defined(__GNUC__) && !defined(__CUDA_ARCH__)
    const int n = particles.n;
    const int begin = m * particles.block_size;
    if (begin >= n) return;
    const int end = begin + particles.block_size < n ? begin + particles.block_size : n;
    constexpr int line = 64 / sizeof(double); // doubles per cache line
    for (int i = begin; i < end; i += line / 2) {
      __builtin_prefetch(&pairs.position(i, 0));
      __builtin_prefetch(&pairs.velocity(i, 0));
    }
    for (int i = begin; i < end; i += line) {
      __builtin_prefetch(&pairs.angular_velocity(i));
      __builtin_prefetch(&pairs.radius(i));
    }
#else
    (void)m;
#endif
  }

  KOKKOS_INLINE_FUNCTION void operator()(Deferred, member_type const& team) const {
    const StepKinematics kin = particles.control().kinematics;
    if (kin.stop) return;
    const int m = plan.deferred(team.league_rank());
    particles.integrate(team, m, kin, plan.slot_shift(m), plan.energy_shift(m));
  }
};

/// The passes of a step, launched in order on one execution space instance: the fused step
/// when a plan is set (host backends), else the pair pass and then the particle pass.
template <class ExecSpace, class MemorySpace>
struct StepKernels {
  using Launch = StepLaunch<ExecSpace>;
  PairFunctor<ExecSpace, MemorySpace> pairs;
  StepFunctor<ExecSpace, MemorySpace> particles;
  WavefrontPlan<MemorySpace> plan; ///< segments == 0: two passes

  int pairBlocks() const {
    return (pairs.pairs + Launch::pair_block_size - 1) / Launch::pair_block_size;
  }
  int particleBlocks() const { return (particles.n + Launch::block_size - 1) / Launch::block_size; }
  /// Contacts and walls only, no change of state (the benchmark's split of a step).
  void setForcesOnly(bool on) { pairs.forces_only = particles.forces_only = on ? 1 : 0; }
  void setControl(Kokkos::View<ControlState, MemorySpace> const& control,
                  Kokkos::View<StepTally*, MemorySpace> const& block_tally,
                  Kokkos::View<int*, MemorySpace> const& errors) {
    pairs.control = particles.control = control;
    pairs.errors = particles.errors = errors;
    particles.block_tally = block_tally;
  }

  void launch(ExecSpace const& space) const {
    if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemorySpace>::accessible) {
      if (plan.segments > 0) {
        using Fused = WavefrontStep<ExecSpace, MemorySpace>;
        const Fused fused{pairs, particles, plan};
        Kokkos::parallel_for("gavel::StepKernel(fused)",
                             Kokkos::TeamPolicy<ExecSpace, typename Fused::Segments>(
                                 space, plan.segments, Launch::team_size),
                             fused);
        if (plan.deferred_blocks > 0)
          Kokkos::parallel_for("gavel::StepKernel(deferred)",
                               Kokkos::TeamPolicy<ExecSpace, typename Fused::Deferred>(
                                   space, plan.deferred_blocks, Launch::team_size),
                               fused);
        return;
      }
    }
    const int pair_blocks = pairBlocks();
    if (pair_blocks > 0)
      Kokkos::parallel_for("gavel::PairKernel",
                           Kokkos::TeamPolicy<ExecSpace>(space, pair_blocks, Launch::team_size),
                           pairs);
    Kokkos::parallel_for("gavel::StepKernel",
                         Kokkos::TeamPolicy<ExecSpace>(space, particleBlocks(), Launch::team_size),
                         particles);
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
