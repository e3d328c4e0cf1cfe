# Dependency discovery. Every dependency comes through a CMake config package.
#
# Kokkos: an installed Kokkos is used when found (Kokkos_ROOT, CMAKE_PREFIX_PATH; 3.4 or newer:
# 3.4.01 is built and tested, Kokkos 5.2.2's headers are checked by kokkos.headers_5).
# Otherwise, with GAVEL_BUILD_KOKKOS=ON (the default), scripts/build-kokkos.sh builds Kokkos 3.4.01
# from Debian's trilinos source package with Serial + OpenMP into a cache outside the build tree
# ($GAVEL_CACHE, default ~/.cache/gavel), reused when present, rebuilt when absent.

option(GAVEL_BUILD_KOKKOS "Build Kokkos 3.4.01 (Serial+OpenMP) into the dependency cache when none is found" ON)

# Kokkos 3.4 with CUDA under CMake >= 3.28.4: its exported config copies CUDA::cudart with a link
# dependency on CUDA::cudart_static_deps that it never defines ("target ... not found"). Finding
# CUDAToolkit first defines every CUDA:: target and the config then skips its copies.
if(NOT TARGET CUDA::cudart)
  find_package(CUDAToolkit QUIET)
endif()

find_package(Kokkos CONFIG QUIET)
if(NOT Kokkos_FOUND)
  if(NOT GAVEL_BUILD_KOKKOS)
    message(FATAL_ERROR "gavel: Kokkos not found. Point Kokkos_ROOT or CMAKE_PREFIX_PATH at a Kokkos 3.4+ "
                        "install, or configure with -DGAVEL_BUILD_KOKKOS=ON to build Kokkos 3.4.01.")
  endif()
  message(STATUS "gavel: no installed Kokkos found; building or reusing Kokkos 3.4.01 in the dependency cache")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env CXX=${CMAKE_CXX_COMPILER}
                          bash ${PROJECT_SOURCE_DIR}/scripts/build-kokkos.sh --backend openmp
                  OUTPUT_VARIABLE _kokkos_out RESULT_VARIABLE _kokkos_rc)
  if(NOT _kokkos_rc EQUAL 0)
    message(FATAL_ERROR "gavel: scripts/build-kokkos.sh failed (exit ${_kokkos_rc})")
  endif()
  string(STRIP "${_kokkos_out}" _kokkos_out)
  string(REGEX REPLACE ".*\n" "" _kokkos_prefix "${_kokkos_out}")
  find_package(Kokkos CONFIG REQUIRED PATHS ${_kokkos_prefix} NO_DEFAULT_PATH)
endif()
if(Kokkos_VERSION VERSION_LESS 3.4)
  message(FATAL_ERROR "gavel: Kokkos ${Kokkos_VERSION} found in ${Kokkos_DIR}; 3.4 or newer is needed")
endif()
message(STATUS "gavel: Kokkos ${Kokkos_VERSION} from ${Kokkos_DIR}")

# The backends the kernels are instantiated for (tests run on each of them).
set(GAVEL_BACKENDS "")
foreach(_b SERIAL OPENMP CUDA)
  kokkos_check(DEVICES ${_b} RETURN_VALUE _has)
  if(_has)
    list(APPEND GAVEL_BACKENDS ${_b})
  endif()
endforeach()
message(STATUS "gavel: Kokkos backends: ${GAVEL_BACKENDS}")

find_package(Eigen3 3.3 CONFIG REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 CONFIG REQUIRED)
find_package(toml11 CONFIG REQUIRED)

# HDF5 as one imported target, whatever FindHDF5 version provides.
if(NOT TARGET gavel::hdf5)
  add_library(gavel_hdf5_dep INTERFACE)
  add_library(gavel::hdf5 ALIAS gavel_hdf5_dep)
  if(TARGET HDF5::HDF5)
    target_link_libraries(gavel_hdf5_dep INTERFACE HDF5::HDF5)
  else()
    target_include_directories(gavel_hdf5_dep SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
    target_link_libraries(gavel_hdf5_dep INTERFACE ${HDF5_C_LIBRARIES})
    target_compile_definitions(gavel_hdf5_dep INTERFACE ${HDF5_DEFINITIONS})
  endif()
endif()

# Python with h5py and matplotlib, for `gavel plot` and the h5py interop test.
find_program(GAVEL_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT GAVEL_PYTHON)
  find_program(GAVEL_PYTHON NAMES python3)
endif()
