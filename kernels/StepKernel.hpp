#pragma once
/// \file StepKernel.hpp
/// One DEM step (docs/method.md section 11): ball-ball contacts from the
/// Verlet list (section 2.1 there), ball-wall contacts (2.2), Cundall local damping (3.1),
/// leapfrog kick and drift (3.2), and the step's tallies (7), then the controller
/// (ControlFunctor, Control.hpp). This file launches the passes in order (StepKernels).
/// Section numbers in this file are those of docs/method.md.
///
/// Layout and determinism (docs/method.md section 10.4): full neighbour rows plus a half list of
/// the same pairs (NeighborList.hpp). A step is two passes. The pair pass (PairPass.hpp) evaluates
/// every listed pair once, in its canonical frame (a = lower global ID), stores the new F_t (kept
/// per pair between rebuilds) and the energies per pair, and writes the forces and torques into
/// both slots of the pair in the compact rows (f_a to a's slot, f_b = -f_a to b's). The particle
/// pass (ParticlePass.hpp) reads its own row in slot order, with no indirection, and integrates;
/// after each batch the host writes F_t back into both slots of the rows. Each particle accumulates
/// only its own force and torque, in the order of its row, with no atomics; the sums are the same
/// IEEE operations, in the same order, as when each particle evaluated its contacts itself.
/// Particles are processed in fixed blocks (one team each); the block tallies are reduced in block
/// order by the controller, so results do not depend on the thread count. Positions and velocities
/// are updated in place by the particle pass (no pair still to be evaluated reads them, and each
/// particle writes only its own); a step skipped because the batch was stopped writes nothing.
///
/// On CUDA the two passes are two launches over all pairs and all particles. On the host
/// backends they are fused (WavefrontStep.hpp, plan in Wavefront.hpp): each thread walks its
/// segment of blocks, evaluates the pairs of a block and integrates every block whose last
/// pair is done, so the pair results are read back from cache; blocks shared by two segments
/// are integrated by a second launch. The arithmetic and its order are the same either way.
///
/// The row step (RowPass.hpp) is the third layout, one pass per step: each particle evaluates
/// its own full row, every contact twice, with the same bits as the two passes. It reads one
/// buffer of positions and velocities and writes the other, so StepKernels holds it twice, one
/// for each direction, and the caller gives the parity of the step.
#include "kernels/Control.hpp"
#include "kernels/PairPass.hpp"
#include "kernels/ParticlePass.hpp"
#include "kernels/RowPass.hpp"
#include "kernels/StepLaunch.hpp"
#include "kernels/StepTally.hpp"
#include "kernels/Wavefront.hpp"
#include "kernels/WavefrontStep.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

/// The passes of a step, launched in order on one execution space instance: the row step when
/// `by_rows` is set, else the fused step when a plan is set (host backends), else the pair pass
/// and then the particle pass.
template <class ExecSpace, class MemorySpace>
struct StepKernels {
  using Launch = StepLaunch<ExecSpace>;
  PairFunctor<ExecSpace, MemorySpace> pairs;
  StepFunctor<ExecSpace, MemorySpace> particles;
  WavefrontPlan<MemorySpace> plan; ///< segments == 0: two passes
  /// The row step, rows[0] reading the state's buffers and writing the other ones, rows[1] the
  /// other way (launch's `parity`); used when by_rows is non-zero.
  RowStep<ExecSpace, MemorySpace> rows[2];
  int by_rows = 0;

  int pairBlocks() const {
    return (pairs.pairs + Launch::pair_block_size - 1) / Launch::pair_block_size;
  }
  int particleBlocks() const { return (particles.n + Launch::block_size - 1) / Launch::block_size; }
  /// Contacts and walls only, no change of state (the benchmark's split of a step).
  void setForcesOnly(bool on) {
    pairs.forces_only = particles.forces_only = on ? 1 : 0;
    rows[0].base.forces_only = rows[1].base.forces_only = on ? 1 : 0;
  }
  void setControl(const Kokkos::View<ControlState, MemorySpace>& control,
                  const Kokkos::View<StepTally*, MemorySpace>& block_tally,
                  const Kokkos::View<int*, MemorySpace>& errors) {
    pairs.control = particles.control = control;
    pairs.errors = particles.errors = errors;
    particles.block_tally = block_tally;
    for (auto& r : rows) {
      r.base.control = control;
      r.base.errors = errors;
      r.base.block_tally = block_tally;
    }
  }

  /// One step. `parity` (0 or 1) matters for the row step only: the number of steps since the
  /// state's buffers were last swapped, modulo 2 (System::advance).
  void launch(const ExecSpace& space, int parity = 0) const {
    if (by_rows) {
      using Rows = RowStep<ExecSpace, MemorySpace>;
      Kokkos::parallel_for("gavel::RowStep", stepPolicy<Rows>(space, particleBlocks()),
                           rows[parity & 1]);
      return;
    }
    if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemorySpace>::accessible) {
      if (plan.segments > 0) {
        using Fused = WavefrontStep<ExecSpace, MemorySpace>;
        const Fused fused{pairs, particles, plan};
        Kokkos::parallel_for("gavel::StepKernel(fused)",
                             Kokkos::TeamPolicy<ExecSpace, typename Fused::Segments>(
                                 space, plan.segments, Launch::team_size),
                             fused);
        if (plan.deferred_blocks > 0)
          Kokkos::parallel_for("gavel::StepKernel(deferred)",
                               Kokkos::TeamPolicy<ExecSpace, typename Fused::Deferred>(
                                   space, plan.deferred_blocks, Launch::team_size),
                               fused);
        return;
      }
    }
    const int pair_blocks = pairBlocks();
    if (pair_blocks > 0)
      Kokkos::parallel_for("gavel::PairKernel",
                           stepPolicy<PairFunctor<ExecSpace, MemorySpace>>(space, pair_blocks),
                           pairs);
    Kokkos::parallel_for("gavel::StepKernel",
                         stepPolicy<StepFunctor<ExecSpace, MemorySpace>>(space, particleBlocks()),
                         particles);
  }
};

} // namespace gavel::kernels
