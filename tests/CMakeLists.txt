find_package(Catch2 2 CONFIG REQUIRED)
include(Catch)
foreach(_sub unit regression analysis host faults docs install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_sub}/CMakeLists.txt)
    add_subdirectory(${_sub})
  endif()
endforeach()

# House style: every C++ source follows .clang-format. The layout is fixed with Debian 12's
# clang-format 14 (other majors lay out some constructs differently), so the check is registered
# only with that major; scripts/test.sh installs it.
find_program(GAVEL_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(GAVEL_CLANG_FORMAT)
  execute_process(COMMAND ${GAVEL_CLANG_FORMAT} --version OUTPUT_VARIABLE _cf_version)
  if(_cf_version MATCHES "version 14\\.")
    add_test(NAME style.clang_format
             COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${GAVEL_CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
  else()
    message(STATUS "gavel: ${GAVEL_CLANG_FORMAT} is not clang-format 14; style.clang_format not registered")
  endif()
else()
  message(STATUS "gavel: no clang-format; style.clang_format not registered (apt-get install clang-format)")
endif()

# The unit tests' CTest properties (threads, processors) are what tests/unit/CMakeLists.txt says.
add_test(NAME tests.environment
         COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_environment.cmake)

# The sources against a newer Kokkos than the 3.4.01 of the build: every kernels/, core/, host/
# and app/ file syntax-checked against Kokkos 5.2.2's headers (Debian sid's libkokkos-dev,
# fetched into the dependency cache; scripts/check-kokkos-headers.sh). Needs apt-get and the network to the
# machine's Debian mirror when the cache lacks that version.
find_program(GAVEL_APT_GET NAMES apt-get)
if(GAVEL_APT_GET AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_kokkos_check_includes "")
  foreach(_dir ${HDF5_INCLUDE_DIRS} ${PROJECT_BINARY_DIR}/generated)
    list(APPEND _kokkos_check_includes -I ${_dir})
  endforeach()
  add_test(NAME kokkos.headers_5
           COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-kokkos-headers.sh --version 5.2.2-2
                   --cxx ${CMAKE_CXX_COMPILER} --jobs 2 ${_kokkos_check_includes})
  set_tests_properties(kokkos.headers_5 PROPERTIES PROCESSORS 2 TIMEOUT 900)
else()
  message(STATUS "gavel: no apt-get or not GCC; kokkos.headers_5 not registered")
endif()

# The layers include only downwards (core/ <- kernels/, host/, analysis/ <- app/).
add_test(NAME layers.direction
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/layers-planted
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)

# The version in one place: CITATION.cff and CHANGELOG.md repeat CMakeLists.txt's.
add_test(NAME meta.version
         COMMAND ${CMAKE_COMMAND} -DVERSION=${PROJECT_VERSION} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_version.cmake)
