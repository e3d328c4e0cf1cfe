add_executable(gavel_analysis_tests
  TestMain.cpp
  BiTestTest.cpp
  BinningTest.cpp
  CommandsTest.cpp
  CorrelationTest.cpp
  Hdf5Test.cpp
  IntereventTest.cpp
  PowerLawFitTest.cpp
  RunAnalysisTest.cpp
)
target_link_libraries(gavel_analysis_tests PRIVATE gavel_analysis_commands gavel_analysis_synthetic
                      gavel_analysis gavel_hdf5io Catch2::Catch2)
gavel_target_options(gavel_analysis_tests)
catch_discover_tests(gavel_analysis_tests TEST_PREFIX "analysis: ")
