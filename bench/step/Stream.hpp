#pragma once
/// \file Stream.hpp
/// Memory bandwidth of this machine with the same threads as the benchmark: STREAM-style copy
/// (c = a) and triad (a = b + s c) over arrays much larger than the caches, best of several
/// passes. Reported in the STREAM convention (copy 16 B, triad 24 B per element) and with the
/// write-allocate read that ordinary stores cost (copy 24 B, triad 32 B per element).
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <chrono>
#include <cstddef>

namespace gavel::bench {

struct StreamResult {
  std::size_t elements = 0;
  double copy_seconds = 0.0;                                                   ///< best pass
  double triad_seconds = 0.0;                                                  ///< best pass
  double copyBandwidth() const { return 16.0 * elements / copy_seconds; }      ///< [B/s]
  double triadBandwidth() const { return 24.0 * elements / triad_seconds; }    ///< [B/s]
  double copyBandwidthRfo() const { return 24.0 * elements / copy_seconds; }   ///< [B/s]
  double triadBandwidthRfo() const { return 32.0 * elements / triad_seconds; } ///< [B/s]
};

template <class ExecSpace>
StreamResult measureStream(const ExecSpace& space, std::size_t elements, int passes) {
  using View = Kokkos::View<double*, typename ExecSpace::memory_space>;
  View a("gavel::bench::stream::a", elements), b("gavel::bench::stream::b", elements),
      c("gavel::bench::stream::c", elements);
  const auto range = Kokkos::RangePolicy<ExecSpace>(space, 0, elements);
  Kokkos::parallel_for(
      "gavel::bench::stream::init", range, KOKKOS_LAMBDA(std::size_t i) {
        a(i) = 1.0;
        b(i) = 2.0;
        c(i) = 0.5;
      });
  space.fence();
  using clock = std::chrono::steady_clock;
  StreamResult r;
  r.elements = elements;
  r.copy_seconds = r.triad_seconds = 1e300;
  const double s = 3.0;
  for (int p = 0; p < passes; ++p) {
    auto t0 = clock::now();
    Kokkos::parallel_for(
        "gavel::bench::stream::copy", range, KOKKOS_LAMBDA(std::size_t i) { c(i) = a(i); });
    space.fence();
    auto t1 = clock::now();
    Kokkos::parallel_for(
        "gavel::bench::stream::triad", range,
        KOKKOS_LAMBDA(std::size_t i) { a(i) = b(i) + s * c(i); });
    space.fence();
    auto t2 = clock::now();
    r.copy_seconds = std::min(r.copy_seconds, std::chrono::duration<double>(t1 - t0).count());
    r.triad_seconds = std::min(r.triad_seconds, std::chrono::duration<double>(t2 - t1).count());
  }
  return r;
}

} // namespace gavel::bench
