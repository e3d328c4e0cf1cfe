# Benchmark of `gavel analyze` on a synthetic 1e6-event catalog (goal: <= 10 s on 2 cores; docs/analysis.md has the figures).
#   cmake --build <build> --target bench_analysis
add_executable(gavel_bench_analysis BenchAnalyze.cpp)
set_target_properties(gavel_bench_analysis PROPERTIES OUTPUT_NAME gavel-bench-analysis)
target_link_libraries(gavel_bench_analysis PRIVATE gavel_analysis_synthetic gavel_analysis_commands)
gavel_target_options(gavel_bench_analysis)
add_custom_target(bench_analysis
  COMMAND gavel_bench_analysis --cli $<TARGET_FILE:gavel_analysis_cli>
          --file ${CMAKE_CURRENT_BINARY_DIR}/bench_analysis_1e6.h5
  DEPENDS gavel_bench_analysis gavel_analysis_cli
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
  COMMENT "gavel analyze on 1e6 synthetic events"
  USES_TERMINAL)
