// The observables (kernels/Observables.hpp and System::observe's finish) on a hand-built contact
// network whose coordination, fabric and stress follow from its geometry by hand: two rows of
// three disks (horizontal overlap d1, vertical d2), a smaller disk on the last one at 60 degrees
// (overlap d3), and a rattler pressed into the right wall (overlap dw). No tangential history
// (the lists are fresh), so every contact force is normal: f = k delta.
#include "tests/Backends.hpp"
#include "tests/unit/Fixtures.hpp"
#include <catch2/catch.hpp>
#include <cmath>

TEMPLATE_LIST_TEST_CASE("Observables: Z, Z_m, fabric and stress of a hand-built network",
                        "[observables]", gavel::test::Backends) {
  using namespace gavel;
  using Space = TestType;
  const double pi = 3.14159265358979323846;
  const double r = 1.0e-3, r_small = 0.8e-3;                                // [m]
  const double d1 = 2.0e-6, d2 = 4.0e-6, d3 = 3.0e-6, dw = 5.0e-6;          // overlaps [m]
  const double k = 1.0e9, k_wall = 2.0e9;                                   // [N/m]
  const double rho = 1000.0;                                                // [kg/m^3]
  const double l1 = 2.0 * r - d1, l2 = 2.0 * r - d2, l3 = r + r_small - d3; // branch lengths [m]
  const double c60 = 0.5, s60 = std::sqrt(3.0) / 2.0;
  const double walls[4] = {-5.0e-3, 12.0e-3, -5.0e-3, 10.0e-3}; // x_l, x_r, y_b, y_t [m]
  host::HostParticles p;
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i < 3; ++i) test::addDisk(p, i * l1, row * l2, r, rho);
  test::addDisk(p, 2.0 * l1 + l3 * c60, l2 + l3 * s60, r_small, rho); // on the top right disk
  test::addDisk(p, walls[1] - (r - dw), 0.0, r, rho);                 // the rattler at the wall
  host::SystemParameters params;
  params.contact.normal_stiffness = params.contact.tangential_stiffness = k;
  params.contact.wall_stiffness = k_wall;
  params.skin = 0.2e-3;
  host::System<Space> system(Space(), params, p);
  system.setWalls(walls[0], walls[1], walls[2], walls[3]);
  const host::Observables o = system.observe();

  // counts: 4 horizontal + 3 vertical + 1 diagonal contacts among 8 disks; the small disk has
  // one contact, the rattler none (its wall contact is not a ball-ball contact)
  const double n = 8, contacts = 8, n1 = 1, n0 = 1;
  CHECK(o.contacts == 8);
  CHECK(o.wall_contacts == 1);
  CHECK(o.with_one == 1);
  CHECK(o.with_zero == 1);
  CHECK(o.sliding == 0);
  CHECK(o.coordination == Approx(2.0 * contacts / n).epsilon(1e-15)); // 2
  CHECK(o.coordination_mechanical ==
        Approx((2.0 * contacts - n1) / (n - n0 - n1)).epsilon(1e-15)); // 15/6

  // fabric: (1/C) sum n n over the ball-ball contacts
  const double phi_xx = (4.0 + c60 * c60) / contacts, phi_yy = (3.0 + s60 * s60) / contacts,
               phi_xy = c60 * s60 / contacts;
  CHECK(o.fabric_xx == Approx(phi_xx).epsilon(1e-12));
  CHECK(o.fabric_yy == Approx(phi_yy).epsilon(1e-12));
  CHECK(o.fabric_xy == Approx(phi_xy).margin(1e-12));
  CHECK(o.fabric_xx + o.fabric_yy == Approx(1.0).epsilon(1e-15));
  // a = 2 (Phi_1 - Phi_2), the eigenvalues' difference sqrt((xx - yy)^2 + 4 xy^2)
  CHECK(o.anisotropy ==
        Approx(2.0 * std::sqrt((phi_xx - phi_yy) * (phi_xx - phi_yy) + 4.0 * phi_xy * phi_xy))
            .epsilon(1e-11));
  CHECK(o.anisotropy_signed == Approx(2.0 * (phi_yy - phi_xx)).epsilon(1e-11));

  // stress (Love-Weber, compression positive): (1/A) sum over contacts of f l n n, with f = k
  // delta and l the branch length; the wall contact's branch is the centre-to-contact r - dw
  const double area = (walls[1] - walls[0]) * (walls[3] - walls[2]);
  const double f1 = k * d1, f2 = k * d2, f3 = k * d3, fw = k_wall * dw;
  const double sxx = (4.0 * f1 * l1 + f3 * l3 * c60 * c60 + fw * (r - dw)) / area;
  const double syy = (3.0 * f2 * l2 + f3 * l3 * s60 * s60) / area;
  const double sxy = f3 * l3 * c60 * s60 / area;
  CHECK(o.stress_xx == Approx(sxx).epsilon(1e-9));
  CHECK(o.stress_yy == Approx(syy).epsilon(1e-9));
  CHECK(o.stress_xy == Approx(sxy).epsilon(1e-9));
  CHECK(o.stress_yx == Approx(sxy).epsilon(1e-9));

  // overlap, rigidity ratio <delta>/<d>, porosity
  const double mean_overlap = (4.0 * d1 + 3.0 * d2 + d3) / contacts;
  const double mean_diameter = 2.0 * (7.0 * r + r_small) / n;
  CHECK(o.mean_overlap == Approx(mean_overlap).epsilon(1e-9));
  CHECK(o.rigidity_ratio == Approx(mean_overlap / mean_diameter).epsilon(1e-9));
  CHECK(o.porosity == Approx(1.0 - pi * (7.0 * r * r + r_small * r_small) / area).epsilon(1e-14));
  CHECK(o.tangential_energy == 0.0);
}
