#pragma once
/// \file TallySum.hpp
/// The sums of StepTally values that a step makes on a team (a particle block's tally over its
/// disks, the controller's total over the block tallies), in index order: ((0 + t_0) + t_1) +
/// ..., the order of the host's loops. On the host backends (teams of one thread) that is
/// the plain loop. On CUDA a team's tree reduction of a 136-byte value costs about 3800 clock
/// cycles (its warp shuffles, per level of the tree; docs/benchmarks.md), so there the team
/// folds the tally word by word instead: StepTally is 17 words of 8 bytes, and lane k of the
/// first warp folds word k of every operand in index order, with the operation that word's
/// field takes (a double sum, an integer sum, two 32-bit integer sums, a double maximum), which
/// is StepTally::operator+= field by field. Every field gets the same operations on the same
/// operands in the same order as the loop `total += t[i]`: the same bits.
#include "kernels/StepLaunch.hpp"
#include "kernels/StepTally.hpp"
#include "kernels/TeamReduce.hpp"
#include <Kokkos_Core.hpp>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace gavel::kernels {

/// StepTally's words and the operation each takes (TallySum.hpp's file comment).
struct TallyWords {
  static constexpr int count = static_cast<int>(sizeof(StepTally) / sizeof(std::uint64_t));
  enum Kind : int { kDoubleSum, kIntegerSum, kIntegerPairSum, kDoubleMax };
  /// The kind of word k, from the byte offsets of StepTally's fields.
  KOKKOS_INLINE_FUNCTION static int kind(int k) {
    const std::size_t at = static_cast<std::size_t>(k) * sizeof(std::uint64_t);
    if (at < offsetof(StepTally, wall_force_hi)) return kDoubleSum;
    if (at < offsetof(StepTally, wall_contacts)) return kIntegerSum;
    if (at < offsetof(StepTally, max_displacement)) return kIntegerPairSum;
    return kDoubleMax;
  }
  /// Word `w` folded into `acc` as word kind `kind` (branch-free: the lanes of a warp fold
  /// words of different kinds in step).
  KOKKOS_INLINE_FUNCTION static std::uint64_t fold(int kind, std::uint64_t acc, std::uint64_t w) {
    double a, b;
    std::memcpy(&a, &acc, sizeof a);
    std::memcpy(&b, &w, sizeof b);
    const double sum = a + b;
    std::uint64_t sum_bits;
    std::memcpy(&sum_bits, &sum, sizeof sum_bits);
    const std::uint64_t pair = ((acc + w) & 0xffffffffULL) | (((acc >> 32) + (w >> 32)) << 32);
    const std::uint64_t larger = b > a ? w : acc; // operator+=: replaced only by a larger one
    return kind == kDoubleSum ? sum_bits
         : kind == kIntegerSum ? acc + w
         : kind == kIntegerPairSum ? pair
                                   : larger;
  }
};
static_assert(std::is_standard_layout<StepTally>::value && sizeof(StepTally) % 8 == 0,
              "TallyWords reads StepTally as whole 8-byte words");
static_assert(offsetof(StepTally, wall_force_hi) % 8 == 0 &&
                  offsetof(StepTally, wall_contacts) % 8 == 0 &&
                  offsetof(StepTally, max_displacement) % 8 == 0 &&
                  offsetof(StepTally, max_displacement) + 8 == sizeof(StepTally) &&
                  sizeof(StepTally::wall_contacts[0]) == 4,
              "TallyWords::kind: doubles, then 64-bit sums, 32-bit sums in pairs, the maximum");

/// Team scratch (level 0) that the sums below need, per team [bytes]: one tally per thread on
/// CUDA, none on the host backends. Every kernel that calls them sets it on its policy
/// (withTallyScratch) and takes the pointer once per launch (tallyScratch).
template <class ExecSpace>
KOKKOS_INLINE_FUNCTION constexpr std::size_t tallyScratchBytes() {
  return StepLaunch<ExecSpace>::team_size > 1
             ? StepLaunch<ExecSpace>::team_size * sizeof(StepTally)
             : 0;
}

