// Catch2 main wrapped in a Kokkos::ScopeGuard, so every test runs with Kokkos initialised.
// Listing the tests (catch_discover_tests runs the binary with --list-test-names-only after every
// link) does not start Kokkos: that would print backend warnings into the list (OpenMP) or abort
// on a machine without a GPU (Cuda build compiled on the CPU machine).
//
// A watchdog: a run that is still going after GAVEL_TEST_WATCHDOG_S seconds (default 900, below
// CTest's 1200 s limit in scripts/test.sh; 0 turns it off) prints every thread's stack with gdb,
// when gdb is installed, and aborts. A hang on a CI machine then leaves the place where it hangs
// in the log, and not only CTest's "Timeout".
#define CATCH_CONFIG_RUNNER
#include <Kokkos_Core.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#if defined(__linux__)
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#endif

namespace {
bool listingOnly(int argc, char* argv[]) {
  for (int i = 1; i < argc; ++i)
    for (const char* option : {"--list-test-names-only", "--list-tests", "-l", "--list-tags", "-t",
                               "--list-reporters", "-h", "-?", "--help"})
      if (std::strcmp(argv[i], option) == 0) return true;
  return false;
}

/// Starts the watchdog thread; returns false (after a message) when GAVEL_TEST_WATCHDOG_S is
/// not a number of seconds >= 0.
bool startWatchdog(int argc, char* argv[]) {
  double seconds = 900.0; // [s]
  if (const char* text = std::getenv("GAVEL_TEST_WATCHDOG_S")) {
    char* end = nullptr;
    seconds = std::strtod(text, &end);
    if (end == text || *end != '\0' || !(seconds >= 0.0)) {
      std::fprintf(stderr,
                   "gavel tests: GAVEL_TEST_WATCHDOG_S = '%s', expected a number of seconds >= 0 "
                   "(0: no watchdog)\n",
                   text);
      return false;
    }
  }
  if (seconds == 0.0) return true;
  std::string what = argc > 1 ? argv[1] : "all tests";
#if defined(__linux__)
  // let the gdb started below attach to this process where Yama restricts ptrace to ancestors
  prctl(PR_SET_PTRACER, PR_SET_PTRACER_ANY, 0, 0, 0);
#endif
  std::thread([seconds, what]() {
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    std::fprintf(stderr, "\ngavel tests: watchdog: '%s' is still running after %g s\n",
                 what.c_str(), seconds);
#if defined(__linux__)
    std::fprintf(stderr, "gavel tests: the stacks of all threads (gdb):\n");
    std::fflush(stderr);
    const std::string command = "command -v gdb >/dev/null 2>&1 || exit 3; gdb -nx -batch -p " +
                                std::to_string(static_cast<long>(getpid())) +
                                " -ex 'thread apply all bt 40' 1>&2 2>/dev/null";
    const int status = std::system(command.c_str());
    if (status != 0)
      std::fprintf(stderr, "gavel tests: %s\n",
                   WIFEXITED(status) && WEXITSTATUS(status) == 3
                       ? "no gdb to print the stacks"
                       : "gdb could not print the stacks");
#endif
    std::fprintf(stderr, "gavel tests: aborting\n");
    std::fflush(stderr);
    std::abort();
  }).detach();
  return true;
}
} // namespace

int main(int argc, char* argv[]) {
  if (listingOnly(argc, argv)) return Catch::Session().run(argc, argv);
  if (!startWatchdog(argc, argv)) return 2;
  Kokkos::ScopeGuard guard(argc, argv);
  return Catch::Session().run(argc, argv);
}
