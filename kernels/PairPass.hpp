#pragma once
/// \file PairPass.hpp
/// Pass 1 of a step (the layout and determinism argument is in StepKernel.hpp): every pair of
/// the half list once, in its canonical frame, through the contact law (ContactLaw.hpp); its
/// results go to both slots of the pair in the compact rows (PairResults). Section numbers are
/// those of docs/method.md.
#include "kernels/ContactLaw.hpp"
#include "kernels/Control.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepLaunch.hpp"
#include <Kokkos_Core.hpp>
#include <type_traits>

namespace gavel::kernels {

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

  KOKKOS_INLINE_FUNCTION void operator()(const member_type& team) const {
    const StepKinematics kin = control().kinematics;
    if (kin.stop) return;
    const int begin = team.league_rank() * Launch::pair_block_size;
    const int end =
        (begin + Launch::pair_block_size < pairs) ? begin + Launch::pair_block_size : pairs;
    evaluate(team, begin, end, kin.dt, 0);
  }

  /// Pairs [begin, end) by the team, in chunks; their energies go to entries p - energy_shift.
  KOKKOS_INLINE_FUNCTION void evaluate(const member_type& team, int begin, int end, double dt,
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
                                        const double* ft_new, const double* elastic,
                                        const double* slip) const {
    for (int l = 0; l < width; ++l) {
      const int p = first + l;
      result.energy(p - energy_shift, 0) = elastic[l];
      result.energy(p - energy_shift, 1) = slip[l];
      tangential_force(p) = ft_new[l];
    }
  }
};

} // namespace gavel::kernels