template <class ExecSpace, class Policy>
Policy withTallyScratch(Policy policy) {
  if constexpr (tallyScratchBytes<ExecSpace>() > 0)
    policy.set_scratch_size(0, Kokkos::PerTeam(tallyScratchBytes<ExecSpace>()));
  return policy;
}

/// The team's scratch tallies (nullptr on the host backends). Call once per launch: each call
/// takes the next bytes of the team's scratch.
template <class ExecSpace, class Member>
KOKKOS_INLINE_FUNCTION StepTally* tallyScratch(const Member& team) {
  if constexpr (tallyScratchBytes<ExecSpace>() > 0)
    return static_cast<StepTally*>(
        team.team_shmem().get_shmem_aligned(tallyScratchBytes<ExecSpace>(), alignof(StepTally)));
  else
    return nullptr;
}

/// Lanes [0, TallyWords::count) of the team: *out = src[0] + ... + src[count - 1], folded in
/// index order word by word (file comment); src and out are memory every thread of the team
/// can read and write (global or the team's scratch). A team barrier follows, after which the
/// whole of *out is visible to the team.
template <class Member>
KOKKOS_INLINE_FUNCTION void foldTallies(const Member& team, const StepTally* src, int count,
                                        StepTally* out) {
  const int k = team.team_rank();
  if (k < TallyWords::count) {
    const int kind = TallyWords::kind(k);
    const char* word = reinterpret_cast<const char*>(src) + k * sizeof(std::uint64_t);
    std::uint64_t acc = 0; // every field's identity (0.0, 0) has the bits 0
#ifdef __CUDA_ARCH__
#pragma unroll 8
#endif
    for (int i = 0; i < count; ++i) {
      std::uint64_t w;
      std::memcpy(&w, word + static_cast<std::size_t>(i) * sizeof(StepTally), sizeof w);
      acc = TallyWords::fold(kind, acc, w);
    }
    std::memcpy(reinterpret_cast<char*>(out) + k * sizeof(std::uint64_t), &acc, sizeof acc);
  }
  team.team_barrier();
}

/// A block's tally: body(i, tally) adds element i's part to a tally, for i in [0, count), count
/// at most the team size on CUDA; `out` gets their sum in index order (the team writes it;
/// global memory). `scratch` is tallyScratch's. On the host backends convergedTeamReduce's plain
/// loop, on CUDA one element per thread, its tally to scratch, then foldTallies.
template <class ExecSpace, class Member, class Body>
KOKKOS_INLINE_FUNCTION void blockTally(const Member& team, int count, StepTally* scratch,
                                       const Body& body, StepTally& out) {
  if constexpr (tallyScratchBytes<ExecSpace>() == 0) {
    StepTally block;
    convergedTeamReduce<ExecSpace>(team, count, body, block);
    Kokkos::single(Kokkos::PerTeam(team), [&]() { out = block; });
  } else {
    const int i = team.team_rank();
    StepTally mine;
    if (i < count) body(i, mine);
    team.team_barrier(); // the scratch's last readers (the fold before) are done
    scratch[i] = mine;
    team.team_barrier();
    foldTallies(team, scratch, count, &out);
  }
}

/// The sum of tallies[0, count) in index order, for every thread of the team (the controller's
/// total of the block tallies; ControlFunctor::runOnHost's loop). `scratch` is tallyScratch's.
template <class ExecSpace, class Member>
KOKKOS_INLINE_FUNCTION StepTally sumTallies(const Member& team, const StepTally* tallies,
                                            int count, StepTally* scratch) {
  if constexpr (tallyScratchBytes<ExecSpace>() == 0) {
    StepTally total;
    for (int b = 0; b < count; ++b) total += tallies[b];
    return total;
  } else {
    team.team_barrier(); // the scratch's last readers are done
    foldTallies(team, tallies, count, scratch);
    return scratch[0];
  }
}

} // namespace gavel::kernels
