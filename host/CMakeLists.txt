# Host layer: owns state, orders kernel calls, writes run files, configuration. The gavel
# executable that drives it is in app/.
add_subdirectory(config)

# The run driver: preparation, biaxial loading, catalog, run file (templates instantiated here
# for the enabled backends).
add_library(gavel_run
  run/AvalancheRecorder.cpp
  run/RunFile.cpp
  run/Checkpoint.cpp
  run/RunCommand.cpp
)
target_include_directories(gavel_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_run PUBLIC gavel::kernels gavel_config gavel_core)
target_include_directories(gavel_run PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(gavel_run gavel_version_header)
gavel_target_options(gavel_run KERNELS)
