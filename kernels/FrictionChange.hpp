#pragma once
/// \file FrictionChange.hpp
/// A change of the friction coefficient mu between steps (the preparation's mu_comp, then the
/// loading's mu): every stored tangential force is clipped to the new Coulomb cap mu F_n at once,
/// and the spring energy the clipping releases is returned, to be booked as friction
/// dissipation (docs/method.md section 7.2).
#include "kernels/BlockReduce.hpp"
#include "kernels/ContactLaw.hpp"
#include "kernels/Math.hpp"
#include "kernels/NeighborList.hpp"
#include "kernels/ParticleState.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

/// Clips F_t in every slot of the rows to [-mu F_n, mu F_n], mu = law.p.friction and F_n from
/// law.normalForce at the current positions; returns the released energy
/// sum (F_t_old^2 - F_t^2) / (2 k_t) over pairs, each booked once by its lower-ID side [J].
/// The rows' slots only: the caller reloads the half list's copy (loadPairHistory).
template <class ExecSpace, class MemorySpace>
double clipTangentialHistory(const ExecSpace& space, const ParticleState<MemorySpace>& particles,
                             const NeighborList<MemorySpace>& list,
                             const LinearSpringCoulomb& law) {
  auto pos = particles.position;
  auto radius = particles.radius;
  auto id = particles.id;
  auto count = list.count;
  auto partner = list.partner;
  auto partner_id = list.partner_id;
  auto ft = list.tangential_force;
  const double mu = law.p.friction, kt = law.p.tangential_stiffness;
  return blockReduce<double>(
      space, particles.size(),
      KOKKOS_LAMBDA(int i, double& sum) {
        for (int s = 0; s < count(i); ++s) {
          const int j = partner(i, s);
          const double dx = pos(j, 0) - pos(i, 0), dy = pos(j, 1) - pos(i, 1);
          const double fn = law.normalForce(dx * dx + dy * dy, radius(i) + radius(j));
          const double cap = mu * fn;
          const double old = ft(i, s);
          if (fabsd(old) > cap) {
            const double clipped = old > 0.0 ? cap : -cap;
            ft(i, s) = clipped;
            if (id(i) < partner_id(i, s)) sum += 0.5 * (old * old - clipped * clipped) / kt;
          }
        }
      },
      "gavel::System::setFriction");
}

} // namespace gavel::kernels
