add_executable(gavel_analysis_tests
  TestMain.cpp
  BiTestTest.cpp
  BinningTest.cpp
  CommandsTest.cpp
  CorrelationTest.cpp
  Hdf5Test.cpp
  IntereventTest.cpp
  PooledExponentsTest.cpp
  PowerLawFitTest.cpp
  RunAnalysisTest.cpp
  RunFileSchemaTest.cpp
)
target_link_libraries(gavel_analysis_tests PRIVATE gavel_analysis_commands gavel_analysis_synthetic
                      gavel_analysis gavel_core Catch2::Catch2)
gavel_target_options(gavel_analysis_tests)
catch_discover_tests(gavel_analysis_tests TEST_PREFIX "analysis: " EXTRA_ARGS --warn NoTests)

# Comparison with scipy on the same data (skipped, exit 77, where python3-scipy is missing).
add_executable(gavel_analysis_reference ReferenceDump.cpp)
target_link_libraries(gavel_analysis_reference PRIVATE gavel_analysis)
gavel_target_options(gavel_analysis_reference)
if(GAVEL_PYTHON)
  add_test(NAME analysis.compare_with_scipy
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/compare_with_scipy.py
                   $<TARGET_FILE:gavel_analysis_reference>)
  set_tests_properties(analysis.compare_with_scipy
                       PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The commands end to end, as a user runs them (JSON read by Python, figures written).
if(GAVEL_PYTHON)
  add_test(NAME analysis.commands_end_to_end
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli_smoke.py
                   $<TARGET_FILE_DIR:gavel_analysis_cli>)
  set_tests_properties(analysis.commands_end_to_end PROPERTIES
                       SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
# The test suite needs the command-line tools built.
add_dependencies(gavel_analysis_tests gavel_analysis_cli gavel_synthetic_run gavel_analysis_reference)
