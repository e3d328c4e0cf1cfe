# A project outside gavel's tree that uses the installed package, as the README describes:
#   cmake -S tests/install/consumer -B consumer-build -DCMAKE_PREFIX_PATH=<install prefix>
# It asks for the installed version, checks that a version of another 0.minor is refused, and
# links gavel::analysis (which brings gavel::core and HDF5).
cmake_minimum_required(VERSION 3.16)
project(gavel_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT DEFINED GAVEL_EXPECTED_VERSION)
  message(FATAL_ERROR "give -DGAVEL_EXPECTED_VERSION=<the installed version>")
endif()
string(REGEX MATCH "^([0-9]+)\\.([0-9]+)" _ "${GAVEL_EXPECTED_VERSION}")
math(EXPR _next_minor "${CMAKE_MATCH_2} + 1")
find_package(gavel ${CMAKE_MATCH_1}.${_next_minor} QUIET)
if(gavel_FOUND)
  message(FATAL_ERROR "gavel ${gavel_VERSION} was accepted for a request of "
                      "${CMAKE_MATCH_1}.${_next_minor} (only the same 0.minor is compatible)")
endif()
unset(gavel_DIR CACHE)

find_package(gavel ${GAVEL_EXPECTED_VERSION} REQUIRED)
message(STATUS "gavel ${gavel_VERSION} from ${gavel_DIR}")
foreach(_target gavel::analysis gavel::core gavel::hdf5 gavel::gavel)
  if(NOT TARGET ${_target})
    message(FATAL_ERROR "the gavel package does not define ${_target}")
  endif()
endforeach()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gavel::analysis)
