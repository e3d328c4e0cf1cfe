// Two disks head on without damping (docs/method.md section 12.1): contact time pi sqrt(m_eff/k_n)
// and restitution 1, both converging at second order in dt.
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <catch2/catch.hpp>
#include <cmath>

namespace {

struct CollisionResult {
  double contact_time; ///< [s]
  double restitution;  ///< [1]
};

template <class Space>
CollisionResult collide(int steps_per_contact) {
  using namespace gavel;
  const double pi = 3.14159265358979323846;
  const double k = 1.0e4, r = 0.01, rho = 1.0 / (pi * r * r); // m = 1 kg
  const double m_eff = 0.5;
  const double v = 0.01; // each disk, towards the other
  const double t_contact = pi * std::sqrt(m_eff / k);
  const double dt = t_contact / steps_per_contact;
  host::SystemParameters params;
  params.contact.normal_stiffness = params.contact.tangential_stiffness = k;
  params.contact.wall_stiffness = k;
  params.damping.translational = params.damping.rotational = 0.0;
  params.skin = 0.5 * r;
  params.batch_steps = 16;
  host::HostParticles p;
  const double gap = 7.3 * v * dt; // not a whole number of steps
  test::addDisk(p, -(r + gap), 0.0, r, rho, v, 0.0);
  test::addDisk(p, r + gap, 0.0, r, rho, -v, 0.0);
  host::System<Space> system(Space(), params, p);
  system.setWalls(-1.0, 1.0, -1.0, 1.0);
  system.setTimestep(dt);
  // distance between the centres at every step
  std::vector<double> d;
  auto distance = [&]() {
    auto h = system.hostParticles();
    return std::fabs(h.x[1] - h.x[0]);
  };
  d.push_back(distance());
  for (int s = 0; s < 4 * steps_per_contact; ++s) {
    system.advance(1);
    d.push_back(distance());
  }
  // free flight outside contact: exact straight lines; extrapolate the crossings of d = 2r
  int first_in = -1, first_out = -1;
  for (std::size_t n = 0; n + 1 < d.size(); ++n) {
    if (first_in < 0 && d[n + 1] < 2 * r) first_in = static_cast<int>(n); // d[n] >= 2r
    if (first_in >= 0 && first_out < 0 && n > static_cast<std::size_t>(first_in) && d[n] < 2 * r &&
        d[n + 1] >= 2 * r)
      first_out = static_cast<int>(n + 1);
  }
  REQUIRE(first_in >= 0);
  REQUIRE(first_out > first_in);
  const double closing = (d[first_in] - d[first_in + 1]) / dt;      // before any force acted
  const double separating = (d[first_out + 1] - d[first_out]) / dt; // after the last force
  const double t_in = first_in * dt + (d[first_in] - 2 * r) / closing;
  const double t_out = first_out * dt - (d[first_out] - 2 * r) / separating;
  return {t_out - t_in, separating / closing};
}

} // namespace

TEMPLATE_LIST_TEST_CASE("Two disks head on: contact time and restitution converge at second order",
                        "[collision]", gavel::test::Backends) {
  const double pi = 3.14159265358979323846;
  const double t_exact = pi * std::sqrt(0.5 / 1.0e4);
  double time_error[3], restitution_error[3];
  const int resolution[3] = {50, 100, 200};
  for (int k = 0; k < 3; ++k) {
    const auto c = collide<TestType>(resolution[k]);
    time_error[k] = std::fabs(c.contact_time - t_exact) / t_exact;
    restitution_error[k] = std::fabs(c.restitution - 1.0);
    INFO("steps per contact " << resolution[k] << ": contact time error " << time_error[k]
                              << ", restitution error " << restitution_error[k]);
    CHECK(time_error[k] < 1e-3);
    CHECK(restitution_error[k] < 1e-3);
  }
  // halving dt divides the errors by ~4 (second order)
  for (int k = 0; k < 2; ++k) {
    INFO("ratio of contact-time errors " << time_error[k] / time_error[k + 1]);
    CHECK(time_error[k] / time_error[k + 1] == Approx(4.0).margin(0.6));
    if (restitution_error[k + 1] > 1e-14) {
      INFO("ratio of restitution errors " << restitution_error[k] / restitution_error[k + 1]);
      CHECK(restitution_error[k] / restitution_error[k + 1] > 3.0);
    }
  }
}
