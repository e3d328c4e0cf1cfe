# Stand-alone smoke test of a Kokkos install: configure with -DKokkos_ROOT=<prefix> (and, for
# CUDA, -DCMAKE_CXX_COMPILER=<prefix>/bin/nvcc_wrapper -DCMAKE_CXX_FLAGS=-arch=sm_90).
cmake_minimum_required(VERSION 3.16)
project(gavel_kokkos_smoke LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Kokkos 3.4's exported config copies CUDA::cudart from the FindCUDAToolkit of the CMake that
# built it; CMake >= 3.28.4 gives that target a link dependency on CUDA::cudart_static_deps,
# which the config does not define. Finding CUDAToolkit first defines all CUDA:: targets, and
# the config then skips its own copies. Harmless where Kokkos has no CUDA.
find_package(CUDAToolkit QUIET)
find_package(Kokkos CONFIG REQUIRED)
add_executable(kokkos_smoke kokkos_smoke.cpp)
target_link_libraries(kokkos_smoke PRIVATE Kokkos::kokkos)
