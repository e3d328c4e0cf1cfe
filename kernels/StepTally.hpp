#pragma once
/// \file StepTally.hpp
/// What one step reduces over the particles: energies, wall forces, the displacement that
/// drives neighbour-list rebuilds. Reduced in fixed order (per block, then over blocks in
/// block order), so that the result does not depend on the number of threads.
#include "kernels/EnergyBook.hpp"
#include <Kokkos_Core.hpp>
#include <cstdint>

namespace gavel::kernels {

enum WallIndex : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3, kWallCount = 4 };

struct StepTally {
  double elastic_energy = 0.0;         ///< U^n: ball-ball (i < j) and ball-wall springs [J]
  Dissipation<double> dissipated;      ///< dD_f, dD_d of this step [J]
  double kinetic_energy = 0.0;         ///< E_K^{n+1/2} = sum m v^2/2 + I w^2/2 [J]
  double kinetic_energy_network = 0.0; ///< the same over disks with a contact at step n [J]
  double power = 0.0;                  ///< sum F_c.v^{n+1/2} + tau w^{n+1/2} (on-step E_K) [W]
  /// |force of particles on wall w| as an exact fixed-point sum, (hi + lo 2^-32) 2^-32 N: integer
  /// additions are associative, so the total has the same bits whatever the order of the
  /// reduction (block size, team size, backend), and it is the exact sum of the contact forces
  /// down to 2^-64 N, rounded once. The servo acts on it; with a floating-point sum the host and
  /// device trajectories would part at the last bit after one step. Range: |F_w| < 2^32 N.
  /// Unsigned, so that a sum beyond the range (a sample blown apart, e.g. a strain rate of
  /// 1e300 /s, whose forces the kernel flags as an error in the same step) wraps instead of
  /// being undefined behaviour; inside the range the bits are those of a signed sum.
  std::uint64_t wall_force_hi[kWallCount] = {0, 0, 0, 0};
  std::uint64_t wall_force_lo[kWallCount] = {0, 0, 0, 0};
  int wall_contacts[kWallCount] = {0, 0, 0, 0}; ///< contacts on wall w
  double max_displacement = 0.0;                ///< max |x - x_ref| + (r - r_ref) [m]

  /// Adds one contact force 0 <= f < 2^31 N to wall w.
  KOKKOS_INLINE_FUNCTION void addWallForce(int w, double f) {
    // f 2^32, exact; clamped below 2^63 (a force that large has been flagged by the kernel)
    const double x = (f < 2147483647.0 ? f : 2147483647.0) * 4294967296.0;
    const std::uint64_t hi = static_cast<std::uint64_t>(x); // integer part (x >= 0)
    const double fraction = x - static_cast<double>(hi);    // exact, in [0, 1)
    wall_force_hi[w] += hi;
    wall_force_lo[w] +=
        static_cast<std::uint64_t>(fraction * 4294967296.0); // below 2^-64 N dropped
  }
  /// The wall force as a double [N].
  KOKKOS_INLINE_FUNCTION double wallForce(int w) const {
    const std::uint64_t carry = wall_force_lo[w] >> 32;
    const double hi = static_cast<double>(wall_force_hi[w] + carry);
    const double lo = static_cast<double>(wall_force_lo[w] & 0xffffffffULL);
    return (hi + lo * (1.0 / 4294967296.0)) * (1.0 / 4294967296.0);
  }

  KOKKOS_INLINE_FUNCTION void operator+=(const StepTally& o) {
    elastic_energy += o.elastic_energy;
    dissipated += o.dissipated;
    kinetic_energy += o.kinetic_energy;
    kinetic_energy_network += o.kinetic_energy_network;
    power += o.power;
    for (int w = 0; w < kWallCount; ++w) {
      wall_force_hi[w] += o.wall_force_hi[w];
      wall_force_lo[w] += o.wall_force_lo[w];
      wall_contacts[w] += o.wall_contacts[w];
    }
    if (o.max_displacement > max_displacement) max_displacement = o.max_displacement;
  }
#if KOKKOS_VERSION < 40000
  // Kokkos 3.x joins reductions through volatile references.
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile StepTally& o) volatile {
    elastic_energy = elastic_energy + o.elastic_energy;
    for (int k = 0; k < kDissipationChannels; ++k)
      dissipated.channel[k] = dissipated.channel[k] + o.dissipated.channel[k];
    kinetic_energy = kinetic_energy + o.kinetic_energy;
    kinetic_energy_network = kinetic_energy_network + o.kinetic_energy_network;
    power = power + o.power;
    for (int w = 0; w < kWallCount; ++w) {
      wall_force_hi[w] = wall_force_hi[w] + o.wall_force_hi[w];
      wall_force_lo[w] = wall_force_lo[w] + o.wall_force_lo[w];
      wall_contacts[w] = wall_contacts[w] + o.wall_contacts[w];
    }
    if (o.max_displacement > max_displacement) max_displacement = o.max_displacement;
  }
#endif
};

} // namespace gavel::kernels

namespace Kokkos {
template <>
struct reduction_identity<gavel::kernels::StepTally> {
  KOKKOS_FORCEINLINE_FUNCTION static gavel::kernels::StepTally sum() {
    return gavel::kernels::StepTally();
  }
};
} // namespace Kokkos
