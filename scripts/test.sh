#!/usr/bin/env bash
# Builds and runs the test suite on a fresh Debian 12 machine (what CI runs, via .ci/run):
#   1. installs what is missing (scripts/install-system-deps.sh --with-tests),
#   2. a Release build with warnings as errors, all tests (ctest),
#   3. a build with AddressSanitizer and UndefinedBehaviorSanitizer, its tests.
# Usage: scripts/test.sh [--no-sanitizers]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
sanitizers=1
for arg in "$@"; do
  case "$arg" in
    --no-sanitizers) sanitizers=0 ;;
    *) echo "test.sh: unknown option '$arg' (expected --no-sanitizers)" >&2; exit 2 ;;
  esac
done
jobs=${GAVEL_JOBS:-$(nproc)}
"$here/install-system-deps.sh" --with-tests
export OMP_PROC_BIND=false
# what CI's machine is, for reading a failure: CPU model and SIMD flags, cores, load, OpenMP env
echo "== machine: $(nproc) cores; $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
echo "   SIMD: $(grep -m1 '^flags' /proc/cpuinfo | tr ' ' '\n' | grep -E '^(sse4_2|avx|avx2|fma|avx512f|avx512vl)$' | tr '\n' ' ')"
echo "   load: $(cut -d' ' -f1-3 /proc/loadavg); OpenMP env: $(env | grep -E '^(OMP|GOMP|KOKKOS)_' | tr '\n' ' ')"

echo "== Release build, warnings as errors"
"$here/build.sh" "$root/build-test" -DGAVEL_WERROR=ON -DGAVEL_BUILD_BENCH=ON
(cd "$root/build-test" && ctest --output-on-failure -j "$jobs" --timeout 1200)

if [ "$sanitizers" -eq 1 ]; then
  echo "== AddressSanitizer + UndefinedBehaviorSanitizer build"
  # warnings as errors only in the Release build: GCC 12 reports false maybe-uninitialized
  # warnings inside libstdc++ (std::regex, used by Catch2) when instrumented. No Python package
  # (python.* tests): ASan in an extension module needs its runtime preloaded into python3.
  "$here/build.sh" "$root/build-sanitize" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGAVEL_WERROR=OFF \
    -DGAVEL_SANITIZE=address,undefined -DGAVEL_BUILD_BENCH=OFF -DGAVEL_BUILD_PYTHON=OFF
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # instrumented tests run longer: the unit tests' watchdog (tests/TestMain.cpp) below CTest's limit
  export GAVEL_TEST_WATCHDOG_S=2200
  # Every test binary and every kernel path runs instrumented; left out are only the repeats that
  # cost most and add no code path: the OpenMP instances of the templated kernel tests (the
  # Serial instances run the same kernels), the 5000-disk backend comparison, the three ci runs
  # of the resume test, the 20 kill-and-resume runs of the fault suite, the ensemble test's eight
  # ci runs (run.ensemble.input runs its code instrumented) and the thread-count probe (they run
  # uninstrumented above), and the Kokkos 5 header check (a compile check: nothing in it is
  # instrumented).
  exclude='gavel::test::Backends - 1$|^Backend consistency|^run\.resume_bitwise$|^run\.ensemble$|^determinism\.threads$|^faults\.kills$|^kokkos\.headers_5$'
  (cd "$root/build-sanitize" && ctest --output-on-failure -j "$jobs" --timeout 2400 -E "$exclude")
fi
echo "gavel: all tests passed"
