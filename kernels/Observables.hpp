#pragma once
/// \file Observables.hpp
/// State observables of docs/method.md sections 9 and 6.1, reduced per block in fixed order:
/// internal stress tensor (Love-Weber, ball-ball and ball-wall contacts), Satake fabric tensor,
/// contact counts for Z and Thornton's Z_m, mean overlap, solid area, unbalanced-force ratio.
#include "kernels/BlockReduce.hpp"
#include "kernels/ContactLaw.hpp"
#include "kernels/Control.hpp"
#include "kernels/NeighborList.hpp"
#include "kernels/ParticleState.hpp"
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

struct ObservableTally {
  double stress[4] = {0, 0, 0, 0}; ///< sum over contacts of lever_a force_b: xx, xy, yx, yy [N m]
  double fabric[3] = {0, 0, 0};    ///< sum n_x n_x, n_x n_y, n_y n_y over ball-ball contacts [1]
  double overlap_sum = 0.0;        ///< sum of ball-ball overlaps [m]
  double solid_area = 0.0;         ///< sum pi r^2 [m^2]
  double net_force_sum = 0.0;      ///< sum_i |F_i| over particles [N]
  double contact_force_sum = 0.0;  ///< sum |f_c| over ball-ball and ball-wall contacts [N]
  double tangential_energy = 0.0;  ///< sum F_t^2/(2 k_t) (i < j) [J]
  long contacts = 0;               ///< ball-ball contacts with F_n > 0
  long wall_contacts = 0;
  long with_zero = 0; ///< N_0: particles without ball-ball contacts
  long with_one = 0;  ///< N_1: particles with one ball-ball contact
  long sliding = 0;   ///< contacts at the Coulomb limit

  KOKKOS_INLINE_FUNCTION void operator+=(const ObservableTally& o) {
    for (int k = 0; k < 4; ++k) stress[k] += o.stress[k];
    for (int k = 0; k < 3; ++k) fabric[k] += o.fabric[k];
    overlap_sum += o.overlap_sum;
    solid_area += o.solid_area;
    net_force_sum += o.net_force_sum;
    contact_force_sum += o.contact_force_sum;
    tangential_energy += o.tangential_energy;
    contacts += o.contacts;
    wall_contacts += o.wall_contacts;
    with_zero += o.with_zero;
    with_one += o.with_one;
    sliding += o.sliding;
  }
#if KOKKOS_VERSION < 40000
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile ObservableTally& o) volatile {
    for (int k = 0; k < 4; ++k) stress[k] = stress[k] + o.stress[k];
    for (int k = 0; k < 3; ++k) fabric[k] = fabric[k] + o.fabric[k];
    overlap_sum = overlap_sum + o.overlap_sum;
    solid_area = solid_area + o.solid_area;
    net_force_sum = net_force_sum + o.net_force_sum;
    contact_force_sum = contact_force_sum + o.contact_force_sum;
    tangential_energy = tangential_energy + o.tangential_energy;
    contacts = contacts + o.contacts;
    wall_contacts = wall_contacts + o.wall_contacts;
    with_zero = with_zero + o.with_zero;
    with_one = with_one + o.with_one;
    sliding = sliding + o.sliding;
  }
#endif
};

/// Per-particle observables on the current state (positions x, stored F_t and force array);
/// reduced with blockReduce.
template <class MemorySpace>
struct ObservableEvaluator {
  typename ParticleState<MemorySpace>::Vector position, force;
  typename ParticleState<MemorySpace>::Scalar radius;
  Kokkos::View<int*, MemorySpace> id, count;
  Kokkos::View<int**, MemorySpace> partner, partner_id;
  Kokkos::View<double**, MemorySpace> tangential_force;
  LinearContactParameters contact;
  double wall_position[kWallCount] = {0, 0, 0, 0}; ///< x_l, x_r, y_b, y_t [m]

