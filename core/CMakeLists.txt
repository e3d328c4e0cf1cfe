# The leaf layer under host/ and analysis/: the project's error type (Error.hpp), the RAII
# wrapper over the HDF5 C API (Hdf5.*), the advisory file locks (FileLock.*), durable whole-file
# copies (DurableCopy.*, the run files' backups) and the run-file
# schema (RunFileSchema.*). Plain host C++17: no Kokkos. Includes nothing of host/ or analysis/
# (the test layers.direction checks).
add_library(gavel_core Hdf5.cpp FileLock.cpp DurableCopy.cpp QuotedString.cpp RunFileSchema.cpp)
add_library(gavel::core ALIAS gavel_core)
target_include_directories(gavel_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gavel_core PUBLIC gavel::hdf5)
gavel_target_options(gavel_core)

# Prints (or, with --update FILE, writes; with --check FILE, compares) docs/format.md, generated
# from the run-file schema; the test docs.format runs --check. With --json FILE it writes the
# schema for the Python tools: generated/run_file_schema.json in the build tree, at every build.
add_executable(gavel_format_reference FormatReferenceMain.cpp)
target_link_libraries(gavel_format_reference PRIVATE gavel_core)
gavel_target_options(gavel_format_reference)
set(GAVEL_RUN_FILE_SCHEMA ${PROJECT_BINARY_DIR}/generated/run_file_schema.json
    CACHE INTERNAL "the run-file schema as JSON (gavel_format_reference --json)")
# the folder may not exist yet: in a serial build (-j1) this can run before the version header
add_custom_command(OUTPUT ${GAVEL_RUN_FILE_SCHEMA}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/generated
                   COMMAND gavel_format_reference --json ${GAVEL_RUN_FILE_SCHEMA}
                   DEPENDS gavel_format_reference
                   COMMENT "gavel: run-file schema (generated/run_file_schema.json)")
add_custom_target(gavel_run_file_schema ALL DEPENDS ${GAVEL_RUN_FILE_SCHEMA})
