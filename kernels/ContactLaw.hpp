#pragma once
/// \file ContactLaw.hpp
/// Per-contact laws, apart from the loops that apply them (HOOMD-style evaluators).
/// docs/method.md sections 2.1-2.3 (the section numbers below are that document's); units in
/// Units.hpp.
#include "kernels/Math.hpp"

namespace gavel::kernels {

/// Parameters of the PFC linear contact model without dashpots; contact values, not per disk
/// (docs/method.md section 2.1).
struct LinearContactParameters {
  double normal_stiffness = 1.0e9;     ///< k_n, ball-ball [N/m]
  double tangential_stiffness = 1.0e9; ///< k_t, ball-ball [N/m]
  double friction = 0.5;               ///< mu, Coulomb coefficient [1]
  double wall_stiffness = 1.0e9;       ///< k_n^bw, ball-wall normal stiffness [N/m]
};

/// What one ball-ball contact contributes, in the canonical frame of the pair (a = lower global
/// ID).
struct PairContact {
  double force_x = 0.0;          ///< f_a, force on a [N]; force on b is -f_a
  double force_y = 0.0;          ///< [N]
  double torque_a = 0.0;         ///< tau_a = a_a F_t [N m]
  double torque_b = 0.0;         ///< tau_b = a_b F_t [N m] (same sign, docs/method.md section 2.1)
  double tangential_force = 0.0; ///< F_t after the update, on a along t [N]
  double elastic_energy = 0.0;   ///< (1/2)(F_n^2/k_n + F_t^2/k_t) [J]
  double slip_dissipation = 0.0; ///< dD_f = (1/2)(F_t_old + F_t) dxi_slip [J] (section 7.2)
  double overlap = 0.0;          ///< delta = r_a + r_b - L [m]
  bool touching = false;
};

/// Linear spring, incremental tangential spring with Coulomb cap (docs/method.md section 2.1):
///   n = (x_b - x_a)/L, t = (-n_y, n_x), delta = r_a + r_b - L (contact iff delta > 0),
///   a_a = r_a - delta/2, a_b = r_b - delta/2 (lever arms),
///   F_n = k_n delta,
///   xi_dot = (v_b - v_a).t' - (w_a a_a' + w_b a_b'), dxi = xi_dot dt,
///   F_t* = F_t_old + k_t dxi, F_t = clamp(F_t*, -mu F_n, mu F_n),
///   f_a = -F_n n + F_t t, f_b = -f_a, tau_a = a_a F_t, tau_b = a_b F_t.
/// The velocities are the half-step ones that moved the positions to the current step. The
/// increment is projected on the tangent t' and lever arms a' of the mid-step configuration
/// d' = d - (dt/2)(v_b - v_a), the centre of the interval the velocities span. With t' and a'
/// taken at the end of the interval instead (the literal reading, as in LAMMPS and PFC), the
/// energy booked by the contact differs from the work the forces do on the particles by
/// F_t (dxi . t)(dxi . n)/L per step, so the energy balance drifts at first order in dt; with
/// the mid-step frame the balance closes at second order (tests/unit/EnergyBalanceTest).
/// The force still acts along the current t with the current lever arms.
struct LinearSpringCoulomb {
  LinearContactParameters p;

  /// F_n = k_n delta [N] of a pair whose centres are sqrt(distance2) [m] apart, with radius sum
  /// radius_sum [m]; 0 when the disks do not touch (distance2 >= radius_sum^2). The same
  /// operations, and so the same bits, as F_n in evaluate.
  KOKKOS_INLINE_FUNCTION double normalForce(double distance2, double radius_sum) const {
    return distance2 < radius_sum * radius_sum
               ? p.normal_stiffness * (radius_sum - sqrtd(distance2))
               : 0.0;
  }

  /// Branch-free (a pair that does not touch is evaluated too and its results are selected
  /// away), so that a loop over pairs vectorises; a touching pair gets the same IEEE operations,
  /// and so the same bits, as with an early return.
  KOKKOS_INLINE_FUNCTION
  PairContact evaluate(double xa, double ya, double xb, double yb, double ra, double rb, double vax,
                       double vay, double vbx, double vby, double wa, double wb,
                       double tangential_force_old, double dt) const {
    const double dx = xb - xa;
    const double dy = yb - ya;
    const double radius_sum = ra + rb;
    const double distance2 = dx * dx + dy * dy;
    const bool touching = distance2 < radius_sum * radius_sum; // gap >= 0: inactive, history reset
    // reciprocals of loop-invariant parameters (hoisted out of the caller's loop by the compiler)
    const double inverse_kn = 1.0 / p.normal_stiffness;
    const double inverse_kt = 1.0 / p.tangential_stiffness;
    const double distance = sqrtd(distance2);
    const double inverse_distance = 1.0 / distance;
    const double nx = dx * inverse_distance, ny = dy * inverse_distance;
    const double tx = -ny, ty = nx;
    const double overlap = radius_sum - distance;
    const double lever_a = ra - 0.5 * overlap;
    const double lever_b = rb - 0.5 * overlap;
    const double normal_force = p.normal_stiffness * overlap;
    // tangential spring in the mid-step frame, then Coulomb cap
    const double dvx = vbx - vax, dvy = vby - vay;
    const double mx = dx - 0.5 * dt * dvx, my = dy - 0.5 * dt * dvy;
    const double mid_distance = sqrtd(mx * mx + my * my);
    const double inverse_mid_distance = 1.0 / mid_distance;
    const double mid_tx = -my * inverse_mid_distance, mid_ty = mx * inverse_mid_distance;
    const double mid_overlap = radius_sum - mid_distance;
    const double slip_rate = dvx * mid_tx + dvy * mid_ty -
                             (wa * (ra - 0.5 * mid_overlap) + wb * (rb - 0.5 * mid_overlap));
    const double dxi = slip_rate * dt;
    const double trial = tangential_force_old + p.tangential_stiffness * dxi;
    const double cap = p.friction * normal_force;
    const double tangential_force = trial > cap ? cap : (trial < -cap ? -cap : trial);
    // slip increment: total tangential displacement minus its elastic part
    const double dxi_elastic = (tangential_force - tangential_force_old) * inverse_kt;
    PairContact c;
    c.touching = touching;
    c.overlap = touching ? overlap : 0.0;
    c.tangential_force = touching ? tangential_force : 0.0;
    c.force_x = touching ? -normal_force * nx + tangential_force * tx : 0.0;
    c.force_y = touching ? -normal_force * ny + tangential_force * ty : 0.0;
    c.torque_a = touching ? lever_a * tangential_force : 0.0;
    c.torque_b = touching ? lever_b * tangential_force : 0.0;
    c.elastic_energy = touching ? 0.5 * (normal_force * normal_force * inverse_kn +
                                         tangential_force * tangential_force * inverse_kt)
                                : 0.0;
    c.slip_dissipation =
        touching ? 0.5 * (tangential_force_old + tangential_force) * (dxi - dxi_elastic) : 0.0;
    return c;
  }
};

/// Frictionless rigid wall (docs/method.md section 2.2): a line with inward unit normal n_w through
/// p_w; dist = (x - p_w).n_w, delta = r - dist; F_n = k_n^bw delta on the ball along n_w, no
/// torque. Returns the normal force magnitude F_n >= 0 [N] (0 without contact).
KOKKOS_INLINE_FUNCTION double wallNormalForce(double distance_to_wall, double radius,
                                              double wall_stiffness) {
  const double overlap = radius - distance_to_wall;
  return overlap > 0.0 ? wall_stiffness * overlap : 0.0;
}

} // namespace gavel::kernels
