#pragma once
/// \file BlockReduce.hpp
/// Deterministic reductions: elements are cut into fixed blocks, each block is reduced in index
/// order by one team, and the block results are combined in block order on the host. The
/// result does not depend on the number of threads (OMP_NUM_THREADS=1 and 2 give the same bits).
#include "kernels/StepLaunch.hpp"
#include "kernels/TeamReduce.hpp"
#include <Kokkos_Core.hpp>
#include <string>

namespace gavel::kernels {

/// Calls body(i, value&) for i in [0, n) and returns the sum, combining in fixed order.
/// Value needs operator+= and a Kokkos::reduction_identity specialisation (or be arithmetic).
template <class Value, class ExecSpace, class Body>
Value blockReduce(const ExecSpace& space, int n, const Body& body, const char* label) {
  using Launch = StepLaunch<ExecSpace>;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  const int block_size = Launch::block_size;
  const int blocks = (n + block_size - 1) / block_size;
  // initialised on `space`: a View of host memory would otherwise be zeroed by the default host
  // space (OpenMP), whose idle threads then spin beside a Serial run
  Kokkos::View<Value*, typename ExecSpace::memory_space> partial(
      Kokkos::view_alloc(std::string(label), space), blocks > 0 ? blocks : 1);
  if (blocks > 0) {
    Kokkos::parallel_for(
        label, Kokkos::TeamPolicy<ExecSpace>(space, blocks, Launch::team_size),
        KOKKOS_LAMBDA(const member_type& team) {
          const int begin = team.league_rank() * block_size;
          const int end = (begin + block_size < n) ? begin + block_size : n;
          Value block{};
          convergedTeamReduce<ExecSpace>(
              team, end - begin, [&](int k, Value& acc) { body(begin + k, acc); }, block);
          Kokkos::single(Kokkos::PerTeam(team), [&]() { partial(team.league_rank()) = block; });
        });
  }
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), partial);
  Value total{};
  for (int b = 0; b < blocks; ++b) total += host(b);
  return total;
}

} // namespace gavel::kernels
