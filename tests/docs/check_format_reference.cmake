# docs.format: GENERATOR --check DOCUMENT must pass, and must fail on a copy with one line
# changed (so that a stale document cannot pass unnoticed).
execute_process(COMMAND ${GENERATOR} --check ${DOCUMENT} RESULT_VARIABLE current
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT current EQUAL 0)
  message(FATAL_ERROR "docs/format.md is stale (${err}); regenerate it with "
                      "build/core/gavel_format_reference --update docs/format.md")
endif()
file(READ ${DOCUMENT} text)
string(REPLACE "| `energy_drop` | float64 | J |" "| `energy_drop` | float64 | kJ |" stale "${text}")
if(stale STREQUAL text)
  message(FATAL_ERROR "docs/format.md has no row for /catalog/energy_drop to alter")
endif()
file(WRITE ${SCRATCH} "${stale}")
execute_process(COMMAND ${GENERATOR} --check ${SCRATCH} RESULT_VARIABLE altered
                OUTPUT_QUIET ERROR_QUIET)
if(altered EQUAL 0)
  message(FATAL_ERROR "gavel_format_reference --check accepted an altered copy of docs/format.md")
endif()
message(STATUS "docs/format.md is current; an altered copy is refused (exit ${altered})")
