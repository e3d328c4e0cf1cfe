#pragma once
/// \file Wavefront.hpp
/// The plan of the fused step on the host backends (WavefrontStep.hpp).
///
/// A step is a pair pass (every pair once, results into both of its slots) and a particle pass
/// (each particle reads its own row and integrates). Run as two sweeps over all particles, the
/// results of the first sweep (about 200 B per disk) go to memory and come back, and at
/// N = 1e5 neither fits a core's cache. The fused step walks the particle blocks in order and,
/// after the pairs of block j (the pairs whose a-particle is in block j), integrates every block
/// whose particles are no longer needed: block m is integrated right after the pair block
/// hi(m), the highest block holding a neighbour of one of its particles. From then on nothing
/// reads or writes m's particles or slots. So a block's results live only from the first pair
/// block that writes them, lo(m), to hi(m): in cell order that is a few blocks, and the results
/// go to a ring of that many blocks per segment, which stays in the core's cache.
///
/// With several threads the blocks are cut into contiguous segments, one per thread. A block
/// whose [lo(m), hi(m)] leaves its segment is touched by two threads' pair blocks: it is
/// "deferred", its results go to a region of their own, and it is integrated by a second launch
/// once every segment has finished.
///
/// The arithmetic is that of the two-pass step, operation for operation: each pair is evaluated
/// once, each particle sums its own row in slot order, and each block's tally goes to its own
/// entry, reduced in block order by the controller. Only where the results are stored changes,
/// so the trajectory has the same bits for every number of segments (tests/unit/WavefrontTest).
///
/// Ring size: blocks m1 < m2 of a segment are live at the same time iff lo(m2) <= hi(m1); the
/// ring has R_t = 1 + max(m2 - m1) over such pairs blocks (at most the segment's blocks), and
/// block m goes to ring position (m - first block) mod R_t, so no two live blocks share one.
#include "kernels/NeighborList.hpp"
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <string>
#include <vector>

