// convergedTeamReduce (kernels/TeamReduce.hpp) against the team reduction it replaces: for every
// element count from 0 to 300 (partly filled warps, one or more elements per lane), the block
// tally of values of widely spread magnitude (so that any change of order or grouping changes
// the low bits) has the bits of Kokkos::parallel_reduce over TeamThreadRange on the same team;
// on a host backend (teams of one thread) both also equal the sum in index order.
#include "kernels/TeamReduce.hpp"
#include "kernels/StepLaunch.hpp"
#include "kernels/StepTally.hpp"
#include "tests/Backends.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace {

using gavel::kernels::StepTally;

bool sameBits(const StepTally& a, const StepTally& b) {
  return std::memcmp(&a.elastic_energy, &b.elastic_energy, sizeof(double)) == 0 &&
         std::memcmp(&a.kinetic_energy, &b.kinetic_energy, sizeof(double)) == 0 &&
         std::memcmp(&a.power, &b.power, sizeof(double)) == 0 &&
         std::memcmp(&a.max_displacement, &b.max_displacement, sizeof(double)) == 0 &&
         a.wall_contacts[0] == b.wall_contacts[0];
}

} // namespace

TEMPLATE_LIST_TEST_CASE("convergedTeamReduce: the bits of the team reduction it replaces, for "
                        "every count",
                        "[reduce]", gavel::test::Backends) {
  using ExecSpace = TestType;
  using Memory = typename ExecSpace::memory_space;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  constexpr int team_size = gavel::kernels::StepLaunch<ExecSpace>::team_size;
  constexpr int max_count = 300;
  constexpr int teams = max_count + 1; // team t reduces elements [0, t)

  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> exponent(-12.0, 6.0);
  Kokkos::View<double*, Memory> values("values", max_count);
  auto values_host = Kokkos::create_mirror_view(values);
  for (int i = 0; i < max_count; ++i)
    values_host(i) = std::pow(10.0, exponent(rng)) * (i % 3 == 0 ? -1.0 : 1.0);
  Kokkos::deep_copy(values, values_host);

  Kokkos::View<StepTally*, Memory> plain("plain", teams), converged("converged", teams);
  Kokkos::parallel_for(
      "gavel::test::teamReduce", Kokkos::TeamPolicy<ExecSpace>(teams, team_size),
      KOKKOS_LAMBDA(const member_type& team) {
        const int count = team.league_rank();
        const auto body = [&](int i, StepTally& acc) {
          acc.elastic_energy += values(i);
          acc.kinetic_energy += values(i) * values(i);
          acc.power += values((i * 7) % max_count);
          if (values(i) > acc.max_displacement) acc.max_displacement = values(i);
          acc.wall_contacts[0] += 1;
        };
        StepTally a, b;
        Kokkos::parallel_reduce(Kokkos::TeamThreadRange(team, 0, count), body, a);
        gavel::kernels::convergedTeamReduce<ExecSpace>(team, count, body, b);
        Kokkos::single(Kokkos::PerTeam(team), [&]() {
          plain(count) = a;
          converged(count) = b;
        });
      });
  auto plain_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), plain);
  auto converged_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), converged);

  int same = 0, ordered = 0;
  for (int count = 0; count < teams; ++count) {
    if (sameBits(plain_host(count), converged_host(count))) ++same;
    // the sum in index order, which a team of one thread computes
    StepTally in_order;
    for (int i = 0; i < count; ++i) {
      in_order.elastic_energy += values_host(i);
      in_order.kinetic_energy += values_host(i) * values_host(i);
      in_order.power += values_host((i * 7) % max_count);
      if (values_host(i) > in_order.max_displacement) in_order.max_displacement = values_host(i);
      in_order.wall_contacts[0] += 1;
    }
    if (sameBits(in_order, converged_host(count))) ++ordered;
    REQUIRE(converged_host(count).wall_contacts[0] == count);
  }
  CHECK(same == teams);
  if (team_size == 1) CHECK(ordered == teams);
  // the values are spread widely enough that a team of many threads does not sum in index order
  if (team_size > 1) CHECK(ordered < teams);
}
