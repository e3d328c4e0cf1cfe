#pragma once
/// \file LoadingReference.hpp
/// The reference scales of the biaxial loading (docs/method.md sections 4.3 and 8.1), written
/// once for the controller on the device, the preparation and the configuration on the host.
/// Plain C++ (no Kokkos), so that the configuration library, which does not link Kokkos, shares
/// it; on CUDA the functions are compiled for host and device.
#include <cmath>

#if defined(__CUDACC__)
#define GAVEL_HOST_DEVICE __host__ __device__
#else
#define GAVEL_HOST_DEVICE
#endif

namespace gavel::kernels {

/// K_D = N <m> v^2 / 6 [J]: the kinetic energy of N disks of mean mass <m> [kg] in the affine
/// velocity field of a box whose platens approach at v = h strain_rate [m/s] (the gate's
/// reference, docs/method.md section 8.1). Multiplied left to right, as written.
GAVEL_HOST_DEVICE inline double referenceKineticEnergy(double particles, double mean_mass,
                                                       double platen_speed) {
  return particles * mean_mass * platen_speed * platen_speed / 6.0;
}

/// S = strain_rate sqrt(<m> / k_n) [1]: the loading's only dimensionless rate (docs/method.md
/// section 4.3); strain_rate [1/s], mean_mass_over_stiffness <m>/k_n [s^2]. Host only.
inline double scaledStrainRate(double strain_rate, double mean_mass_over_stiffness) {
  return strain_rate * std::sqrt(mean_mass_over_stiffness);
}

} // namespace gavel::kernels
