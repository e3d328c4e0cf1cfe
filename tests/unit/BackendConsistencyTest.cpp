// The same input on every enabled backend: 1e4 steps of a 5000-disk packing under the full
// protocol (platens, servo lateral walls, kinetic-energy gate, energy bookkeeping every step)
// agree in positions, velocities and energies. Host backends (Serial, OpenMP) agree bitwise (the
// same fixed-order reductions); a device backend (Cuda) to 1e-10 relative, the tolerance of the
// CUDA issue, before chaos separates the trajectories.
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

namespace {

using namespace gavel;

struct Trajectory {
  std::string backend;
  host::HostParticles particles;                                 ///< ordered by global ID
  std::vector<double> elastic, kinetic, friction, damping, work; ///< per step [J]
};

template <class Space>
Trajectory run(int steps) {
  static const auto prep = test::tiledPacking(test::preparedPacking(313, 77), 4, 4); // 5008 disks
  host::SystemParameters params;
  host::System<Space> s(Space(), params, prep.particles);
  s.setWalls(prep.walls[0], prep.walls[1], prep.walls[2], prep.walls[3]);
  s.setTimestep(prep.dt);
  auto& c = s.control();
  const double height = prep.walls[3] - prep.walls[2];
  c.strain_rate = 2.0e-8;
  test::setBiaxialWalls(c, 0.5 * c.strain_rate * height);
  test::enableGate(c, prep.particles);
  s.pushControl();
  Trajectory t;
  t.backend = Space::name();
  s.advance(steps, [&](const kernels::StepRecord* rows, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      t.elastic.push_back(rows[i].energy.elastic_energy);
      t.kinetic.push_back(rows[i].energy.kinetic_energy);
      t.friction.push_back(rows[i].dissipated[kernels::kFriction]);
      t.damping.push_back(rows[i].dissipated[kernels::kDamping]);
      t.work.push_back(rows[i].work[0] + rows[i].work[1] + rows[i].work[2] + rows[i].work[3]);
    }
  });
  t.particles = test::byId(s.hostParticles());
  return t;
}

/// Largest relative difference, each value against the scale of its array.
double worst(const std::vector<double>& a, const std::vector<double>& b) {
  double scale = 0, diff = 0;
  for (double v : a) scale = std::max(scale, std::fabs(v));
  for (std::size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::fabs(a[i] - b[i]));
  return scale > 0 ? diff / scale : diff;
}

template <class... Spaces>
std::vector<Trajectory> runAll(std::tuple<Spaces...>*, int steps) {
  return {run<Spaces>(steps)...};
}

} // namespace

TEST_CASE("Backend consistency: 1e4 steps of a 5000-disk packing under the full protocol",
          "[backends][slow]") {
  const auto trajectories = runAll(static_cast<test::Backends*>(nullptr), 10000);
  const Trajectory& reference = trajectories.front();
  for (std::size_t k = 1; k < trajectories.size(); ++k) {
    const Trajectory& t = trajectories[k];
    const double position = std::max(worst(reference.particles.x, t.particles.x),
                                     worst(reference.particles.y, t.particles.y));
    const double velocity = std::max(worst(reference.particles.vx, t.particles.vx),
                                     worst(reference.particles.vy, t.particles.vy));
    const double energy =
        std::max({worst(reference.elastic, t.elastic), worst(reference.kinetic, t.kinetic),
                  worst(reference.friction, t.friction), worst(reference.damping, t.damping),
                  worst(reference.work, t.work)});
    WARN(t.backend << " vs " << reference.backend << ": max relative difference in positions "
                   << position << ", velocities " << velocity << ", energies " << energy);
    const bool device = t.backend == std::string("Cuda");
    const double tolerance = device ? 1e-10 : 0.0; // host backends: bitwise
    CHECK(position <= tolerance);
    CHECK(velocity <= tolerance);
    CHECK(energy <= tolerance);
  }
}
