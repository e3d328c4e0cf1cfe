#pragma once
/// \file TeamReduce.hpp
/// A team's reduction over [0, count) that reaches the team reduction with converged warps.
#include "kernels/StepLaunch.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

/// Kokkos::parallel_reduce(TeamThreadRange(team, 0, count), body, result) with the same operands
/// in the same order, so with the same bits; on CUDA the range is rounded up to whole warps, the
/// lanes past `count` skip the body, and every lane of a warp meets the others at a __syncwarp
/// after it. Without that, a block whose last warp was partly filled was slow: on an H200 one
/// of 57 disks (the last of 1593) took 48000 clock cycles, one of 128 disks 12000, and one of
/// 64 (two full warps, two empty) 12300 (docs/benchmarks.md, "The H200 of 2026-12-24, night").
/// The explanation that fits: the lanes without an element went on to the team reduction while
/// the others were still in the body, and the reduction's warp shuffles (36 per level for a
/// StepTally of 144 bytes) ran with the warp split; with the warps met first the block takes
/// what a full one takes. The host backends (teams of one thread) run the plain range.
template <class ExecSpace, class Member, class Body, class Value>
KOKKOS_INLINE_FUNCTION void convergedTeamReduce(const Member& team, int count, const Body& body,
                                                Value& result) {
  constexpr int warp = StepLaunch<ExecSpace>::team_size > 1 ? 32 : 1; // lanes [1]
  static_assert(StepLaunch<ExecSpace>::team_size % warp == 0,
                "a team of whole warps: __syncwarp's lanes must all exist");
  const int padded = (count + warp - 1) / warp * warp;
  Kokkos::parallel_reduce(
      Kokkos::TeamThreadRange(team, 0, padded),
      [&](int i, Value& acc) {
        if (i < count) body(i, acc);
#ifdef __CUDA_ARCH__
        __syncwarp(); // every lane of the warp is here: the warp stays converged
#endif
      },
      result);
}

} // namespace gavel::kernels
