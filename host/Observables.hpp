#pragma once
/// \file Observables.hpp
/// The observables of a state on the host: kernels/Observables.hpp reduces the per-contact and
/// per-particle sums on the device (ObservableTally); finishObservables turns them into the
/// stresses, fabric, coordination numbers and ratios of docs/method.md section 9.
#include "kernels/Control.hpp"
#include "kernels/Observables.hpp"
#include <cmath>

namespace gavel::host {

/// Observables of docs/method.md section 9 and the internal stress tensor (section 6.1).
struct Observables {
  double stress_xx = 0, stress_xy = 0, stress_yx = 0, stress_yy = 0; ///< internal stress [N/m]
  double fabric_xx = 0, fabric_xy = 0, fabric_yy = 0;                ///< Satake fabric, trace 1 [1]
  double anisotropy = 0;                                             ///< a = 2 (Phi_1 - Phi_2) [1]
  double anisotropy_signed = 0;       ///< a_s = 2 (Phi_yy - Phi_xx) [1]
  double anisotropy_direction = 0;    ///< theta_a, principal direction of Phi [rad]
  double coordination = 0;            ///< Z = 2 C / N [1]
  double coordination_mechanical = 0; ///< Z_m = (2C - N_1)/(N - N_0 - N_1) [1]
  double mean_overlap = 0;            ///< <delta> over ball-ball contacts [m]
  double rigidity_ratio = 0;          ///< <delta>/<d> [1]
  double porosity = 0;                ///< 1 - sum pi r^2 / (l_x l_y) [1]
  double solid_area = 0;              ///< sum pi r^2 [m^2]
  double unbalanced_force_ratio = 0;  ///< <|F_i|> / <|f_c|> [1]
  double tangential_energy = 0;       ///< stored tangential spring energy [J]
  long contacts = 0, wall_contacts = 0, with_zero = 0, with_one = 0, sliding = 0;
};

/// The observables of N = `particles` disks in the box of `kinematics`' walls from the device's
/// sums `t`; `mean_diameter` <d> [m] scales the rigidity ratio.
inline Observables finishObservables(const kernels::ObservableTally& t,
                                     const kernels::StepKinematics& kinematics, int particles,
                                     double mean_diameter) {
  Observables o;
  const auto& k = kinematics;
  const double lx = k.wall_position[kernels::kRight] - k.wall_position[kernels::kLeft];
  const double ly = k.wall_position[kernels::kTop] - k.wall_position[kernels::kBottom];
  const double area = lx * ly;
  const double n = particles;
  o.stress_xx = t.stress[0] / area;
  o.stress_xy = t.stress[1] / area;
  o.stress_yx = t.stress[2] / area;
  o.stress_yy = t.stress[3] / area;
  o.contacts = t.contacts;
  o.wall_contacts = t.wall_contacts;
  o.with_zero = t.with_zero;
  o.with_one = t.with_one;
  o.sliding = t.sliding;
  o.coordination = 2.0 * t.contacts / n;
  const double active = n - t.with_zero - t.with_one;
  o.coordination_mechanical = active > 0 ? (2.0 * t.contacts - t.with_one) / active : 0.0;
  o.solid_area = t.solid_area;
  o.porosity = 1.0 - t.solid_area / area;
  o.mean_overlap = t.contacts > 0 ? t.overlap_sum / t.contacts : 0.0;
  o.rigidity_ratio = o.mean_overlap / mean_diameter;
  if (t.contacts > 0) {
    o.fabric_xx = t.fabric[0] / t.contacts;
    o.fabric_xy = t.fabric[1] / t.contacts;
    o.fabric_yy = t.fabric[2] / t.contacts;
  }
  const double half_diff = 0.5 * (o.fabric_xx - o.fabric_yy);
  const double radius = std::sqrt(half_diff * half_diff + o.fabric_xy * o.fabric_xy);
  o.anisotropy = 4.0 * radius; // Phi_1 - Phi_2 = 2 radius; a = 2 (Phi_1 - Phi_2)
  o.anisotropy_signed = 2.0 * (o.fabric_yy - o.fabric_xx);
  o.anisotropy_direction = 0.5 * std::atan2(2.0 * o.fabric_xy, o.fabric_xx - o.fabric_yy);
  const long all_contacts = t.contacts + t.wall_contacts;
  o.unbalanced_force_ratio = (all_contacts > 0 && t.contact_force_sum > 0)
                                 ? (t.net_force_sum / n) / (t.contact_force_sum / all_contacts)
                                 : 0.0;
  o.tangential_energy = t.tangential_energy;
  return o;
}

} // namespace gavel::host