namespace gavel::kernels {

template <class MemorySpace>
struct WavefrontPlan {
  int segments = 0;        ///< 0: no plan, the step runs as two passes
  int blocks = 0;          ///< particle blocks [1]
  int block_size = 0;      ///< particles per block [1]
  int deferred_blocks = 0; ///< blocks integrated by the second launch [1]
  int ring_blocks = 0;     ///< the largest ring, in blocks [1]
  /// blocks between a pair block and the farthest block whose particles it may touch first:
  /// max(m - lo(m)) + 1; the fused step prefetches that block's particles [1]
  int lookahead = 1;
  int slots = 0;    ///< result slots: the segments' rings, then the deferred rows [1]
  int energies = 0; ///< pair-energy entries, laid out the same way [1]
  Kokkos::View<int*, MemorySpace> segment_start; ///< first block of each segment (segments + 1)
  /// the blocks integrated after pair block j: after(after_start(j)) .. after(after_start(j+1))
  Kokkos::View<int*, MemorySpace> after_start; ///< (blocks + 1)
  Kokkos::View<int*, MemorySpace> after;
  Kokkos::View<int*, MemorySpace> deferred;     ///< blocks of the second launch, in block order
  Kokkos::View<int*, MemorySpace> slot_shift;   ///< per block: compact slot - result slot
  Kokkos::View<int*, MemorySpace> energy_shift; ///< per block: pair index - energy entry
  Kokkos::View<int* [2], MemorySpace> target;   ///< result slots of each pair (a's, b's)
};

namespace detail {
/// Grows v to `extent`, initialised on `space` (not on the default host space: see blockReduce).
template <class ExecSpace, class View>
void ensureExtent(const ExecSpace& space, View& v, std::size_t extent, const char* label) {
  if (v.extent(0) < extent)
    v = View(Kokkos::view_alloc(std::string("gavel::WavefrontPlan::") + label, space), extent);
}
} // namespace detail

/// Plans the fused step over the current half list (after buildPairList) with `segments`
/// segments (at most one per block). Host memory spaces only: the plan is walked by host threads.
template <class ExecSpace, class MemorySpace>
void planWavefront(const ExecSpace& space, const NeighborList<MemorySpace>& list, int block_size,
                   int segments, WavefrontPlan<MemorySpace>& plan) {
  static_assert(Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemorySpace>::accessible,
                "the fused step runs on host backends only");
  const int n = list.size();
  const int blocks = (n + block_size - 1) / block_size;
  plan.blocks = blocks;
  plan.block_size = block_size;
  if (segments < 1 || blocks < 1) {
    plan.segments = 0;
    return;
  }
  segments = std::min(segments, blocks);
  plan.segments = segments;

  // reach of each block: the lowest and highest block holding a partner of one of its particles
  Kokkos::View<int* [2], MemorySpace> reach(
      Kokkos::view_alloc(std::string("gavel::WavefrontPlan::reach"), space), blocks);
  auto count = list.count;
  auto partner = list.partner;
  Kokkos::parallel_for(
      "gavel::WavefrontPlan::reach", Kokkos::RangePolicy<ExecSpace>(space, 0, blocks),
      KOKKOS_LAMBDA(int m) {
        int lo = m, hi = m;
        const int end = (m + 1) * block_size < n ? (m + 1) * block_size : n;
        for (int i = m * block_size; i < end; ++i)
          for (int s = 0; s < count(i); ++s) {
            const int b = partner(i, s) / block_size;
            lo = b < lo ? b : lo;
            hi = b > hi ? b : hi;
          }
        reach(m, 0) = lo;
        reach(m, 1) = hi;
      });
  space.fence();

  detail::ensureExtent(space, plan.segment_start, segments + 1, "segment_start");
  detail::ensureExtent(space, plan.after_start, blocks + 1, "after_start");
  detail::ensureExtent(space, plan.after, blocks, "after");
  detail::ensureExtent(space, plan.deferred, blocks, "deferred");
  detail::ensureExtent(space, plan.slot_shift, blocks, "slot_shift");
  detail::ensureExtent(space, plan.energy_shift, blocks, "energy_shift");
  detail::ensureExtent(space, plan.target, list.pair.extent(0), "target");

  std::vector<int> segment_of(blocks);
  for (int t = 0; t <= segments; ++t)
    plan.segment_start(t) = static_cast<int>(static_cast<long long>(t) * blocks / segments);
  for (int t = 0; t < segments; ++t)
    for (int m = plan.segment_start(t); m < plan.segment_start(t + 1); ++m) segment_of[m] = t;
  std::vector<char> is_deferred(blocks);
  plan.lookahead = 1;
  for (int m = 0; m < blocks; ++m) plan.lookahead = std::max(plan.lookahead, m - reach(m, 0) + 1);
  for (int m = 0; m < blocks; ++m) {
    const int t = segment_of[m];
    is_deferred[m] =
        reach(m, 0) < plan.segment_start(t) || reach(m, 1) >= plan.segment_start(t + 1);
  }

  // blocks integrated after each pair block (counting sort by hi, block order within one)
  for (int j = 0; j <= blocks; ++j) plan.after_start(j) = 0;
  for (int m = 0; m < blocks; ++m)
    if (!is_deferred[m]) ++plan.after_start(reach(m, 1) + 1);
  for (int j = 0; j < blocks; ++j) plan.after_start(j + 1) += plan.after_start(j);
  {
    std::vector<int> fill(blocks);
    for (int j = 0; j < blocks; ++j) fill[j] = plan.after_start(j);
    int d = 0;
    for (int m = 0; m < blocks; ++m) {
      if (is_deferred[m])
        plan.deferred(d++) = m;
      else
        plan.after(fill[reach(m, 1)]++) = m;
    }
    plan.deferred_blocks = d;
  }

  // the largest rows and pair sets of a block
  auto row_start = list.row_start;
  auto pair_start = list.pair_start;
  auto begin = [&](int m) { return m * block_size; };
  auto end = [&](int m) { return std::min((m + 1) * block_size, n); };
  int max_slots = 0, max_pairs = 0;
  for (int m = 0; m < blocks; ++m) {
    max_slots = std::max(max_slots, row_start(end(m)) - row_start(begin(m)));
    max_pairs = std::max(max_pairs, pair_start(end(m)) - pair_start(begin(m)));
  }

  // rings: R_t = 1 + max(m2 - m1) over live-together blocks m1 < m2 (lo(m2) <= hi(m1)). The
  // smallest such m1 for a given m2 is the first block where the running maximum of hi reaches
  // lo(m2).
  int slot_base = 0, energy_base = 0;
  plan.ring_blocks = 0;
  std::vector<int> running_hi, running_block;
  for (int t = 0; t < segments; ++t) {
    const int first = plan.segment_start(t), last = plan.segment_start(t + 1);
    int ring = 1;
    running_hi.clear();
    running_block.clear();
    for (int m = first; m < last; ++m) {
      if (is_deferred[m]) continue;
      const int lo = reach(m, 0);
      const auto at = std::lower_bound(running_hi.begin(), running_hi.end(), lo);
      if (at != running_hi.end())
        ring = std::max(ring, 1 + m - running_block[at - running_hi.begin()]);
      if (running_hi.empty() || reach(m, 1) > running_hi.back()) {
        running_hi.push_back(reach(m, 1));
        running_block.push_back(m);
      }
    }
    ring = std::min(ring, last - first);
    plan.ring_blocks = std::max(plan.ring_blocks, ring);
    for (int m = first; m < last; ++m) {
      if (is_deferred[m]) continue;
      const int position = (m - first) % ring;
      plan.slot_shift(m) = row_start(begin(m)) - (slot_base + position * max_slots);
      plan.energy_shift(m) = pair_start(begin(m)) - (energy_base + position * max_pairs);
    }
    slot_base += ring * max_slots;
    energy_base += ring * max_pairs;
  }
  for (int d = 0; d < plan.deferred_blocks; ++d) { // packed, in block order
    const int m = plan.deferred(d);
    plan.slot_shift(m) = row_start(begin(m)) - slot_base;
    plan.energy_shift(m) = pair_start(begin(m)) - energy_base;
    slot_base += row_start(end(m)) - row_start(begin(m));
    energy_base += pair_start(end(m)) - pair_start(begin(m));
  }
  plan.slots = slot_base;
  plan.energies = energy_base;

  auto pair = list.pair;
  auto pair_target = list.pair_target;
  auto target = plan.target;
  auto slot_shift = plan.slot_shift;
  Kokkos::parallel_for(
      "gavel::WavefrontPlan::target", Kokkos::RangePolicy<ExecSpace>(space, 0, list.pairs),
      KOKKOS_LAMBDA(int p) {
        target(p, 0) = pair_target(p, 0) - slot_shift(pair(p, 0) / block_size);
        target(p, 1) = pair_target(p, 1) - slot_shift(pair(p, 1) / block_size);
      });
  space.fence();
}

} // namespace gavel::kernels
