// Cundall local damping on a single oscillator (docs/method.md section 3.3): the energy at
// successive turning points falls by (1 - alpha)/(1 + alpha) per half cycle.
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <catch2/catch.hpp>
#include <cmath>

TEMPLATE_LIST_TEST_CASE("Local damping: energy ratio (1 - alpha)/(1 + alpha) per half cycle",
                        "[damping]", gavel::test::Backends) {
  using namespace gavel;
  using Space = TestType;
  const double pi = 3.14159265358979323846;
  const double k = 1.0e4, r = 0.01, rho = 1.0 / (pi * r * r); // m = 1 kg
  const double alpha = 0.05;
  // a disk held between two walls, both pre-compressed by delta0: a linear spring of 2k as long
  // as the amplitude stays below delta0
  const double delta0 = 1.0e-3, amplitude = 5.0e-4;
  const double k_eff = 2.0 * k;
  const double dt = 1.0e-3 * std::sqrt(1.0 / k_eff);
  host::SystemParameters params;
  params.contact.normal_stiffness = params.contact.tangential_stiffness = k;
  params.contact.wall_stiffness = k;
  params.damping.translational = params.damping.rotational = alpha;
  params.skin = 0.1 * r;
  params.batch_steps = 4096;
  host::HostParticles p;
  test::addDisk(p, amplitude, 0.0, r, rho);
  host::System<Space> system(Space(), params, p);
  system.setWalls(-(r - delta0), r - delta0, -1.0, 1.0);
  system.setTimestep(dt);
  // positions every step through the records: x from the wall force balance is indirect, so
  // sample the particle position per step directly from the elastic energy of the two walls:
  // U = k/2 [(delta0 + x)^2 + (delta0 - x)^2] = k (delta0^2 + x^2) -> x^2 = U/k - delta0^2
  std::vector<double> energy; // turning-point energies k_eff x^2 / 2 = k x^2
  std::vector<double> u;
  system.advance(static_cast<std::int64_t>(6.0 * pi / (std::sqrt(k_eff) * dt)),
                 [&](const kernels::StepRecord* rows, std::size_t count) {
                   for (std::size_t i = 0; i < count; ++i)
                     u.push_back(rows[i].energy.elastic_energy);
                 });
  // turning points: local maxima of U (|x| maximal), refined by a parabola through 3 samples
  for (std::size_t n = 1; n + 1 < u.size(); ++n) {
    if (u[n] > u[n - 1] && u[n] >= u[n + 1]) {
      const double a = u[n - 1], b = u[n], c = u[n + 1];
      const double denominator = a - 2 * b + c;
      const double peak = denominator != 0.0 ? b - 0.125 * (a - c) * (a - c) / denominator : b;
      energy.push_back(peak - k * delta0 * delta0);
    }
  }
  REQUIRE(energy.size() >= 5);
  const double expected = (1.0 - alpha) / (1.0 + alpha);
  for (std::size_t h = 0; h + 1 < energy.size(); ++h) {
    const double ratio = energy[h + 1] / energy[h];
    INFO("half cycle " << h << ": ratio " << ratio << ", expected " << expected);
    CHECK(std::fabs(ratio - expected) < 1e-4);
  }
}
