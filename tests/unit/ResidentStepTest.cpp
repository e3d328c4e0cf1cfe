// The resident step (kernels/ResidentStep.hpp: one launch per batch, one team per sample) against
// the launches per step, on the same backend: 1e4 steps of the backend consistency protocol
// (platens, servo lateral walls, kinetic-energy gate that ends the batch at each transition,
// energy bookkeeping every step) give bitwise the same particles, StepRecords and controller
// state, and the batches end at the same steps for the same reasons (rebuild, gate, records
// buffer full). A kernel error stops both paths at the same step with the same report.
// The row step (kernels/RowPass.hpp: one pass, each particle its own full row) is held to the
// same protocol against the two passes (or the fused step of the host backends).
#include "host/SampleGroup.hpp"
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <algorithm>
#include <catch2/catch.hpp>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

using namespace gavel;

struct Outcome {
  host::HostParticles particles; ///< in memory order
  std::vector<kernels::StepRecord> records;
  std::vector<std::pair<std::int64_t, int>> calls; ///< steps and stop reason of each advance()
  kernels::ControlState control;
  std::int64_t rebuilds = 0;
};

/// The backend consistency protocol on 1252 disks (a 2 x 2 tiling of a prepared packing).
/// `rate` scales the platens' speed (1: 2e-3 of the height in `steps` steps); `batch` is the
/// records buffer [steps]. With `pace` > 0 the sample advances `pace` steps per call and paces a
/// group (System::setGroupPace), as the preparation does. `teams`: run.resident_teams.
template <class Space>
Outcome run(host::StepPath path, std::int64_t steps, double rate = 1.0, int batch = 700,
            std::int64_t pace = 0, host::StepLayout layout = host::StepLayout::Pairs,
            int teams = 0) {
  static const auto prep = test::tiledPacking(test::preparedPacking(313, 77), 2, 2);
  host::SystemParameters params;
  params.batch_steps = batch; // batches also end with the records buffer, between rebuilds
  params.step_path = path;
  params.layout = layout;
  params.resident_teams = teams;
  host::System<Space> s(Space(), params, prep.particles);
  s.setWalls(prep.walls[0], prep.walls[1], prep.walls[2], prep.walls[3]);
  s.setTimestep(prep.dt);
  auto& c = s.control();
  const double height = prep.walls[3] - prep.walls[2];
  c.strain_rate = 2.0e-8;
  // 2e-3 of the height in `steps` steps: disks near the platens move past s/2 (rebuilds)
  test::setBiaxialWalls(c, rate * 0.5 * 2e-3 * height / (static_cast<double>(steps) * prep.dt));
  test::enableGate(c, prep.particles);
  c.stop_on_gate = 1;
  s.pushControl();
  s.setGroupPace(pace > 0);
  Outcome out;
  const std::int64_t rebuilds_before = s.rebuilds();
  std::int64_t done = 0;
  while (done < steps) {
    const std::int64_t call = pace > 0 ? std::min(pace, steps - done) : steps - done;
    const auto result = s.advance(call, [&](const kernels::StepRecord* rows, std::size_t k) {
      out.records.insert(out.records.end(), rows, rows + k);
    });
    out.calls.emplace_back(result.steps, result.stop_reason);
    done += result.steps;
  }
  out.rebuilds = s.rebuilds() - rebuilds_before;
  out.particles = s.hostParticles();
  out.control = s.control();
  return out;
}