  KOKKOS_INLINE_FUNCTION void accumulate(int i, ObservableTally& t) const {
    const double xi = position(i, 0), yi = position(i, 1), ri = radius(i);
    const int idi = id(i);
    int touching = 0;
    for (int s = 0; s < count(i); ++s) {
      const int j = partner(i, s);
      const double dx = position(j, 0) - xi, dy = position(j, 1) - yi;
      const double rsum = ri + radius(j);
      const double d2 = dx * dx + dy * dy;
      if (!(d2 < rsum * rsum)) continue;
      ++touching;
      const double L = sqrtd(d2);
      const double nx = dx / L, ny = dy / L; // from i to j
      const double overlap = rsum - L;
      const double fn = contact.normal_stiffness * overlap;
      // stored F_t acts on the lower-ID particle along t_c = z x n_c, n_c from lower to higher;
      // n_c = n_i when i is lower, -n_i otherwise, and the force on i is then the reaction.
      const double ft = tangential_force(i, s);
      double fix, fiy;
      if (idi < partner_id(i, s)) {
        fix = -fn * nx + ft * (-ny);
        fiy = -fn * ny + ft * nx;
      } else { // canonical n = -n_i, t_c = (n_i,y, -n_i,x); force on i = -(force on lower)
        const double ncx = -nx, ncy = -ny;
        const double flx = -fn * ncx + ft * (-ncy);
        const double fly = -fn * ncy + ft * ncx;
        fix = -flx;
        fiy = -fly;
      }
      const double lever = ri - 0.5 * overlap;
      // sigma_ab = -(1/V) sum (x_c - x_i)_a f_b, lever arm along n_i
      t.stress[0] -= lever * nx * fix;
      t.stress[1] -= lever * nx * fiy;
      t.stress[2] -= lever * ny * fix;
      t.stress[3] -= lever * ny * fiy;
      if (idi < partner_id(i, s)) {
        t.contacts += 1;
        t.overlap_sum += overlap;
        t.fabric[0] += nx * nx;
        t.fabric[1] += nx * ny;
        t.fabric[2] += ny * ny;
        t.contact_force_sum += sqrtd(fn * fn + ft * ft);
        t.tangential_energy += 0.5 * ft * ft / contact.tangential_stiffness;
        if (fabsd(ft) >= contact.friction * fn) t.sliding += 1;
      }
    }
    const double distance[kWallCount] = {xi - wall_position[kLeft], wall_position[kRight] - xi,
                                         yi - wall_position[kBottom], wall_position[kTop] - yi};
    const double normal_x[kWallCount] = {1.0, -1.0, 0.0, 0.0};
    const double normal_y[kWallCount] = {0.0, 0.0, 1.0, -1.0};
    for (int k = 0; k < kWallCount; ++k) {
      const double fn = wallNormalForce(distance[k], ri, contact.wall_stiffness);
      if (fn <= 0.0) continue;
      t.wall_contacts += 1;
      t.contact_force_sum += fn;
      // contact point at x_i - distance n_w; force on i = fn n_w
      const double lx = -distance[k] * normal_x[k], ly = -distance[k] * normal_y[k];
      t.stress[0] -= lx * fn * normal_x[k];
      t.stress[1] -= lx * fn * normal_y[k];
      t.stress[2] -= ly * fn * normal_x[k];
      t.stress[3] -= ly * fn * normal_y[k];
    }
    if (touching == 0) t.with_zero += 1;
    if (touching == 1) t.with_one += 1;
    t.solid_area += 3.14159265358979323846 * ri * ri;
    t.net_force_sum += sqrtd(force(i, 0) * force(i, 0) + force(i, 1) * force(i, 1));
  }
};

} // namespace gavel::kernels

namespace Kokkos {
template <>
struct reduction_identity<gavel::kernels::ObservableTally> {
  KOKKOS_FORCEINLINE_FUNCTION static gavel::kernels::ObservableTally sum() {
    return gavel::kernels::ObservableTally();
  }
};
} // namespace Kokkos

namespace gavel::kernels {

/// The sums of `evaluator` over the particles [0, n), in fixed block order (blockReduce).
template <class ExecSpace, class MemorySpace>
ObservableTally reduceObservables(const ExecSpace& space,
                                  const ObservableEvaluator<MemorySpace>& evaluator, int n) {
  const ObservableEvaluator<MemorySpace> f = evaluator;
  return blockReduce<ObservableTally>(
      space, n, KOKKOS_LAMBDA(int i, ObservableTally& acc) { f.accumulate(i, acc); },
      "gavel::System::observe");
}

} // namespace gavel::kernels
