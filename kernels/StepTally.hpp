#pragma once
/// \file StepTally.hpp
/// What one step reduces over the particles: energies, wall forces, the displacement that
/// drives neighbour-list rebuilds. Reduced in fixed order (per block, then over blocks in
/// block order), so that the result does not depend on the number of threads.
#include <Kokkos_Core.hpp>

namespace gavel {
namespace kernels {

enum WallIndex : int { kLeft = 0, kRight = 1, kBottom = 2, kTop = 3, kWallCount = 4 };

struct StepTally {
  double elastic_energy = 0.0;     ///< U^n: ball-ball (i < j) and ball-wall springs [J]
  double friction_increment = 0.0; ///< dD_f of this step [J]
  double damping_increment = 0.0;  ///< dD_d of this step [J]
  double kinetic_energy = 0.0;     ///< E_K^{n+1/2} = sum m v^2/2 + I w^2/2 [J]
  double kinetic_energy_network = 0.0; ///< the same over disks with a contact at step n [J]
  double power = 0.0;              ///< sum F_c.v^{n+1/2} + tau w^{n+1/2} (on-step E_K) [W]
  double wall_force[kWallCount] = {0.0, 0.0, 0.0, 0.0}; ///< |force of particles on wall w| [N]
  int wall_contacts[kWallCount] = {0, 0, 0, 0};         ///< contacts on wall w
  double max_displacement = 0.0; ///< max |x - x_ref| + (r - r_ref) [m]

  KOKKOS_INLINE_FUNCTION void operator+=(StepTally const& o) {
    elastic_energy += o.elastic_energy;
    friction_increment += o.friction_increment;
    damping_increment += o.damping_increment;
    kinetic_energy += o.kinetic_energy;
    kinetic_energy_network += o.kinetic_energy_network;
    power += o.power;
    for (int w = 0; w < kWallCount; ++w) {
      wall_force[w] += o.wall_force[w];
      wall_contacts[w] += o.wall_contacts[w];
    }
    if (o.max_displacement > max_displacement) max_displacement = o.max_displacement;
  }
#if KOKKOS_VERSION < 40000
  // Kokkos 3.x joins reductions through volatile references.
  KOKKOS_INLINE_FUNCTION void operator+=(volatile StepTally const& o) volatile {
    elastic_energy = elastic_energy + o.elastic_energy;
    friction_increment = friction_increment + o.friction_increment;
    damping_increment = damping_increment + o.damping_increment;
    kinetic_energy = kinetic_energy + o.kinetic_energy;
    kinetic_energy_network = kinetic_energy_network + o.kinetic_energy_network;
    power = power + o.power;
    for (int w = 0; w < kWallCount; ++w) {
      wall_force[w] = wall_force[w] + o.wall_force[w];
      wall_contacts[w] = wall_contacts[w] + o.wall_contacts[w];
    }
    if (o.max_displacement > max_displacement) max_displacement = o.max_displacement;
  }
#endif
};

} // namespace kernels
} // namespace gavel

namespace Kokkos {
template <>
struct reduction_identity<gavel::kernels::StepTally> {
  KOKKOS_FORCEINLINE_FUNCTION static gavel::kernels::StepTally sum() {
    return gavel::kernels::StepTally();
  }
};
} // namespace Kokkos
