// Catch2 main for the analysis tests (plain host code: no Kokkos to initialise).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
