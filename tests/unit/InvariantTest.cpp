// Kernel invariants (kernels/StepKernel.hpp, System::throwKernelError): an overlap
// beyond a radius, a non-finite state and a disk beyond a wall are caught in the step and reported
// with the global ID of the particle, and the run stops with an error instead of going on with the
// bad state.
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

namespace {

constexpr double kRadius = 1.0e-3;   ///< [m]
constexpr double kDensity = 2650.0;  ///< [kg/m^2]
constexpr double kStiffness = 1.0e6; ///< k_n = k_t = k_n^bw [N/m]

gavel::host::SystemParameters parameters() {
  gavel::host::SystemParameters params;
  params.contact.normal_stiffness = params.contact.tangential_stiffness = kStiffness;
  params.contact.wall_stiffness = kStiffness;
  params.skin = 0.2 * kRadius;
  params.batch_steps = 8;
  return params;
}

/// A chain of `n` disks along x, each pressed on the next by 1e-3 r, in the box [-1, 1]^2 m;
/// the disks `bad` and `bad + 1` overlap by 1.5 r (more than either radius) when bad >= 0.
gavel::host::HostParticles chain(int n, int bad) {
  gavel::host::HostParticles p;
  double x = -0.5 * n * 2.0 * kRadius;
  for (int i = 0; i < n; ++i) {
    gavel::test::addDisk(p, x, 0.0, kRadius, kDensity);
    x += (i == bad ? 0.5 : 1.999) * kRadius;
  }
  return p;
}

template <class Space>
std::string firstError(const gavel::host::HostParticles& p, double walls_half_width = 1.0) {
  gavel::host::System<Space> system(Space(), parameters(), p);
  system.setWalls(-walls_half_width, walls_half_width, -1.0, 1.0);
  system.setTimestep(1.0e-6);
  try {
    system.advance(16);
  } catch (const gavel::Error& e) {
    return e.what();
  }
  return "no error";
}

} // namespace

TEMPLATE_LIST_TEST_CASE("Kernel invariants: an overlap beyond a radius is reported with the ID",
                        "[invariant]", gavel::test::Backends) {
  using Catch::Contains;
  // a healthy chain steps without error: the check does not fire on ordinary contacts
  CHECK(firstError<TestType>(chain(40, -1)) == "no error");
  // pairs in a full chunk of the pair pass (40 disks: 39 pairs), and in a short one (3 disks)
  for (int n : {40, 3}) {
    const int bad = n == 40 ? 25 : 1;
    const std::string what = firstError<TestType>(chain(n, bad));
    INFO(n << " disks: " << what);
    CHECK_THAT(what, Contains("kernel invariant failed"));
    CHECK_THAT(what, Contains("particle " + std::to_string(bad) +
                              " overlaps a neighbour by more than its radius"));
  }
}

TEMPLATE_LIST_TEST_CASE("Kernel invariants: a non-finite velocity is reported with the ID",
                        "[invariant]", gavel::test::Backends) {
  using Catch::Contains;
  auto p = chain(20, -1);
  // a free disk far from the chain, so that no partner shares its NaN
  gavel::test::addDisk(p, 0.0, 0.5, kRadius, kDensity, std::numeric_limits<double>::quiet_NaN(),
                       0.0);
  const std::string what = firstError<TestType>(p);
  INFO(what);
  CHECK_THAT(what, Contains("particle 20 has a non-finite force or position"));
}

TEMPLATE_LIST_TEST_CASE("Kernel invariants: a disk whose centre is beyond a wall is reported",
                        "[invariant]", gavel::test::Backends) {
  using Catch::Contains;
  auto p = chain(20, -1);
  gavel::test::addDisk(p, 0.5 + 0.5 * kRadius, 0.5, kRadius, kDensity); // right wall at 0.5 m
  const std::string what = firstError<TestType>(p, 0.5);
  INFO(what);
  CHECK_THAT(what, Contains("particle 20 has its centre beyond a wall"));
}
