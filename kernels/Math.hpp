#pragma once
/// \file Math.hpp
/// Portable device math: Kokkos 3.4 keeps its math functions in Kokkos::Experimental, 4.x and
/// later in Kokkos::. These wrappers give one spelling for all of them.
#include <Kokkos_Core.hpp>

namespace gavel::kernels {

#if KOKKOS_VERSION >= 40000
KOKKOS_INLINE_FUNCTION double sqrtd(double x) {
  return Kokkos::sqrt(x);
}
KOKKOS_INLINE_FUNCTION double fabsd(double x) {
  return Kokkos::fabs(x);
}
KOKKOS_INLINE_FUNCTION bool isFinite(double x) {
  return Kokkos::isfinite(x);
}
KOKKOS_INLINE_FUNCTION double cosd(double x) {
  return Kokkos::cos(x);
}
KOKKOS_INLINE_FUNCTION double sind(double x) {
  return Kokkos::sin(x);
}
#else
KOKKOS_INLINE_FUNCTION double sqrtd(double x) {
  return Kokkos::Experimental::sqrt(x);
}
KOKKOS_INLINE_FUNCTION double fabsd(double x) {
  return Kokkos::Experimental::fabs(x);
}
KOKKOS_INLINE_FUNCTION bool isFinite(double x) {
  return Kokkos::Experimental::isfinite(x);
}
KOKKOS_INLINE_FUNCTION double cosd(double x) {
  return Kokkos::Experimental::cos(x);
}
KOKKOS_INLINE_FUNCTION double sind(double x) {
  return Kokkos::Experimental::sin(x);
}
#endif

/// sign(x) with sign(0) = 0 (docs/method.md section 3.1); 0 for NaN. Written without branches: the
/// sign of a velocity is random from particle to particle and would defeat branch prediction.
KOKKOS_INLINE_FUNCTION double signOrZero(double x) {
  return static_cast<double>(static_cast<int>(x > 0.0) - static_cast<int>(x < 0.0));
}

KOKKOS_INLINE_FUNCTION double maxd(double a, double b) {
  return a > b ? a : b;
}
KOKKOS_INLINE_FUNCTION double mind(double a, double b) {
  return a < b ? a : b;
}

} // namespace gavel::kernels
