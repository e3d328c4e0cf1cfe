// The tally sums of kernels/TallySum.hpp against the loop `total += t[i]` in index order: every
// one of StepTally's 136 bytes the same, for tallies whose doubles have widely spread
// magnitudes and both signs (so that any change of order or grouping changes the low bits),
// whose integer words carry across 32 bits and wrap, and whose maxima tie. The word-by-word
// fold that CUDA's teams run is checked here on the host too, lane after lane, with a stand-in
// for the team (it needs only team_rank and team_barrier).
#include "kernels/StepLaunch.hpp"
#include "kernels/StepTally.hpp"
#include "kernels/TallySum.hpp"
#include "tests/Backends.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

namespace {

using gavel::kernels::StepTally;
using gavel::kernels::TallyWords;

bool sameBytes(const StepTally& a, const StepTally& b) {
  return std::memcmp(&a, &b, sizeof(StepTally)) == 0;
}

/// `count` tallies with every field set (see the file comment).
std::vector<StepTally> randomTallies(int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> exponent(-15.0, 3.0);
  const auto spread = [&]() { return std::pow(10.0, exponent(rng)) * (rng() % 3 == 0 ? -1.0 : 1.0); };
  std::vector<StepTally> t(count);
  for (int i = 0; i < count; ++i) {
    t[i].elastic_energy = spread();
    for (int k = 0; k < gavel::kernels::kDissipationChannels; ++k) t[i].dissipated[k] = spread();
    t[i].kinetic_energy = i % 17 == 5 ? -0.0 : spread();
    t[i].kinetic_energy_network = spread();
    t[i].power = spread();
    for (int w = 0; w < gavel::kernels::kWallCount; ++w) {
      t[i].wall_force_hi[w] = rng() >> (w * 8);  // large: the sums wrap
      t[i].wall_force_lo[w] = rng() >> 31;       // carries past the low 32 bits
      t[i].wall_contacts[w] = static_cast<int>(rng() % 2000001) - 1000000; // both signs
    }
    t[i].max_displacement = static_cast<double>(rng() % 50) * 1e-6; // ties
  }
  return t;
}

StepTally inOrder(const StepTally* t, int count) {
  StepTally total;
  for (int i = 0; i < count; ++i) total += t[i];
  return total;
}

/// A team as foldTallies sees it, one lane at a time.
struct Lane {
  int rank;
  KOKKOS_INLINE_FUNCTION int team_rank() const { return rank; }
  KOKKOS_INLINE_FUNCTION void team_barrier() const {}
};

} // namespace

TEST_CASE("TallyWords: StepTally's words and the operation of each, from its fields' offsets") {
  CHECK(TallyWords::count == 17);
  CHECK(TallyWords::kind(0) == TallyWords::kDoubleSum);  // elastic_energy
  CHECK(TallyWords::kind(5) == TallyWords::kDoubleSum);  // power
  CHECK(TallyWords::kind(6) == TallyWords::kIntegerSum); // wall_force_hi[0]
  CHECK(TallyWords::kind(13) == TallyWords::kIntegerSum); // wall_force_lo[3]
  CHECK(TallyWords::kind(14) == TallyWords::kIntegerPairSum); // wall_contacts[0..1]
  CHECK(TallyWords::kind(15) == TallyWords::kIntegerPairSum); // wall_contacts[2..3]
  CHECK(TallyWords::kind(16) == TallyWords::kDoubleMax);      // max_displacement
}

TEST_CASE("foldTallies: lane by lane, word by word, the bits of the loop in index order") {
  const auto tallies = randomTallies(300, 20261225);
  int same = 0, differs_from_reversed = 0;
  for (int count = 0; count <= 300; ++count) {
    StepTally folded;
    std::memset(static_cast<void*>(&folded), 0xa5, sizeof folded); // every word must be written
    for (int lane = 0; lane < TallyWords::count + 3; ++lane) // lanes past the words do nothing
      gavel::kernels::foldTallies(Lane{lane}, tallies.data(), count, &folded);
    const StepTally expected = inOrder(tallies.data(), count);
    if (sameBytes(folded, expected)) ++same;
    // the test can fail: another order of the same operands gives other bits
    StepTally reversed;
    for (int i = count - 1; i >= 0; --i) reversed += tallies[i];
    if (count > 2 && !sameBytes(reversed, expected)) ++differs_from_reversed;
  }
  CHECK(same == 301);
  CHECK(differs_from_reversed > 290);
}

TEMPLATE_LIST_TEST_CASE("Tally sums on a team: a block's tally and the controller's total have "
                        "the bits of the loop in index order",
                        "[reduce]", gavel::test::Backends) {
  using ExecSpace = TestType;
  using Memory = typename ExecSpace::memory_space;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  constexpr int team_size = gavel::kernels::StepLaunch<ExecSpace>::team_size;
  // a block's tally: one element per thread on CUDA, any count on the host
  const int block_max = team_size > 1 ? team_size : 300;
  constexpr int total_max = 300;
  const auto host_tallies = randomTallies(total_max, 20261226);
  Kokkos::View<StepTally*, Memory> tallies("tallies", total_max);
  {
    auto mirror = Kokkos::create_mirror_view(tallies);
    for (int i = 0; i < total_max; ++i) mirror(i) = host_tallies[i];
    Kokkos::deep_copy(tallies, mirror);
  }
  const int teams = total_max + 1; // team t: block count t % (block_max + 1), total count t
  Kokkos::View<StepTally*, Memory> block("block", teams), total("total", teams);
  Kokkos::parallel_for(
      "gavel::test::tallySums",
      gavel::kernels::withTallyScratch<ExecSpace>(Kokkos::TeamPolicy<ExecSpace>(teams, team_size)),
      KOKKOS_LAMBDA(const member_type& team) {
        StepTally* scratch = gavel::kernels::tallyScratch<ExecSpace>(team);
        const int t = team.league_rank();
        gavel::kernels::blockTally<ExecSpace>(
            team, t % (block_max + 1), scratch,
            [&](int i, StepTally& acc) { acc += tallies(i); }, block(t));
        const StepTally sum = gavel::kernels::sumTallies<ExecSpace>(team, tallies.data(), t, scratch);
        Kokkos::single(Kokkos::PerTeam(team), [&]() { total(t) = sum; });
      });
  auto block_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), block);
  auto total_host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), total);
  int blocks_same = 0, totals_same = 0;
  for (int t = 0; t < teams; ++t) {
    blocks_same += sameBytes(block_host(t), inOrder(host_tallies.data(), t % (block_max + 1)));
    totals_same += sameBytes(total_host(t), inOrder(host_tallies.data(), t));
  }
  INFO(ExecSpace::name());
  CHECK(blocks_same == teams);
  CHECK(totals_same == teams);
}
