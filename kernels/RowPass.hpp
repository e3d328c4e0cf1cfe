#pragma once
/// \file RowPass.hpp
/// The row step: a whole DEM step in one pass over the particles (StepKernel.hpp has the two
/// passes it replaces). Each particle walks its own full row of the Verlet list and evaluates
/// every contact of the row itself, in the pair's canonical frame (a = lower global ID), so each
/// contact is evaluated twice, once by each disk, with the same operands and so the same bits:
/// no pair results go through memory, no atomics. What a particle then does with its forces is
/// the particle pass's code (StepFunctor::addWalls, StepFunctor::finishChunk).
///
/// Same bits as the two passes: the particle sums f_a (or -f_a, exact) and tau_a (or tau_b)
/// of its slots in slot order, which is the order in which it sums the pair pass's results; it
/// books the energies of the pairs in which it is a (the tail of its row, from split(i) on, in
/// the half list's pair order) before its wall energies, which is the order of the particle
/// pass; and the tangential history of a pair is held in both of its slots, which the two
/// evaluations update to the same value.
///
/// Because a particle's neighbours read its x^n, v^{n-1/2}, w^{n-1/2} while it integrates,
/// the pass reads one buffer of each and writes the other (x^{n+1}, v^{n+1/2}, w^{n+1/2}); the
/// host alternates the two from one step to the next (RowStep::in, System::advance) and swaps
/// the state's Views after a batch of an odd number of steps. The tangential history lives in
/// the rows' slots (NeighborList::tangential_force) during a batch; the host reloads the half
/// list's copy after it (loadPairHistory).
///
/// Bytes per particle-step (docs/benchmarks.md counts them): the particle's own x, v, w, r, m,
/// I and references read once, x, v, w written to the other buffer, force and torque written;
/// per slot the partner index and F_t (read and written) and the partner's x, v, w, r, which
/// are mostly cache hits in cell order. The two passes add, per pair, the two slots' results
/// written and read back (4 doubles each way and slot) and the pair's energies and indices.
#include "kernels/ContactLaw.hpp"
#include "kernels/Control.hpp"
#include "kernels/ParticlePass.hpp"
#include "kernels/ParticleState.hpp"
#include "kernels/StepLaunch.hpp"
#include "kernels/StepTally.hpp"
#include "kernels/TeamReduce.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

/// One step of particle blocks (Launch::block_size particles per team, as the particle pass),
/// each particle evaluating its full row. `base` is the particle pass wired to the state, with
/// `base.position`, `base.velocity`, `base.angular_velocity` the buffers read this step and
/// the *_out Views the other buffers.
template <class ExecSpace, class MemorySpace>
struct RowStep {
  using Particles = StepFunctor<ExecSpace, MemorySpace>;
  using member_type = typename Particles::member_type;
  static constexpr int chunk = Particles::chunk;

  Particles base;
  Kokkos::View<int*, MemorySpace> count;                ///< slots in use per row
  Kokkos::View<int*, MemorySpace> split;                ///< first slot with partner ID > own
  Kokkos::View<int**, MemorySpace> partner;             ///< local index per slot
  Kokkos::View<double**, MemorySpace> tangential_force; ///< F_t per slot, canonical frame [N]
  LinearSpringCoulomb law;

  KOKKOS_INLINE_FUNCTION void operator()(const member_type& team) const {
    const StepKinematics kin = base.control().kinematics;
    if (kin.stop) return;
    const int m = team.league_rank();
    const int begin = m * base.block_size;
    const int end = (begin + base.block_size < base.n) ? begin + base.block_size : base.n;
    const int chunks = (end - begin + chunk - 1) / chunk;
    StepTally block;
    convergedTeamReduce<ExecSpace>(
        team, chunks,
        [&](int c, StepTally& tally) {
          const int first = begin + c * chunk;
          advance(first, (first + chunk < end ? first + chunk : end) - first, kin, tally);
        },
        block);
    Kokkos::single(Kokkos::PerTeam(team), [&]() { base.block_tally(m) = block; });
  }

  /// Particles [first, first + width), width <= chunk: their rows, walls, then the particle
  /// pass's integration and tallies.
  KOKKOS_INLINE_FUNCTION void advance(int first, int width, const StepKinematics& kin,
                                      StepTally& block_sum) const {
    StepTally tally = block_sum;
    const auto& x = base.position;
    const auto& v = base.velocity;
    const auto& w = base.angular_velocity;
    const auto& r = base.radius;
    const auto& id = base.id;
    double fx[chunk], fy[chunk], tau[chunk], network[chunk];
    for (int l = 0; l < width; ++l) {
      const int i = first + l;
      const int slots = count(i), own_from = split(i);
      double fxi = 0.0, fyi = 0.0, taui = 0.0, touching = 0.0;
      for (int s = 0; s < slots; ++s) {
        const int j = partner(i, s);
        const bool i_is_a = s >= own_from; // rows are sorted by partner ID
        const int a = i_is_a ? i : j, b = i_is_a ? j : i;
        const double ft = tangential_force(i, s);
        const PairContact c = law.evaluate(x(a, 0), x(a, 1), x(b, 0), x(b, 1), r(a), r(b), v(a, 0),
                                           v(a, 1), v(b, 0), v(b, 1), w(a), w(b), ft, kin.dt);
        tangential_force(i, s) = base.forces_only ? ft : c.tangential_force;
        // f_b = -f_a exactly; adding +-0 for a pair that does not touch leaves the bits
        fxi += i_is_a ? c.force_x : -c.force_x;
        fyi += i_is_a ? c.force_y : -c.force_y;
        taui += i_is_a ? c.torque_a : c.torque_b;
        touching += c.touching ? 1.0 : 0.0;
        if (i_is_a) { // booked once, by a, in the half list's order
          tally.elastic_energy += c.elastic_energy;
          tally.dissipated[kFriction] += c.slip_dissipation;
          const double ra = r(a), rb = r(b);
          if (c.overlap - (ra < rb ? ra : rb) > 0.0) base.flag(kErrorOverlap, id(i));
        }
      }
      const typename Particles::WallDistances walls(x(i, 0), x(i, 1), kin);
      if (walls.nearest() < r(i)) base.addWalls(i, walls, fxi, fyi, touching, tally);
      fx[l] = fxi;
      fy[l] = fyi;
      tau[l] = taui;
      network[l] = touching > 0.0 ? 1.0 : 0.0;
    }
    base.finishChunk(first, width, kin, fx, fy, tau, network, tally);
    block_sum = tally;
  }
};

} // namespace gavel::kernels
