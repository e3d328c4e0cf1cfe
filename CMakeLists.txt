cmake_minimum_required(VERSION 3.16)
project(gavel VERSION 0.1.0 DESCRIPTION "DEM simulator and analysis toolkit for quasistatic avalanches in granular media" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17 CACHE STRING "C++ standard (Kokkos 5 raises it to 20)")
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GAVEL_BUILD_TESTS "Build the Catch2 test suite" ON)
option(GAVEL_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(GAVEL_CUDA_FMA "Let nvcc contract a*b+c into FMA (faster, but device bits differ from the host's)" OFF)
option(GAVEL_WERROR "Treat warnings in project code as errors (CI)" OFF)
option(GAVEL_NATIVE "Compile project code for this machine's CPU (-march=native; host compilers only): faster, the same bits, binaries not portable" OFF)
set(GAVEL_SANITIZE "" CACHE STRING "Sanitizers for project code, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GavelDependencies)
include(GavelWarnings)

# Version information for run files: host/GavelVersion.hpp in the build tree, rewritten at every
# build when the git commit changed.
add_custom_target(gavel_version_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DVERSION_FILE=${PROJECT_BINARY_DIR}/generated/host/GavelVersion.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/host/GavelVersion.hpp
  COMMENT "gavel: version header")

add_subdirectory(core)
add_subdirectory(kernels)
add_subdirectory(analysis)
add_subdirectory(host)
add_subdirectory(app)
include(GavelInstall)
if(GAVEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GAVEL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# The Python package (python/CMakeLists.txt: built when python3-dev and pybind11 are found)
add_subdirectory(python)
