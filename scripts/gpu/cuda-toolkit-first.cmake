# Included after project() through -DCMAKE_PROJECT_INCLUDE=<this file> by scripts/gpu/run-on-gpu.sh.
#
# Kokkos 3.4's exported KokkosConfig.cmake re-creates CUDA::cudart and CUDA::cuda_driver by
# copying their properties from the FindCUDAToolkit of the CMake that built Kokkos, guarded by
# `IF(NOT TARGET CUDA::cudart)`. Since CMake 3.28.4 FindCUDAToolkit gives those targets a link
# dependency on CUDA::cudart_static_deps, which the config does not define, so a consumer fails
# with "target CUDA::cudart_static_deps not found" (CMake 4.4 on the GPU machine; kokkos/kokkos
# issue 6902, fixed in Kokkos 4.3/4.4 by find_dependency(CUDAToolkit)). Finding CUDAToolkit first
# defines all CUDA:: targets, dependencies included, and the config then skips its copies.
# Harmless for a Kokkos without CUDA and for newer Kokkos, which find CUDAToolkit themselves.
if(NOT TARGET CUDA::cudart)
  find_package(CUDAToolkit QUIET)
endif()