bool sameRecord(const kernels::StepRecord& r, const kernels::StepRecord& t) {
  bool same = r.step == t.step && r.driving == t.driving && r.transition == t.transition;
  for (double kernels::StepRecord::*m : {&kernels::StepRecord::time, &kernels::StepRecord::dt,
                                         &kernels::StepRecord::kinetic_reference})
    same = same && test::sameBits(r.*m, t.*m);
  for (double kernels::EnergyLevels::*m :
       {&kernels::EnergyLevels::kinetic_energy, &kernels::EnergyLevels::kinetic_energy_gate,
        &kernels::EnergyLevels::kinetic_energy_onstep, &kernels::EnergyLevels::elastic_energy})
    same = same && test::sameBits(r.energy.*m, t.energy.*m);
  for (int k = 0; k < kernels::kDissipationChannels; ++k)
    same = same && test::sameBits(r.dissipated[k], t.dissipated[k]);
  for (int w = 0; w < kernels::kWallCount; ++w)
    same = same && test::sameBits(r.work[w], t.work[w]) &&
           test::sameBits(r.wall_position[w], t.wall_position[w]) &&
           test::sameBits(r.wall_force[w], t.wall_force[w]) &&
           r.wall_contacts[w] == t.wall_contacts[w];
  return same;
}

long countDifferences(const Outcome& a, const Outcome& b) {
  long differ = 0;
  REQUIRE(a.particles.size() == b.particles.size());
  differ += test::particleDifferences(a.particles, b.particles);
  REQUIRE(a.records.size() == b.records.size());
  for (std::size_t k = 0; k < a.records.size(); ++k)
    differ += !sameRecord(a.records[k], b.records[k]);
  const auto& c = a.control;
  const auto& d = b.control;
  differ += c.step != d.step || c.gate_transitions != d.gate_transitions ||
            c.servo_cap_hits != d.servo_cap_hits || c.driving != d.driving;
  for (int w = 0; w < kernels::kWallCount; ++w)
    differ += !test::sameBits(c.kinematics.wall_position[w], d.kinematics.wall_position[w]) +
              !test::sameBits(c.wall_velocity[w], d.wall_velocity[w]);
  return differ;
}

constexpr double kRadius = 1.0e-3;   ///< [m]
constexpr double kDensity = 2650.0;  ///< [kg/m^2]
constexpr double kStiffness = 1.0e6; ///< k_n = k_t = k_n^bw [N/m]

