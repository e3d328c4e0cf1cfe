// Contact-level tests of the linear spring-Coulomb law (docs/method.md sections 2.1, 7.2
// and 12.3-12.4), evaluated inside a kernel on every backend with prescribed kinematics.
#include "kernels/ContactLaw.hpp"
#include "kernels/Math.hpp"
#include "tests/Backends.hpp"
#include <catch2/catch.hpp>
#include <cmath>

using gavel::kernels::LinearContactParameters;
using gavel::kernels::LinearSpringCoulomb;
using gavel::kernels::PairContact;

TEMPLATE_LIST_TEST_CASE("A disk pressed on another and sheared saturates at mu F_n and dissipates "
                        "mu F_n times the slip distance",
                        "[contact]", gavel::test::Backends) {
  using Space = TestType;
  LinearContactParameters p;
  p.normal_stiffness = 1.0e9;
  p.tangential_stiffness = 1.0e9;
  p.friction = 0.5;
  const LinearSpringCoulomb law{p};
  const double r = 1.0e-3, overlap = 1.0e-6; // F_n = k_n delta = 1000 N
  const double angle = 0.3;                  // arbitrary contact orientation
  const double L = 2.0 * r - overlap;
  const double nx = gavel::kernels::cosd(angle), ny = gavel::kernels::sind(angle);
  const double u = 1.0e-8, dt = 1.0e-3; // tangential speed of b along t, dxi = 1e-11 m per step
  const int steps = 1000000;            // total tangential displacement 1e-5 m
  Kokkos::View<double[4], typename Space::memory_space> out("out");
  Kokkos::parallel_for(
      "shear", Kokkos::RangePolicy<Space>(0, 1), KOKKOS_LAMBDA(int) {
        double ft = 0.0, dissipated = 0.0, max_ft = 0.0;
        for (int s = 0; s < steps; ++s) {
          const PairContact c = law.evaluate(0.0, 0.0, L * nx, L * ny, r, r, 0.0, 0.0, -ny * u,
                                             nx * u, 0.0, 0.0, ft, dt);
          ft = c.tangential_force;
          dissipated += c.slip_dissipation;
          if (ft > max_ft) max_ft = ft;
          out(3) = c.force_x * nx + c.force_y * ny; // normal component of the force on a
        }
        out(0) = ft;
        out(1) = dissipated;
        out(2) = max_ft;
      });
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  const double normal_force = p.normal_stiffness * overlap;
  const double cap = p.friction * normal_force;
  const double total_displacement = steps * u * dt;
  const double slip = total_displacement - cap / p.tangential_stiffness; // elastic part subtracted
  CHECK(h(0) == Approx(cap).epsilon(1e-12));
  CHECK(h(2) <= cap * (1.0 + 1e-12)); // never above the cap (to the rounding of F_n)
  CHECK(h(3) == Approx(-normal_force).epsilon(1e-9)); // repulsive: a is pushed along -n
  CHECK(gavel::kernels::fabsd(h(1) - cap * slip) / (cap * slip) < 1e-9);
}

TEMPLATE_LIST_TEST_CASE("Two disks co-rotating rigidly do not slip and keep F_t", "[contact]",
                        gavel::test::Backends) {
  using Space = TestType;
  LinearContactParameters p;
  const LinearSpringCoulomb law{p};
  const double ra = 1.0e-3, rb = 0.8e-3, overlap = 4.0e-7;
  const double L = ra + rb - overlap;
  const double omega = 2.0e-3, dt = 0.4; // 0.8 mrad per step, 2000 steps: ~1.6 rad
  const double ft0 = 0.3 * p.friction * p.normal_stiffness * overlap;
  const int steps = 2000;
  Kokkos::View<double[3], typename Space::memory_space> out("out");
  Kokkos::parallel_for(
      "corotate", Kokkos::RangePolicy<Space>(0, 1), KOKKOS_LAMBDA(int) {
        double ft = ft0, drift = 0.0;
        double fn_min = 1e300, fn_max = 0.0;
        for (int s = 0; s < steps; ++s) {
          // positions at step s on a rigid rotation about the pair's midpoint; the velocities are
          // the half-step ones that moved them there (rotation by omega dt about the midpoint)
          const double th = omega * dt * s, th_prev = omega * dt * (s - 1);
          const double xa = -0.5 * L * gavel::kernels::cosd(th),
                       ya = -0.5 * L * gavel::kernels::sind(th);
          const double xb = 0.5 * L * gavel::kernels::cosd(th),
                       yb = 0.5 * L * gavel::kernels::sind(th);
          const double vax = (xa + 0.5 * L * gavel::kernels::cosd(th_prev)) / dt;
          const double vay = (ya + 0.5 * L * gavel::kernels::sind(th_prev)) / dt;
          const double vbx = (xb - 0.5 * L * gavel::kernels::cosd(th_prev)) / dt;
          const double vby = (yb - 0.5 * L * gavel::kernels::sind(th_prev)) / dt;
          // with chord (half-step) velocities, the increment is taken in the mid-step frame:
          // (v_b - v_a).t' = (2L/dt) sin(omega dt/2) and a_a' + a_b' = |d'| = L cos(omega dt/2),
          // so the spin of a discrete rigid rotation is 2 tan(omega dt/2)/dt
          const double half = 0.5 * omega * dt;
          const double spin = 2.0 * gavel::kernels::sind(half) / (gavel::kernels::cosd(half) * dt);
          const PairContact c =
              law.evaluate(xa, ya, xb, yb, ra, rb, vax, vay, vbx, vby, spin, spin, ft, dt);
          const double fn =
              -(c.force_x * gavel::kernels::cosd(th) + c.force_y * gavel::kernels::sind(th));
          fn_min = fn < fn_min ? fn : fn_min;
          fn_max = fn > fn_max ? fn : fn_max;
          drift = gavel::kernels::fabsd(c.tangential_force - ft0) > drift
                      ? gavel::kernels::fabsd(c.tangential_force - ft0)
                      : drift;
          ft = c.tangential_force;
        }
        out(0) = ft;
        out(1) = drift;
        out(2) = (fn_max - fn_min) / fn_max;
      });
  auto h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  // F_t is a scalar along the current tangent: rigid rotation leaves it unchanged to rounding.
  CHECK(h(1) / ft0 < 1e-9);
  CHECK(h(0) == Approx(ft0).epsilon(1e-9));
  CHECK(h(2) < 1e-9); // overlap, hence F_n, constant
}
