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
  InvariantTest.cpp
  ResidentStepTest.cpp
  StepTallyTest.cpp
  TeamReduceTest.cpp
  ControlTest.cpp
  ObservablesTest.cpp
)
target_include_directories(gavel_unit_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_unit_tests PRIVATE gavel::kernels Catch2::Catch2)
gavel_target_options(gavel_unit_tests KERNELS)
# The OpenMP instances (and the OpenMP-vs-Serial comparison) run two threads and claim both
# of CI's cores (PROCESSORS 2), so that `ctest -j 2` never puts another test beside them: with
# the cores oversubscribed, every OpenMP barrier of a small system waits on a descheduled thread
# and a 25 s test takes over 20 minutes (docs/benchmarks.md, "OpenMP under oversubscription").
# The Serial instances run the OpenMP parts of their fixtures (the packings are prepared on the
# default host space) with one thread, so that two of them side by side have no OpenMP thread
# to wait on, and may run two at a time.
# One variable per ENVIRONMENT: catch_discover_tests splits a list of several at its ';' into
# separate arguments of set_tests_properties, where all but the first became property names
# (until this was found, the Serial instances ran with two spinning threads each, and two of
# them side by side timed out on CI). tests.environment checks what CTest hands the tests.
# `--warn NoTests` fails a CTest entry whose filter matches no test case (a case name with ';'
# is split by CMake into names that match nothing, and would otherwise pass without running).
catch_discover_tests(gavel_unit_tests
  TEST_SPEC "*Backends - 1,Backend consistency*" EXTRA_ARGS --warn NoTests
  PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=2" PROCESSORS 2)
catch_discover_tests(gavel_unit_tests
  TEST_SPEC "~*Backends - 1" "~Backend consistency*" EXTRA_ARGS --warn NoTests
  PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1" PROCESSORS 1)
