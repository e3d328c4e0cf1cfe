# The documentation's own tests: cheap, no simulation.

# docs/format.md is generated from the run-file schema (core/RunFileSchema.hpp); the test fails
# while the file is stale, and also checks that a stale copy is caught.
add_test(NAME docs.format
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:gavel_format_reference>
                 -DDOCUMENT=${PROJECT_SOURCE_DIR}/docs/format.md
                 -DSCRATCH=${CMAKE_CURRENT_BINARY_DIR}/format-stale.md
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format_reference.cmake)

# The repository stands alone: no reference to the out-of-tree specification or notes, and
# every "docs/<doc>.md section N" names an existing heading; first the check must find faults
# planted in a scratch tree.
if(GAVEL_PYTHON)
  add_test(NAME docs.standalone
           COMMAND ${CMAKE_COMMAND} -DPYTHON=${GAVEL_PYTHON}
                   -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/standalone_test.py
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_standalone_test.cmake)
else()
  message(STATUS "gavel: no python3; docs.standalone not registered")
endif()
