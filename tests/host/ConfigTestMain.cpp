/// \file ConfigTestMain.cpp
/// Catch2 main of the host tests (configuration, run logic: plain host C++, no Kokkos).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
