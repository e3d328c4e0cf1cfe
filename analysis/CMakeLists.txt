# Avalanche analysis (issue 4): plain host C++17 over run files (shared/spec/format.md), with the
# statistics of shared/spec/statistics.md. Never includes Kokkos or kernels/.
add_library(gavel_analysis
  detail/Numerics.cpp
  detail/SpecialFunctions.cpp
  Autocorrelation.cpp
  BiTest.cpp
  ConditionalAverage.cpp
  ExponentMap.cpp
  FiniteSizeScaling.cpp
  Interevent.cpp
  KolmogorovDistribution.cpp
  LeastSquaresExponent.cpp
  LevenbergMarquardt.cpp
  LogBinnedDensity.cpp
  LogBins.cpp
  PearsonCorrelation.cpp
  PowerLawFit.cpp
  Sampling.cpp
  ScalingRelation.cpp
  SmftFit.cpp
  StretchedExponentialFit.cpp
  WeibullRenewal.cpp
  WindowedMacro.cpp
)
add_library(gavel::analysis ALIAS gavel_analysis)
target_include_directories(gavel_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_analysis PUBLIC Eigen3::Eigen gavel_hdf5io)
gavel_target_options(gavel_analysis)
