#pragma once
/// \file StepLaunch.hpp
/// How the passes of a step are cut per backend: team and block sizes, the SIMD chunk widths of
/// the host, and the function clones that let a portable build run the SIMD loops as wide as the
/// CPU allows.
#include <Kokkos_Core.hpp>

/// GAVEL_SIMD_CLONES: the two SIMD loops of a step (the contact law over a chunk of pairs, the
/// integration over a chunk of disks) are compiled for AVX-512, AVX2 and the x86-64 baseline,
/// and the loader picks the widest the CPU has (GCC function multiversioning), so a portable
/// build runs as wide as a -march=native one. The clones give the same bits: the operations
/// are the same IEEE ones lane by lane, with no contraction and no reassociation (GavelWarnings
/// .cmake). Not for CUDA builds, nor when the target already has AVX2 (GAVEL_NATIVE).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__AVX2__) &&       \
    !defined(KOKKOS_ENABLE_CUDA) && !defined(GAVEL_NO_SIMD_CLONES)
#define GAVEL_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define GAVEL_SIMD_CLONES
#endif

namespace gavel::kernels {

/// Team and block sizes per backend: host teams have one thread that walks a block in order.
template <class ExecSpace>
struct StepLaunch {
  static constexpr int team_size = 1;
  static constexpr int block_size = 256;      ///< particles per block (host)
  static constexpr int pair_block_size = 512; ///< pairs per block of the pair pass (host)
  static constexpr int pair_chunk = 16;       ///< pairs evaluated together (one SIMD loop, host)
  static constexpr int particle_chunk = 16;   ///< particles integrated together (host)
};
#ifdef KOKKOS_ENABLE_CUDA
template <>
struct StepLaunch<Kokkos::Cuda> {
  static constexpr int team_size = 128;
  static constexpr int block_size = 128;      ///< one particle per thread
  static constexpr int pair_block_size = 128; ///< one pair per thread
  static constexpr int pair_chunk = 1;
  static constexpr int particle_chunk = 1;
};
#endif

/// The team policy of a kernel launched at every step: `league` teams of StepLaunch::team_size,
/// with Kokkos' light-weight hint. On Cuda the hint makes Kokkos pass the functor as the
/// kernel's parameters (up to 4 KiB). Without it, Kokkos 3.4 copies a functor of 512 bytes or
/// more to constant memory and, before the copy, blocks the host until the previous kernel that
/// used constant memory has finished (Kokkos 5 compiled by nvcc for Volta or newer passes
/// functors up to 32 KiB as parameters by default, so there the hint changes nothing): one
/// host-device synchronisation per launch, so the host could not queue a batch's steps ahead of
/// the card. The particle pass (about 600 bytes of Views) and the row step (about 770) are over
/// the 512. On an H100 the hint shortens a step at N = 5000 and 2e4 from 43 and 29 us to 39 and 25
/// (docs/benchmarks.md). The host backends ignore the hint; the bits do not depend on it.
template <class Functor, class ExecSpace>
auto stepPolicy(const ExecSpace& space, int league) {
  // Kokkos adds its policy and bookkeeping (a few hundred bytes) to the functor's parameters;
  // over 4 KiB in all, Kokkos would copy it through global memory instead (a copy from pageable
  // memory, which may hold the host up again).
  static_assert(sizeof(Functor) <= 3072, "a per-step functor must stay well inside the 4 KiB of "
                                         "kernel parameters (see stepPolicy)");
  return Kokkos::Experimental::require(
      Kokkos::TeamPolicy<ExecSpace>(space, league, StepLaunch<ExecSpace>::team_size),
      Kokkos::Experimental::WorkItemProperty::HintLightWeight);
}

} // namespace gavel::kernels
