#pragma once
// The enabled Kokkos execution spaces, as a type list for TEMPLATE_LIST_TEST_CASE.
#include <Kokkos_Core.hpp>
#include <tuple>
#include <utility>

namespace gavel::test {

#ifdef KOKKOS_ENABLE_SERIAL
using SerialBackend = std::tuple<Kokkos::Serial>;
#else
using SerialBackend = std::tuple<>;
#endif
#ifdef KOKKOS_ENABLE_OPENMP
using OpenMPBackend = std::tuple<Kokkos::OpenMP>;
#else
using OpenMPBackend = std::tuple<>;
#endif
#ifdef KOKKOS_ENABLE_CUDA
using CudaBackend = std::tuple<Kokkos::Cuda>;
#else
using CudaBackend = std::tuple<>;
#endif

using Backends = decltype(std::tuple_cat(
    std::declval<SerialBackend>(), std::declval<OpenMPBackend>(), std::declval<CudaBackend>()));

} // namespace gavel::test
