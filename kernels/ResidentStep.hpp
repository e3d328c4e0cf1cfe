#pragma once
/// \file ResidentStep.hpp
/// The resident step: one kernel launch advances a sample by up to a batch of steps. Per step
/// the kernel runs what StepKernels::launch (StepKernel.hpp) and the controller (ControlFunctor,
/// Control.hpp) run as separate launches, with team barriers where the launches ended:
///
///   pair pass over all pair blocks        (PairFunctor::evaluate, block by block)
///   barrier
///   particle pass over all blocks         (StepFunctor::integrate, block by block)
///   barrier
///   controller                            (the block tallies in block order, controlStep)
///   barrier
///
/// and it ends the batch at the first step whose controller set kinematics.stop (rebuild
/// needed, gate transition with stop_on_gate, kernel error), or after `batch` steps (the
/// records buffer). A stopped batch leaves the same state as the launches, which skip every
/// step after the stop.
///
/// One team per sample (league size 1), or on CUDA several (`teams`, a league of them): team t
/// takes the pair blocks and the particle blocks t, t + teams, t + 2 teams, ..., team 0 runs
/// the controller, and a barrier across the teams (sync) stands where one team has its
/// team_barrier. The team size and the block sizes are those of StepLaunch, and each block is
/// evaluated by one team as in the separate kernels, so every team reduction (a block's tally,
/// the controller's sum of the block tallies) has the same operands in the same order and the
/// trajectory has the same bits as the launches, for any number of teams: on CUDA a team of
/// StepLaunch<Cuda>::team_size threads, one pair or particle per thread as in the separate
/// kernels; on the host backends one thread (teams = 1), which walks the fused plan of
/// Wavefront.hpp (one segment when the host chose this path) and then sums the tallies as
/// ControlFunctor::runOnHost does.
///
/// The barrier across teams is the one of CUDA's cooperative groups (grid sync), written with
/// Kokkos atomics: each team's first thread fences (its team's writes of the phase are visible
/// on the device), adds one to a counter of arrivals and waits until every team has arrived at
/// this barrier (the counter reaches teams times the barriers passed), then fences again, so
/// that the team's loads after the barrier see every team's writes before it; a team barrier
/// on each side gives the same to the other threads of the team. It needs all the teams on
/// the card at once: System launches at most one team per SM, and a team that waits a few
/// seconds (the teams were not all resident, e.g. another process held SMs) sets a flag, and
/// every team ends the batch at its next barrier (a team that arrives at the given-up barrier
/// last passes it and stops at the next one; tests/unit/ResidentStepTest.cpp); System then
/// throws.
///
/// Memory visibility: every phase reads what another thread of the team wrote in the phase
/// before (pair results, block tallies, the controller's state), and on CUDA team_barrier is
/// __syncthreads, after which the block's global writes are visible to the whole block. The
/// controller's stop flag is read by every thread after the barrier that follows it, so all
/// threads leave the loop at the same step.
#include "kernels/Control.hpp"
#include "kernels/StepKernel.hpp"
#include "kernels/StepLaunch.hpp"
#include "kernels/StepTally.hpp"
#include <Kokkos_Core.hpp>
#include <cstdint>

namespace gavel::kernels {

/// Clock cycles of the phases of a resident batch, as seen by the first thread of the first
/// team (on CUDA; on the host backends every reading is 0): [kPhasePairs] its pair blocks,
/// [kPhasePairsWait] the barrier after the pair pass (the wait for the other teams' pair
/// blocks), [kPhaseParticles], [kPhaseParticlesWait], [kPhaseControlSum] the controller's sum
/// of the block tallies, [kPhaseControl] the rest of the controller (controlStep),
/// [kPhaseControlWait] the barrier after it; [kPhaseSteps] the steps counted. After them, one entry
/// per particle block, the cycles of its integration as seen by the first thread of the team that
/// ran it, and then one per team, the cycles of that team's pair blocks.
enum ResidentPhase : int {
  kPhasePairs,
  kPhasePairsWait,
  kPhaseParticles,
  kPhaseParticlesWait,
  kPhaseControlSum,
  kPhaseControl,
  kPhaseControlWait,
  kPhaseSteps,
  kResidentPhases
};

struct PhaseClock {
  bool on = false;
  long long last = 0;
  unsigned long long sum[kResidentPhases] = {};
  KOKKOS_INLINE_FUNCTION explicit PhaseClock(bool measure)
      : on(measure)
      , last(now()) {}
  KOKKOS_INLINE_FUNCTION static long long now() {
#ifdef __CUDA_ARCH__
    return clock64();
#else
    return 0;
#endif
  }
  /// Adds the cycles since the last mark to `phase`.
  KOKKOS_INLINE_FUNCTION void mark(int phase) {
    if (!on) return;
    const long long t = now();
    sum[phase] += static_cast<unsigned long long>(t - last);
    last = t;
  }
};

/// Up to `batch` steps and their controller in one launch of one team (see the file comment).
template <class ExecSpace, class MemorySpace>
struct ResidentStep {
  using Launch = StepLaunch<ExecSpace>;
  using member_type = typename Kokkos::TeamPolicy<ExecSpace>::member_type;
  static constexpr bool host_memory =
      Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemorySpace>::accessible;

