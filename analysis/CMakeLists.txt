# Avalanche analysis: plain host C++17 over run files (docs/format.md), with the
# statistics of docs/statistics.md. Never includes Kokkos or kernels/.
add_library(gavel_analysis
  detail/Numerics.cpp
  detail/SpecialFunctions.cpp
  Autocorrelation.cpp
  BiTest.cpp
  ConditionalAverage.cpp
  detail/JsonWriter.cpp
  ExponentMap.cpp
  FiniteSizeScaling.cpp
  Interevent.cpp
  KolmogorovDistribution.cpp
  LeastSquaresExponent.cpp
  LevenbergMarquardt.cpp
  BinnedDensity.cpp
  LogBins.cpp
  PearsonCorrelation.cpp
  PooledExponents.cpp
  PowerLawFit.cpp
  RunAnalysis.cpp
  RunReader.cpp
  Sampling.cpp
  Report.cpp
  ResultStore.cpp
  ScalingRelation.cpp
  SmftFit.cpp
  StretchedExponentialFit.cpp
  WeibullRenewal.cpp
  WindowedMacro.cpp
)
add_library(gavel::analysis ALIAS gavel_analysis)
target_include_directories(gavel_analysis PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gavel_analysis PUBLIC Eigen3::Eigen gavel_core)
gavel_target_options(gavel_analysis)

# The commands `gavel analyze` and `gavel plot` (app/ links this into the gavel executable).
add_library(gavel_analysis_commands cli/Commands.cpp cli/Process.cpp)
add_library(gavel::analysis_commands ALIAS gavel_analysis_commands)
target_link_libraries(gavel_analysis_commands PUBLIC gavel_analysis CLI11::CLI11)
target_compile_definitions(gavel_analysis_commands PRIVATE
  GAVEL_PLOT_SCRIPT_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/plot/gavel_plot.py"
  $<$<BOOL:${GAVEL_PYTHON}>:GAVEL_ANALYSIS_PYTHON="${GAVEL_PYTHON}">)
gavel_target_options(gavel_analysis_commands)

# Stand-alone driver of the same commands, for tests and benchmarks.
add_executable(gavel_analysis_cli cli/Main.cpp)
set_target_properties(gavel_analysis_cli PROPERTIES OUTPUT_NAME gavel-analysis)
target_link_libraries(gavel_analysis_cli PRIVATE gavel_analysis_commands)
gavel_target_options(gavel_analysis_cli)

# Synthetic run files with known statistics (tests, benchmark, demonstrations).
add_library(gavel_analysis_synthetic synthetic/SyntheticRun.cpp)
target_link_libraries(gavel_analysis_synthetic PUBLIC gavel_analysis gavel_core)
gavel_target_options(gavel_analysis_synthetic)
add_executable(gavel_synthetic_run synthetic/MakeSyntheticRun.cpp)
set_target_properties(gavel_synthetic_run PROPERTIES OUTPUT_NAME gavel-synthetic-run)
target_link_libraries(gavel_synthetic_run PRIVATE gavel_analysis_synthetic CLI11::CLI11)
gavel_target_options(gavel_synthetic_run)

# Installed layout: the plotting script where `gavel plot` looks next to an installed binary.
install(TARGETS gavel_analysis_cli gavel_synthetic_run RUNTIME DESTINATION bin)
install(FILES plot/gavel_plot.py DESTINATION share/gavel)
