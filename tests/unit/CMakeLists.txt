# Kernel and model tests, templated over the enabled Kokkos backends.
add_executable(gavel_unit_tests
  ${PROJECT_SOURCE_DIR}/tests/TestMain.cpp
  ContactLawTest.cpp
  TwoDiskCollisionTest.cpp
  LocalDampingTest.cpp
  NeighborListTest.cpp
  EnergyBalanceTest.cpp
  ConservationTest.cpp
  BackendConsistencyTest.cpp
  WavefrontTest.cpp
)
target_include_directories(gavel_unit_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_unit_tests PRIVATE gavel::kernels Catch2::Catch2)
gavel_target_options(gavel_unit_tests KERNELS)
# The OpenMP instances (and the OpenMP-vs-Serial comparison) run two threads and claim both
# of CI's cores (PROCESSORS 2), so that `ctest -j 2` never puts another test beside them: with
# the cores oversubscribed, every OpenMP barrier of a small system waits on a descheduled thread
# and a 25 s test takes over 20 minutes. OMP_WAIT_POLICY=passive: a thread that reaches a
# barrier first sleeps instead of spinning, so that any other load on the machine (CI's own, a
# second test) costs a test its share of the cores and not a scheduler slice per kernel launch
# (measured: 24 s active and 50 s passive alone, 308 s active and 43 s passive beside one busy
# thread; docs/benchmarks.md).
# The Serial instances prepare their packings with one thread and may run two at a time.
# `--warn NoTests` fails a CTest entry whose filter matches no test case (a case name with ';'
# is split by CMake into names that match nothing, and would otherwise pass without running).
catch_discover_tests(gavel_unit_tests
  TEST_SPEC "*Backends - 1,Backend consistency*" EXTRA_ARGS --warn NoTests
  PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=2;OMP_WAIT_POLICY=passive" PROCESSORS 2)
catch_discover_tests(gavel_unit_tests
  TEST_SPEC "~*Backends - 1" "~Backend consistency*" EXTRA_ARGS --warn NoTests
  PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive" PROCESSORS 1)
