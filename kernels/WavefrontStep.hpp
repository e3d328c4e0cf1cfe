#pragma once
/// \file WavefrontStep.hpp
/// The fused step of the host backends: the pair pass (PairPass.hpp) and the particle pass
/// (ParticlePass.hpp) interleaved block by block along the plan of Wavefront.hpp, so that the
/// pair results are read back from cache. Same operations in the same order as the two passes.
#include "kernels/Control.hpp"
#include "kernels/PairPass.hpp"
#include "kernels/ParticlePass.hpp"
#include "kernels/Wavefront.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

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

  KOKKOS_INLINE_FUNCTION void operator()(Segments, const member_type& team) const {
    const StepKinematics kin = particles.control().kinematics;
    if (kin.stop) return;
    walkSegment(team, team.league_rank(), kin);
  }

  /// Segment t by the team: its pair blocks in order, each followed by the blocks it completes.
  KOKKOS_INLINE_FUNCTION void walkSegment(const member_type& team, int t,
                                          const StepKinematics& kin) const {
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

  KOKKOS_INLINE_FUNCTION void operator()(Deferred, const member_type& team) const {
    const StepKinematics kin = particles.control().kinematics;
    if (kin.stop) return;
    integrateDeferred(team, team.league_rank(), kin);
  }

  /// The q-th deferred block by the team (after every segment has been walked).
  KOKKOS_INLINE_FUNCTION void integrateDeferred(const member_type& team, int q,
                                                const StepKinematics& kin) const {
    const int m = plan.deferred(q);
    particles.integrate(team, m, kin, plan.slot_shift(m), plan.energy_shift(m));
  }
};

} // namespace gavel::kernels
