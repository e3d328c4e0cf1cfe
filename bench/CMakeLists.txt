add_subdirectory(analysis)

# Throughput of the DEM step on dense confined packings, and the LAMMPS comparison:
#   build/bench/gavel-bench [--sizes 5000,20000,100000,1000000] [--stream] [--lammps DIR]
#   bench/compare_lammps.sh            (docs/benchmarks.md)
add_executable(gavel_bench step/GavelBench.cpp)
set_target_properties(gavel_bench PROPERTIES OUTPUT_NAME gavel-bench)
target_include_directories(gavel_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_bench PRIVATE gavel::kernels CLI11::CLI11)
gavel_target_options(gavel_bench KERNELS)