/// The error report of 16 steps of a chain of 40 disks along x in the box [-1, 1]^2 m, each
/// pressed on the next by 1e-3 r, where disks 25 and 26 overlap by 1.5 r (beyond a radius).
template <class Space>
std::string overlapError(host::StepPath path, host::StepLayout layout = host::StepLayout::Pairs,
                         int teams = 0) {
  host::HostParticles p;
  double x = -40.0 * kRadius;
  for (int i = 0; i < 40; ++i) {
    test::addDisk(p, x, 0.0, kRadius, kDensity);
    x += (i == 25 ? 0.5 : 1.999) * kRadius;
  }
  host::SystemParameters params;
  params.contact.normal_stiffness = params.contact.tangential_stiffness = kStiffness;
  params.contact.wall_stiffness = kStiffness;
  params.skin = 0.2 * kRadius;
  params.batch_steps = 8;
  params.step_path = path;
  params.layout = layout;
  params.resident_teams = teams;
  host::System<Space> system(Space(), params, p);
  system.setWalls(-1.0, 1.0, -1.0, 1.0);
  system.setTimestep(1.0e-6);
  try {
    system.advance(16);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

/// Launches, batches and cut batches of a SampleGroup of three samples.
struct GroupCounts {
  std::int64_t launches = 0, batches = 0, cut = 0;
};

/// Runs `sample(k)` for k = 0, 1, 2 on three threads as the members of one SampleGroup.
template <class Sample>
GroupCounts inGroupOfThree(const Sample& sample) {
  host::SampleGroup group(3);
  std::vector<std::thread> threads;
  for (int k = 0; k < 3; ++k)
    threads.emplace_back([&, k]() {
      std::unique_lock<std::mutex> held(group.hostLock());
      host::SampleGroup::enter(held);
      sample(k);
      group.leave();
    });
  for (auto& t : threads) t.join();
  return {group.launches(), group.batches(), group.cut()};
}

} // namespace

TEMPLATE_LIST_TEST_CASE("Resident step: 1e4 protocol steps give the launches' bits", "[resident]",
                        gavel::test::Backends) {
  using Space = TestType;
  constexpr std::int64_t steps = 10000;
  const Outcome launches = run<Space>(host::StepPath::Launches, steps);
  const Outcome resident = run<Space>(host::StepPath::Resident, steps);
  // the protocol reaches every end of a batch: records buffer, rebuilds, gate transitions
  long gate_stops = 0;
  for (const auto& call : launches.calls) gate_stops += (call.second & kernels::kStopGate) != 0;
  INFO(Space::name() << ": " << launches.calls.size() << " advance() calls, " << gate_stops
                     << " gate stops, " << launches.rebuilds << " rebuilds, "
                     << launches.control.gate_transitions << " transitions");
  CHECK(launches.rebuilds >= 2);
  CHECK(gate_stops >= 1);
  REQUIRE(launches.records.size() == static_cast<std::size_t>(steps));
  CHECK(resident.calls == launches.calls);
  CHECK(resident.rebuilds == launches.rebuilds);
  CHECK(countDifferences(launches, resident) == 0);
}

TEMPLATE_LIST_TEST_CASE("Resident step: several teams per sample give the launches' bits",
                        "[resident]", gavel::test::Backends) {
  using Catch::Contains;
  using Space = TestType;
  constexpr bool card =
      !Kokkos::SpaceAccessibility<Kokkos::HostSpace, typename Space::memory_space>::accessible;
  if constexpr (!card) {
    // a host backend runs a sample's resident step on one thread
    CHECK_THROWS_WITH(
        run<Space>(host::StepPath::Resident, 100, 1.0, 700, 0, host::StepLayout::Pairs, 2),
        Contains("run.resident_teams = 2") && Contains("expected 0 (choose) to 1"));
    const Outcome one =
        run<Space>(host::StepPath::Resident, 2000, 1.0, 700, 0, host::StepLayout::Pairs, 1);
    CHECK(countDifferences(run<Space>(host::StepPath::Resident, 2000), one) == 0);
  } else {
    constexpr std::int64_t steps = 10000;
    const Outcome launches = run<Space>(host::StepPath::Launches, steps);
    // 1252 disks: 10 particle blocks, about 24 pair blocks; 0 takes one team per pair block
    for (const int teams : {2, 7, 0}) {
      const Outcome resident =
          run<Space>(host::StepPath::Resident, steps, 1.0, 700, 0, host::StepLayout::Pairs, teams);
      INFO(Space::name() << ", run.resident_teams = " << teams);
      CHECK(resident.calls == launches.calls);
      CHECK(resident.rebuilds == launches.rebuilds);
      CHECK(countDifferences(launches, resident) == 0);
    }
    CHECK_THROWS_WITH(
        run<Space>(host::StepPath::Resident, 100, 1.0, 700, 0, host::StepLayout::Pairs, 100000),
        Contains("run.resident_teams = 100000") && Contains("the teams must all run at once"));
  }
}

#ifdef KOKKOS_ENABLE_SERIAL
TEST_CASE("Resident step: the barrier across teams gives up when a team never arrives",
          "[resident]") {
  // On Serial the teams of a league run one after the other, so team 0 waits at the barrier
  // for team 1, which cannot start: team 0 gives up (the teams were not all resident) and sets
  // the flag. Team 1 then arrives last and passes that barrier (every team has arrived), and
  // gives up at its next one, where it sees the flag.
  using Space = Kokkos::Serial;
  using Step = kernels::ResidentStep<Space, Space::memory_space>;
  Step step;
  step.teams = 2;
  step.arrivals = Kokkos::View<unsigned long long*, Space::memory_space>("arrivals", 2);
  Kokkos::View<int*, Space::memory_space> first("first", 2), second("second", 2);
  Kokkos::parallel_for("barrier", Kokkos::TeamPolicy<Space>(Space(), 2, 1),
                       [=](const Step::member_type& team) {
                         const int t = team.league_rank();
                         unsigned long long barriers = 0;
                         first(t) = step.sync(team, barriers) ? 1 : 0;
                         if (first(t)) second(t) = step.sync(team, barriers) ? 1 : 0;
                       });
  CHECK(first(0) == 0);
  CHECK(first(1) == 1);
  CHECK(second(1) == 0);
  CHECK(step.arrivals(0) == 3); // both at the first barrier, team 1 at the second
  CHECK(step.arrivals(1) == 1); // the flag
}
#endif

TEMPLATE_LIST_TEST_CASE("Resident step: a kernel error stops it at the launches' step",
                        "[resident]", gavel::test::Backends) {
  using Catch::Contains;
  using Space = TestType;
  const std::string launches = overlapError<Space>(host::StepPath::Launches);
  const std::string resident = overlapError<Space>(host::StepPath::Resident);
  INFO(launches);
  CHECK_THAT(launches, Contains("particle 25 overlaps a neighbour by more than its radius"));
  CHECK(resident == launches); // the same step number and particle
  if constexpr (!Kokkos::SpaceAccessibility<Kokkos::HostSpace,
                                            typename Space::memory_space>::accessible)
    CHECK(overlapError<Space>(host::StepPath::Resident, host::StepLayout::Pairs, 3) == launches);
}

TEMPLATE_LIST_TEST_CASE("Resident group: three samples in one launch per batch keep their bits",
                        "[resident]", gavel::test::Backends) {
  using Space = TestType;
  constexpr std::int64_t steps = 10000;
  // three protocols whose batches end at different steps (platen speeds 1, 1.6 and 0.7;
  // records buffers of 700, 500 and 900 steps)
  const double rates[3] = {1.0, 1.6, 0.7};
  const int buffers[3] = {700, 500, 900};
  Outcome alone[3], grouped[3];
  for (int k = 0; k < 3; ++k)
    alone[k] = run<Space>(host::StepPath::Launches, steps, rates[k], buffers[k]);
  const auto [launches, batches, cut] = inGroupOfThree([&](int k) {
    grouped[k] = run<Space>(host::StepPath::Resident, steps, rates[k], buffers[k]);
  });
  CHECK(cut == 0); // no sample paces
  INFO(Space::name() << ": " << launches << " group launches for " << batches << " batches");
  // the launches were shared, and some held fewer than three batches: the samples' batches
  // ended at different steps, and a sample that had ended left the others to go on
  CHECK(batches > launches);
  CHECK(batches < 3 * launches);
  for (int k = 0; k < 3; ++k) {
    INFO("sample " << k);
    CHECK(grouped[k].calls == alone[k].calls);
    CHECK(countDifferences(alone[k], grouped[k]) == 0);
  }
}

TEMPLATE_LIST_TEST_CASE(
    "Resident group: a pacing sample's short batches cap the others', bits kept", "[resident]",
    gavel::test::Backends) {
  using Space = TestType;
  constexpr std::int64_t steps = 6000;
  // sample 0 advances 100 steps per call and paces the group (as a preparation does); samples
  // 1 and 2 ask for their whole run, in batches of their records buffers (700 and 500 steps)
  const int buffers[3] = {700, 700, 500};
  const std::int64_t paces[3] = {100, 0, 0};
  Outcome alone[3], grouped[3];
  for (int k = 0; k < 3; ++k)
    alone[k] = run<Space>(host::StepPath::Launches, steps, 1.0, buffers[k], paces[k]);
  const auto [launches, batches, cut] = inGroupOfThree([&](int k) {
    grouped[k] = run<Space>(host::StepPath::Resident, steps, 1.0, buffers[k], paces[k]);
  });
  INFO(Space::name() << ": " << launches << " group launches for " << batches << " batches, " << cut
                     << " cut");
  // every launch holds sample 0's batch of at most 100 steps, and the others' batches are cut
  // to it: the three samples advance side by side, nearly three batches per launch (unpaced,
  // samples 1 and 2 would finish in about 6000 / 500 launches and leave sample 0 alone for
  // most of its 60 calls: about 1.3 batches per launch)
  CHECK(launches >= steps / 100);
  CHECK(batches >= 2.5 * launches);
  CHECK(cut >= steps / 100);
  for (int k = 0; k < 3; ++k) {
    INFO("sample " << k);
    CHECK(grouped[k].calls == alone[k].calls);
    CHECK(countDifferences(alone[k], grouped[k]) == 0);
  }
}

TEMPLATE_LIST_TEST_CASE("Step path: auto takes the resident step on Serial only, a request wins",
                        "[resident]", gavel::test::Backends) {
  using Space = TestType;
  const bool serial =
#ifdef KOKKOS_ENABLE_SERIAL
      std::is_same_v<Space, Kokkos::Serial>;
#else
      false;
#endif
  for (const std::int64_t n : {200, 1593, 6374, 1000000}) {
    INFO(Space::name() << ", N = " << n);
    CHECK(host::chooseStepPath<Space>(host::StepPath::Auto, n) ==
          (serial ? host::StepPath::Resident : host::StepPath::Launches));
    CHECK(host::chooseStepPath<Space>(host::StepPath::Launches, n) == host::StepPath::Launches);
    CHECK(host::chooseStepPath<Space>(host::StepPath::Resident, n) == host::StepPath::Resident);
  }
  // the System runs what the rule chose, and reports it
  const auto prep = test::preparedPacking(313, 77);
  host::SystemParameters params;
  params.step_path = host::StepPath::Auto;
  host::System<Space> s(Space(), params, prep.particles);
  CHECK(s.parameters().step_path == (serial ? host::StepPath::Resident : host::StepPath::Launches));
}

TEMPLATE_LIST_TEST_CASE("Row step: 1e4 protocol steps give the two passes' bits", "[rows]",
                        gavel::test::Backends) {
  using Space = TestType;
  constexpr std::int64_t steps = 10000;
  constexpr int batch = 699; // odd: batches that end with the buffer swap the buffers
  const auto launches = host::StepPath::Launches;
  const Outcome pairs = run<Space>(launches, steps, 1.0, batch);
  const Outcome rows = run<Space>(launches, steps, 1.0, batch, 0, host::StepLayout::Rows);
  INFO(Space::name() << ": " << rows.calls.size() << " advance() calls, " << rows.rebuilds
                     << " rebuilds");
  CHECK(pairs.rebuilds >= 2);
  // a batch ends at a rebuild, at the end of an advance() call (a gate stop) or with the full
  // buffer: with fewer of the first two than steps / batch, some batches are full, of an odd
  // number of steps, after which the state's buffers are swapped
  CHECK(pairs.rebuilds + static_cast<std::int64_t>(pairs.calls.size()) < steps / batch);
  REQUIRE(pairs.records.size() == static_cast<std::size_t>(steps));
  CHECK(rows.calls == pairs.calls);
  CHECK(rows.rebuilds == pairs.rebuilds);
  CHECK(countDifferences(pairs, rows) == 0);
}

TEMPLATE_LIST_TEST_CASE("Row step: a kernel error stops it at the two passes' step", "[rows]",
                        gavel::test::Backends) {
  using Catch::Contains;
  using Space = TestType;
  const auto launches = host::StepPath::Launches;
  const std::string pairs = overlapError<Space>(launches);
  const std::string rows = overlapError<Space>(launches, host::StepLayout::Rows);
  INFO(pairs);
  CHECK_THAT(pairs, Contains("particle 25 overlaps a neighbour by more than its radius"));
  CHECK(rows == pairs);
}

TEMPLATE_LIST_TEST_CASE("Row step: the resident path refuses it, auto takes the launches", "[rows]",
                        gavel::test::Backends) {
  using Space = TestType;
  const auto prep = test::preparedPacking(313, 77);
  host::SystemParameters params;
  params.layout = host::StepLayout::Rows;
  params.step_path = host::StepPath::Resident;
  try {
    host::System<Space> s(Space(), params, prep.particles);
    FAIL("the resident path took the row layout");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) ==
          "gavel::System: the row layout (StepLayout::Rows) runs on the launches path only, got "
          "the resident step path");
  }
  params.step_path = host::StepPath::Auto;
  const host::System<Space> s(Space(), params, prep.particles);
  CHECK(s.parameters().step_path == host::StepPath::Launches);
}
