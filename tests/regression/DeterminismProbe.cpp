// Prints a hash of the full state after a loaded, frictional packing has run for a while, on
// every enabled host backend. determinism.cmake runs it with OMP_NUM_THREADS = 1 and 2 and
// requires the same output: the fixed-order block reductions make the trajectory independent of
// the thread count (and Serial equals OpenMP). With --resident every batch is one resident launch
// (kernels/ResidentStep.hpp) instead of launches per step, with --rows every step is the row step
// (kernels/RowPass.hpp) instead of the two passes or the fused step; the hash must not change.
#include "tests/unit/Fixtures.hpp"
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

namespace {

std::uint64_t fnv(std::uint64_t h, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

template <class Space>
std::uint64_t trajectoryHash(gavel::host::StepPath path, gavel::host::StepLayout layout) {
  using namespace gavel;
  const auto& prep = test::preparedPacking(400, 2024);
  host::SystemParameters params;
  params.batch_steps = 700; // batches end mid-way through rebuild intervals
  params.step_path = path;
  params.layout = layout;
  host::System<Space> s(Space(), params, prep.particles);
  s.setWalls(prep.walls[0], prep.walls[1], prep.walls[2], prep.walls[3]);
  s.setTimestep(prep.dt);
  auto& c = s.control();
  test::setBiaxialWalls(c, 0.5 * 2e-3 * (prep.walls[3] - prep.walls[2]) / (20000 * prep.dt));
  s.pushControl();
  std::uint64_t h = 1469598103934665603ull;
  s.advance(20000, [&](const kernels::StepRecord* rows, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      h = fnv(h, &rows[i].energy.elastic_energy, sizeof(double));
      h = fnv(h, &rows[i].energy.kinetic_energy, sizeof(double));
      h = fnv(h, &rows[i].dissipated[kernels::kDamping], sizeof(double));
      h = fnv(h, rows[i].work, sizeof(rows[i].work));
    }
  });
  const auto p = s.hostParticles();
  for (const auto* v : {&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque})
    h = fnv(h, v->data(), v->size() * sizeof(double));
  h = fnv(h, p.id.data(), p.id.size() * sizeof(int));
  const auto state = s.captureState();
  h = fnv(h, state.tangential_force.data(), state.tangential_force.size() * sizeof(double));
  return h;
}

} // namespace

int main(int argc, char* argv[]) {
  Kokkos::ScopeGuard guard(argc, argv);
  auto path = gavel::host::StepPath::Launches;
  auto layout = gavel::host::StepLayout::Pairs;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--resident") {
      path = gavel::host::StepPath::Resident;
    } else if (std::string(argv[i]) == "--rows") {
      layout = gavel::host::StepLayout::Rows;
    } else {
      std::fprintf(stderr,
                   "gavel_determinism_probe: unknown argument '%s' (expected --resident or "
                   "--rows)\n",
                   argv[i]);
      return 2;
    }
  }
#ifdef KOKKOS_ENABLE_SERIAL
  std::printf("Serial %016llx\n",
              static_cast<unsigned long long>(trajectoryHash<Kokkos::Serial>(path, layout)));
#endif
#ifdef KOKKOS_ENABLE_OPENMP
  std::printf("OpenMP %016llx\n",
              static_cast<unsigned long long>(trajectoryHash<Kokkos::OpenMP>(path, layout)));
#endif
  return 0;
}
