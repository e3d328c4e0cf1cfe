// The fused step of the host backends (kernels/Wavefront.hpp) against the two-pass step: the
// same packing loaded by the platens for 800 steps, with rebuilds, gives bitwise the same
// particles and the same per-step energies and wall forces for every number of segments. The
// fused step only moves where the pair results are stored (rings per segment, a region for the
// deferred blocks), so anything else, a ring too small or a block integrated before its last
// pair, shows as a difference.
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <algorithm>
#include <catch2/catch.hpp>
#include <numeric>
#include <random>
#include <vector>

namespace {

using namespace gavel;

struct Outcome {
  host::HostParticles particles; ///< in memory order
  std::vector<kernels::StepRecord> records;
  kernels::WavefrontPlan<Kokkos::HostSpace> plan; ///< the plan of the last rebuild
  std::int64_t rebuilds = 0;
};

/// A 4800-disk jammed packing, in cell order (reorder) or in random memory order (no reorder:
/// every block's neighbours spread over the whole set, so the plan defers most blocks).
template <class Space>
Outcome run(int segments, bool reorder) {
  static const auto prep = test::tiledPacking(test::preparedPacking(300, 4321), 4, 4);
  host::HostParticles p = prep.particles;
  if (!reorder) { // shuffle the memory order (IDs travel with the disks)
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937_64(7));
    p = test::gathered(p, order);
  }
  host::SystemParameters params;
  params.contact.friction = 0.5;
  params.reorder = reorder;
  params.batch_steps = 250;
  params.wavefront_segments = segments;
  host::System<Space> s(Space(), params, p);
  s.setWalls(prep.walls[0], prep.walls[1], prep.walls[2], prep.walls[3]);
  s.setTimestep(prep.dt);
  auto& c = s.control();
  c.wall_mode[kernels::kBottom] = c.wall_mode[kernels::kTop] =
      static_cast<int>(kernels::WallMode::Platen);
  // 1e-3 of the height in 800 steps: the disks near the platens move past s/2 (rebuilds)
  c.platen_speed = 0.5 * 1e-3 * (prep.walls[3] - prep.walls[2]) / (800 * prep.dt);
  s.pushControl();
  Outcome out;
  const std::int64_t rebuilds_before = s.rebuilds();
  s.advance(800, [&](const kernels::StepRecord* rows, std::size_t n) {
    out.records.insert(out.records.end(), rows, rows + n);
  });
  out.rebuilds = s.rebuilds() - rebuilds_before;
  out.particles = s.hostParticles();
  const auto& plan = s.wavefront();
  out.plan.segments = plan.segments;
  out.plan.blocks = plan.blocks;
  out.plan.deferred_blocks = plan.deferred_blocks;
  out.plan.ring_blocks = plan.ring_blocks;
  return out;
}

long countDifferences(const Outcome& a, const Outcome& b) {
  long differ = 0;
  REQUIRE(a.particles.size() == b.particles.size());
  differ += test::particleDifferences(a.particles, b.particles);
  REQUIRE(a.records.size() == b.records.size());
  for (std::size_t k = 0; k < a.records.size(); ++k) {
    const auto& r = a.records[k];
    const auto& t = b.records[k];
    differ += !test::sameBits(r.energy.elastic_energy, t.energy.elastic_energy);
    differ += !test::sameBits(r.energy.kinetic_energy, t.energy.kinetic_energy);
    differ += !test::sameBits(r.dissipated[kernels::kFriction], t.dissipated[kernels::kFriction]);
    differ += !test::sameBits(r.dissipated[kernels::kDamping], t.dissipated[kernels::kDamping]);
    for (int w = 0; w < kernels::kWallCount; ++w) {
      differ += !test::sameBits(r.wall_force[w], t.wall_force[w]);
      differ += !test::sameBits(r.work[w], t.work[w]);
    }
  }
  return differ;
}

template <class Space>
void checkSegmentations() {
  for (bool reorder : {true, false}) {
    const Outcome reference = run<Space>(-1, reorder);
    CHECK(reference.plan.segments == 0);
    CHECK(reference.rebuilds >= 2);
    for (int segments : {1, 2, 3, 5}) {
      const Outcome fused = run<Space>(segments, reorder);
      INFO("reorder " << reorder << ", segments " << segments << ": " << fused.plan.blocks
                      << " blocks, ring " << fused.plan.ring_blocks << " blocks, "
                      << fused.plan.deferred_blocks << " deferred, " << fused.rebuilds
                      << " rebuilds");
      REQUIRE(fused.plan.segments == segments);
      CHECK(fused.rebuilds == reference.rebuilds);
      if (reorder) {
        // cell order: short rings (that wrap, where a segment has more blocks than its ring),
        // few deferred blocks
        if (segments <= 2) CHECK(fused.plan.ring_blocks < fused.plan.blocks / segments);
        CHECK(fused.plan.deferred_blocks <= 4 * (segments - 1));
        if (segments > 1) CHECK(fused.plan.deferred_blocks > 0);
      } else if (segments > 1) {
        CHECK(fused.plan.deferred_blocks > fused.plan.blocks / 2); // random order
      }
      CHECK(countDifferences(reference, fused) == 0);
    }
  }
}

} // namespace

TEMPLATE_LIST_TEST_CASE("The fused step gives the two-pass step's bits for any segmentation",
                        "[wavefront]", gavel::test::Backends) {
  using Space = TestType;
  if constexpr (!Kokkos::SpaceAccessibility<Kokkos::HostSpace,
                                            typename Space::memory_space>::accessible) {
    SUCCEED("the fused step is for host backends; a device runs the two passes");
  } else {
    checkSegmentations<Space>();
  }
}
