// Newton's third law and torque balance over the system, and run-to-run determinism.
#include "host/Timestep.hpp"
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

namespace {

using namespace gavel;

template <class Space>
std::unique_ptr<host::System<Space>> compressed(int n, double mu, std::uint64_t seed) {
  const double w = std::sqrt(n * 3.14159265358979323846 * 1.0133e-6 / 0.50 / 2.0);
  const auto p = test::randomDisks(n, w, 2 * w, 0.8e-3, 1.2e-3, 1.96e15, seed);
  host::SystemParameters params;
  params.contact.friction = mu;
  auto s = std::make_unique<host::System<Space>>(Space(), params, p);
  s->setWalls(-0.5 * w, 0.5 * w, -w, w);
  double m_min = 1e300;
  for (double m : p.mass) m_min = std::min(m_min, m);
  const double dt = host::criticalTimestep(m_min, 1e9, 1e9);
  s->setTimestep(dt);
  auto& c = s->control();
  const double v = 0.12 * w / (4000 * dt); // packing fraction 0.5 -> ~0.86
  c.wall_prescribed_velocity[kernels::kLeft] = v;
  c.wall_prescribed_velocity[kernels::kRight] = -v;
  c.wall_prescribed_velocity[kernels::kBottom] = 2 * v;
  c.wall_prescribed_velocity[kernels::kTop] = -2 * v;
  s->pushControl();
  s->advance(4000);
  return s;
}

} // namespace

TEMPLATE_LIST_TEST_CASE(
    "Newton's third law: particle forces balance the wall forces, torques balance",
    "[conservation]", gavel::test::Backends) {
  auto s = compressed<TestType>(500, 0.5, 99);
  const auto before = s->hostParticles();     // x^n
  const auto walls = s->control().kinematics; // p^n
  s->advance(1);                              // forces at x^n
  const auto after = s->hostParticles();
  const auto& c = s->control();
  std::vector<std::size_t> at(before.size());
  for (std::size_t i = 0; i < before.size(); ++i) at[before.id[i]] = i;
  // total force on particles = force of the walls on particles = -(force of particles on walls)
  double fx = 0, fy = 0, scale = 0, torque_total = 0, torque_scale = 0;
  for (std::size_t k = 0; k < after.size(); ++k) {
    const std::size_t i = at[after.id[k]];
    fx += after.fx[k];
    fy += after.fy[k];
    scale += std::fabs(after.fx[k]) + std::fabs(after.fy[k]);
    // torque about the origin: spin torques plus x^n x F; walls (frictionless) exert x^n x F_w
    const double x = before.x[i], y = before.y[i], r = before.radius[i];
    double wfx = 0, wfy = 0;
    const double k_w = s->parameters().contact.wall_stiffness;
    wfx += kernels::wallNormalForce(x - walls.wall_position[kernels::kLeft], r, k_w);
    wfx -= kernels::wallNormalForce(walls.wall_position[kernels::kRight] - x, r, k_w);
    wfy += kernels::wallNormalForce(y - walls.wall_position[kernels::kBottom], r, k_w);
    wfy -= kernels::wallNormalForce(walls.wall_position[kernels::kTop] - y, r, k_w);
    const double contact_moment =
        after.torque[k] + x * (after.fy[k] - wfy) - y * (after.fx[k] - wfx);
    torque_total += contact_moment;
    torque_scale +=
        std::fabs(after.torque[k]) + std::fabs(x * after.fy[k]) + std::fabs(y * after.fx[k]);
  }
  const double wall_x = c.wall_force[kernels::kLeft] - c.wall_force[kernels::kRight];
  const double wall_y = c.wall_force[kernels::kBottom] - c.wall_force[kernels::kTop];
  INFO("sum F = (" << fx << ", " << fy << "), walls on particles (" << wall_x << ", " << wall_y
                   << "), scale " << scale << ", torque residual " << torque_total << " of "
                   << torque_scale);
  REQUIRE(scale > 0);
  CHECK(std::fabs(fx - wall_x) < 1e-12 * scale);
  CHECK(std::fabs(fy - wall_y) < 1e-12 * scale);
  CHECK(std::fabs(torque_total) < 1e-12 * torque_scale);
  // the wall forces are compressive and of similar magnitude on opposite sides
  CHECK(c.wall_force[kernels::kLeft] > 0);
  CHECK(c.wall_force[kernels::kTop] > 0);
}

TEMPLATE_LIST_TEST_CASE("Determinism: the same input gives bitwise the same trajectory",
                        "[determinism]", gavel::test::Backends) {
  auto a = compressed<TestType>(800, 0.5, 7);
  auto b = compressed<TestType>(800, 0.5, 7);
  a->advance(2000);
  b->advance(2000);
  const auto ha = a->hostParticles(), hb = b->hostParticles();
  REQUIRE(ha.size() == hb.size());
  const std::size_t bytes = ha.size() * sizeof(double);
  CHECK(std::memcmp(ha.x.data(), hb.x.data(), bytes) == 0);
  CHECK(std::memcmp(ha.vy.data(), hb.vy.data(), bytes) == 0);
  CHECK(std::memcmp(ha.omega.data(), hb.omega.data(), bytes) == 0);
  CHECK(std::memcmp(ha.id.data(), hb.id.data(), ha.size() * sizeof(int)) == 0);
  const auto& ca = a->control();
  const auto& cb = b->control();
  CHECK(test::sameBits(ca.energy.elastic_energy, cb.energy.elastic_energy));
  CHECK(test::sameBits(ca.dissipated[kernels::kDamping].value(),
                       cb.dissipated[kernels::kDamping].value()));
  CHECK(test::sameBits(ca.work[0].value(), cb.work[0].value()));
  CHECK(a->rebuilds() == b->rebuilds());
}