  StepKernels<ExecSpace, MemorySpace> step; ///< the passes, wired to the system's state
  ControlFunctor<ExecSpace, MemorySpace> controller;
  std::int64_t batch = 0; ///< most steps of this launch (the records buffer) [steps]
  /// Teams of the launch (league size) [1]: 1, or on CUDA up to one per SM (file comment).
  int teams = 1;
  /// The barrier across teams (teams > 1): [0] arrivals since the launch, [1] non-zero once a
  /// team gave up waiting. Zeroed by launch().
  Kokkos::View<unsigned long long*, MemorySpace> arrivals;
  /// kResidentPhases sums of PhaseClock (the first thread of the first team), then one per
  /// particle block and one per team (ResidentPhase's comment), when the View is allocated
  /// (System: GAVEL_RESIDENT_CYCLES set, a benchmark's diagnostic).
  Kokkos::View<unsigned long long*, MemorySpace> cycles;

  /// A league of `teams` teams of Launch::team_size threads for one sample.
  Kokkos::TeamPolicy<ExecSpace> policy(const ExecSpace& space) const {
    return Kokkos::TeamPolicy<ExecSpace>(space, teams, Launch::team_size);
  }

  void launch(const ExecSpace& space) const {
    if (teams > 1) Kokkos::deep_copy(space, arrivals, 0ull);
    Kokkos::parallel_for("gavel::ResidentStep", policy(space), *this);
  }

  KOKKOS_INLINE_FUNCTION void operator()(const member_type& team) const {
    // the team's rank among the sample's teams (in a ResidentGroup the league's rank is the
    // sample's, and each sample has one team)
    const int rank = teams > 1 ? team.league_rank() : 0;
    PhaseClock clock(cycles.extent(0) > 0 && rank == 0 && team.team_rank() == 0);
    steps(team, rank, clock);
    if (clock.on)
      for (int k = 0; k < kResidentPhases; ++k) cycles(k) += clock.sum[k];
  }

  KOKKOS_INLINE_FUNCTION void steps(const member_type& team, int rank, PhaseClock& clock) const {
    unsigned long long barriers = 0; // passed in this launch
    for (std::int64_t s = 0; s < batch; ++s) {
      // written by the controller of the step before, read after the barrier that followed it
      const StepKinematics kin = step.particles.control().kinematics;
      if (kin.stop) return;
      clock.sum[kPhaseSteps] += 1;
      if (!passes(team, rank, kin, barriers, clock)) return;
      if (!sync(team, barriers)) return; // the block tallies are complete
      clock.mark(kPhaseParticlesWait);
      if (rank == 0) control(team, clock);
      clock.mark(kPhaseControl);
      if (!sync(team, barriers)) return; // the controller's state (walls, stop) is visible
      clock.mark(kPhaseControlWait);
    }
  }

  /// The pair pass and the particle pass of one step; false if a barrier gave up.
  KOKKOS_INLINE_FUNCTION bool passes(const member_type& team, int rank, const StepKinematics& kin,
                                     unsigned long long& barriers, PhaseClock& clock) const {
    if constexpr (host_memory) {
      if (step.plan.segments > 0) { // the fused walk of WavefrontStep, segment after segment
        const WavefrontStep<ExecSpace, MemorySpace> fused{step.pairs, step.particles, step.plan};
        for (int t = 0; t < step.plan.segments; ++t) fused.walkSegment(team, t, kin);
        for (int q = 0; q < step.plan.deferred_blocks; ++q) fused.integrateDeferred(team, q, kin);
        return true;
      }
    }
    // the blocks of StepKernels::launch: pair blocks of Launch::pair_block_size pairs, particle
    // blocks of Launch::block_size particles, every teams-th one from the team's rank
    const int pairs = step.pairs.pairs;
    const int blocks = (step.particles.n + Launch::block_size - 1) / Launch::block_size;
    // GAVEL_RESIDENT_CYCLES: every team's first thread times its own blocks (cycles' layout above)
    const bool timing = cycles.extent(0) > 0 && team.team_rank() == 0;
    const long long pairs_begin = timing ? PhaseClock::now() : 0;
    for (int begin = rank * Launch::pair_block_size; begin < pairs;
         begin += teams * Launch::pair_block_size) {
      const int end =
          begin + Launch::pair_block_size < pairs ? begin + Launch::pair_block_size : pairs;
      step.pairs.evaluate(team, begin, end, kin.dt, 0);
    }
    if (timing && kResidentPhases + blocks + rank < static_cast<int>(cycles.extent(0)))
      cycles(kResidentPhases + blocks + rank) +=
          static_cast<unsigned long long>(PhaseClock::now() - pairs_begin);
    clock.mark(kPhasePairs);
    if (!sync(team, barriers)) return false; // every pair's results are in its slots
    clock.mark(kPhasePairsWait);
    for (int m = rank; m < blocks; m += teams) {
      const long long begin = timing ? PhaseClock::now() : 0;
      step.particles.integrate(team, m, kin, 0, 0);
      if (timing && kResidentPhases + m < static_cast<int>(cycles.extent(0)))
        cycles(kResidentPhases + m) += static_cast<unsigned long long>(PhaseClock::now() - begin);
    }
    clock.mark(kPhaseParticles);
    return true;
  }

