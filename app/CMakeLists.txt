# The gavel executable (build/app/gavel): the command line over both host/ (gavel run, presets,
# info, export) and analysis/ (gavel analyze, plot). The only layer that uses both; neither
# includes app/ (the test layers.direction checks).
add_executable(gavel Main.cpp Info.cpp Export.cpp ExportReduced.cpp Ensemble.cpp Group.cpp)
find_package(Threads REQUIRED)
target_link_libraries(gavel PRIVATE gavel_run gavel_analysis_commands CLI11::CLI11 toml11::toml11
                                    Threads::Threads)
target_include_directories(gavel PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
add_dependencies(gavel gavel_version_header)
gavel_target_options(gavel KERNELS)
# installed (and exported as gavel::gavel) by cmake/GavelInstall.cmake
