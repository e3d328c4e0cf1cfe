#pragma once
/// \file Rescale.hpp
/// Size changes of the sample between steps: the preparation's radius inflation (radii grow at
/// constant density) and its final change of length scale (docs/method.md section 5.5).
#include "kernels/NeighborList.hpp"
#include "kernels/ParticleState.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

/// Multiplies every radius by `factor` [1], the mass by factor^2 and the moment of inertia by
/// factor^4 (constant density of disks of unit thickness).
template <class ExecSpace, class MemorySpace>
void scaleRadii(const ExecSpace& space, const ParticleState<MemorySpace>& particles,
                double factor) {
  auto radius = particles.radius;
  auto mass = particles.mass;
  auto inertia = particles.inertia;
  const double f2 = factor * factor;
  Kokkos::parallel_for(
      "gavel::System::scaleRadii", Kokkos::RangePolicy<ExecSpace>(space, 0, particles.size()),
      KOKKOS_LAMBDA(int i) {
        radius(i) *= factor;
        mass(i) *= f2;
        inertia(i) *= f2 * f2;
      });
}

/// Multiplies every position, reference position, radius, reference radius and F_t in the
/// rows' slots by `factor` [1], the masses by `mass_factor` [1] and the moments of inertia by
/// mass_factor factor^2. The half list's copy of F_t is not touched (loadPairHistory).
template <class ExecSpace, class MemorySpace>
void scaleGeometry(const ExecSpace& space, const ParticleState<MemorySpace>& particles,
                   const NeighborList<MemorySpace>& list, double factor, double mass_factor) {
  auto pos = particles.position;
  auto ref = particles.reference_position;
  auto radius = particles.radius;
  auto ref_r = particles.reference_radius;
  auto mass = particles.mass;
  auto inertia = particles.inertia;
  auto ft = list.tangential_force;
  const int cap = list.capacity;
  Kokkos::parallel_for(
      "gavel::System::scaleGeometry", Kokkos::RangePolicy<ExecSpace>(space, 0, particles.size()),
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
}

} // namespace gavel::kernels