  /// A barrier of the team, and with teams > 1 across the teams (file comment); false if the
  /// wait was given up, in this team or another.
  KOKKOS_INLINE_FUNCTION bool sync(const member_type& team, unsigned long long& barriers) const {
    team.team_barrier();
    if (teams == 1) return true;
    barriers += 1;
    int passed = 1;
    if (team.team_rank() == 0) {
      Kokkos::memory_fence();
      Kokkos::atomic_fetch_add(&arrivals(0), 1ull);
      const unsigned long long target = barriers * static_cast<unsigned long long>(teams);
      volatile unsigned long long* count = arrivals.data();
      // a few seconds of waiting (2^23 volatile loads, each a round trip to the L2)
      for (long long spin = 0; count[0] < target; ++spin) {
        if ((spin & 1023) == 1023 && (count[1] != 0 || spin > (1ll << 23))) {
          count[1] = 1;
          passed = 0;
          break;
        }
      }
      Kokkos::memory_fence();
    }
    team.team_broadcast(passed, 0); // a team barrier too
    return passed != 0;
  }

  /// ControlFunctor's work: the block tallies summed, then controlStep.
  KOKKOS_INLINE_FUNCTION void control(const member_type& team, PhaseClock& clock) const {
    if constexpr (Launch::team_size == 1) { // ControlFunctor::runOnHost, on the team's thread
      StepTally total;
      for (int b = 0; b < controller.blocks; ++b) total += controller.block_tally(b);
      controller.finish(total);
    } else { // ControlFunctor::operator() (the stop flag is clear here)
      const StepTally total = controller.sum(team);
      clock.mark(kPhaseControlSum);
      Kokkos::single(Kokkos::PerTeam(team), [&]() { controller.finish(total); });
    }
  }
};

/// Many samples' resident batches in one launch: a league of `samples` teams, team k runs the
/// batch of `steps[k]` (ResidentStep::operator() above, with its own sample's state and
/// controller). The teams share nothing, so each sample's trajectory has the bits it has
/// when its ResidentStep is launched alone. The launch returns when every team has ended its
/// batch. `steps` points to `samples` functors in MemorySpace (host/SampleGroup.hpp copies them
/// there, bytewise, as Kokkos copies a functor for a launch).
template <class ExecSpace, class MemorySpace>
struct ResidentGroup {
  using Step = ResidentStep<ExecSpace, MemorySpace>;
  using member_type = typename Step::member_type;

  const Step* steps = nullptr; ///< the samples' batches, in MemorySpace
  int samples = 0;             ///< league size [1]

  void launch(const ExecSpace& space) const {
    Kokkos::parallel_for("gavel::ResidentGroup",
                         Kokkos::TeamPolicy<ExecSpace>(space, samples, Step::Launch::team_size),
                         *this);
  }

  KOKKOS_INLINE_FUNCTION void operator()(const member_type& team) const {
    // A copy of the sample's functor, made once per launch: its Views' pointers and extents
    // then live in registers for the whole batch. Through `steps` itself the compiler must
    // assume that every store of the batch might change them (they are in global memory like
    // the state), and it reloads them from memory at every pair and every disk; nvcc's PTX for
    // sm_90 of the two forms shows it (the functor of a ResidentStep launched alone is in
    // constant memory, which no store can change, and its loads are hoisted too).
    const Step step = steps[team.league_rank()];
    step(team);
  }
};

} // namespace gavel::kernels
