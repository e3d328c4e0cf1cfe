# Host-side tests without Kokkos: the configuration layer (host/config).
add_executable(gavel_config_tests
  ConfigTestMain.cpp
  ConfigDerivedTest.cpp
  ConfigDocsTest.cpp
  ConfigErrorsTest.cpp
  ConfigPresetsTest.cpp
  ConfigRoundTripTest.cpp
  ConfigSetTest.cpp
)
target_link_libraries(gavel_config_tests PRIVATE gavel_config Catch2::Catch2)
# The docs test reads docs/configuration.md from the source tree.
target_compile_definitions(gavel_config_tests PRIVATE GAVEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gavel_target_options(gavel_config_tests)
catch_discover_tests(gavel_config_tests TEST_PREFIX "config: " EXTRA_ARGS --warn NoTests)

# The run driver's host logic on scripted input (host/run): the avalanche catalog from step
# states, the compaction-friction search on fake porosity functions. No Kokkos is started.
add_executable(gavel_run_tests
  ConfigTestMain.cpp
  AvalancheRecorderTest.cpp
  CalibrationTest.cpp
)
target_link_libraries(gavel_run_tests PRIVATE gavel_run Catch2::Catch2)
gavel_target_options(gavel_run_tests)
catch_discover_tests(gavel_run_tests TEST_PREFIX "run: " EXTRA_ARGS --warn NoTests)
