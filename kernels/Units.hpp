#pragma once
/// \file Units.hpp
/// The unit system of gavel, stated once.
///
/// SI throughout. Bodies are 2D disks of unit thickness (1 m), so:
///  - a "2D stress" (force per unit wall length) is in N/m, numerically equal to Pa;
///  - an energy is in J (per metre of thickness);
///  - a "volume" is an area in m^2 (times 1 m);
///  - a mass is in kg (per metre of thickness), a moment of inertia in kg m^2.
/// Time is in seconds; under the default density scaling (docs/method.md section 4.3) this
/// is "scaled" (PFC-like) time, and the dimensionless rate S = strain_rate * sqrt(<m>/k_n) is
/// reported for every run. Strains are dimensionless, compression positive.
namespace gavel::units {
constexpr double pi = 3.14159265358979323846;
} // namespace gavel::units
