#pragma once
/// \file Timestep.hpp
/// Critical-timestep bound of docs/method.md section 4.1, static form with the 2D maximum
/// coordination Z = 6:
///   dt = safety * min_i min( sqrt(m_i / K_t), sqrt(I_i / K_r) ),
///   K_t = Z max(k_n, k_t), K_r = Z k_t a^2 with a ~ r (lever arm), I = m r^2 / 2,
/// so that for disks dt = safety * sqrt(m_min / (Z max(k_n, k_t) * max(1, 2 k_t/max(k_n,k_t)))).
#include <algorithm>
#include <cmath>

namespace gavel::host {

/// \param smallest_mass m_min [kg]; \param normal_stiffness k_n [N/m];
/// \param tangential_stiffness k_t [N/m]; returns dt [s].
inline double criticalTimestep(double smallest_mass, double normal_stiffness,
                               double tangential_stiffness, double coordination = 6.0,
                               double safety = 0.8) {
  const double k_translation = coordination * std::max(normal_stiffness, tangential_stiffness);
  const double k_rotation_per_inertia =
      coordination * tangential_stiffness * 2.0; // K_r / (I/m) with a = r
  const double translation = std::sqrt(smallest_mass / k_translation);
  const double rotation = std::sqrt(smallest_mass / k_rotation_per_inertia);
  return safety * std::min(translation, rotation);
}

} // namespace gavel::host
