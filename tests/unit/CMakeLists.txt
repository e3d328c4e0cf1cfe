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
)
target_include_directories(gavel_unit_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_unit_tests PRIVATE gavel::kernels Catch2::Catch2)
gavel_target_options(gavel_unit_tests)
catch_discover_tests(gavel_unit_tests PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_NUM_THREADS=2")
