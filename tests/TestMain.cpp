// Catch2 main wrapped in a Kokkos::ScopeGuard, so every test runs with Kokkos initialised.
// Listing the tests (catch_discover_tests runs the binary with --list-test-names-only after every
// link) does not start Kokkos: that would print backend warnings into the list (OpenMP) or abort
// on a machine without a GPU (Cuda build compiled on the CPU machine).
#define CATCH_CONFIG_RUNNER
#include <Kokkos_Core.hpp>
#include <catch2/catch.hpp>
#include <cstring>

namespace {
bool listingOnly(int argc, char* argv[]) {
  for (int i = 1; i < argc; ++i)
    for (char const* option : {"--list-test-names-only", "--list-tests", "-l", "--list-tags", "-t",
                               "--list-reporters", "-h", "-?", "--help"})
      if (std::strcmp(argv[i], option) == 0) return true;
  return false;
}
} // namespace

int main(int argc, char* argv[]) {
  if (listingOnly(argc, argv)) return Catch::Session().run(argc, argv);
  Kokkos::ScopeGuard guard(argc, argv);
  return Catch::Session().run(argc, argv);
}
