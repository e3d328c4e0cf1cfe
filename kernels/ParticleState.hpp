#pragma once
/// \file ParticleState.hpp
/// Per-particle state in Kokkos Views, templated on the memory space.
/// A step updates positions, velocities and angular velocities in place (the two passes; the
/// row step of RowPass.hpp writes them into a second state and the host swaps the Views): its
/// pair pass reads
/// x^n, v^{n-1/2}, w^{n-1/2} of every particle, and only after it has finished does the particle
/// pass write each particle's own x^{n+1}, v^{n+1/2}, w^{n+1/2} (kernels/StepKernel.hpp).
#include <Kokkos_Core.hpp>
#include <cstdint>
#include <string>

namespace gavel::kernels {

template <class MemorySpace>
struct ParticleState {
  using memory_space = MemorySpace;
  using Vector = Kokkos::View<double* [2], Kokkos::LayoutRight, MemorySpace>;
  using Scalar = Kokkos::View<double*, MemorySpace>;
  using Index = Kokkos::View<int*, MemorySpace>;

  Vector position;           ///< x^n, relative to the box centre [m]
  Vector velocity;           ///< v^{n-1/2} [m/s]
  Scalar angular_velocity;   ///< w^{n-1/2} [rad/s]
  Scalar radius;             ///< r [m]
  Scalar mass;               ///< m = rho pi r^2 (unit thickness) [kg]
  Scalar inertia;            ///< I = m r^2 / 2 [kg m^2]
  Vector force;              ///< contact + wall force at x^n, before damping [N]
  Scalar torque;             ///< contact torque at x^n, before damping [N m]
  Index id;                  ///< global particle ID, 0..N-1, invariant under reordering
  Vector reference_position; ///< x at the last neighbour-list build [m]
  Scalar reference_radius;   ///< r at the last neighbour-list build [m]

  ParticleState() = default;
  explicit ParticleState(int n) { allocate(n); }

  int size() const { return static_cast<int>(radius.extent(0)); }

  void allocate(int n) {
    position = Vector("gavel::ParticleState::position", n);
    velocity = Vector("gavel::ParticleState::velocity", n);
    angular_velocity = Scalar("gavel::ParticleState::angular_velocity", n);
    radius = Scalar("gavel::ParticleState::radius", n);
    mass = Scalar("gavel::ParticleState::mass", n);
    inertia = Scalar("gavel::ParticleState::inertia", n);
    force = Vector("gavel::ParticleState::force", n);
    torque = Scalar("gavel::ParticleState::torque", n);
    id = Index("gavel::ParticleState::id", n);
    reference_position = Vector("gavel::ParticleState::reference_position", n);
    reference_radius = Scalar("gavel::ParticleState::reference_radius", n);
  }
};

} // namespace gavel::kernels
