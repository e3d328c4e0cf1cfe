# Fault injection: kills at seeded times with resume, a full disk, two writers,
# damaged checkpoints, outputs that would overwrite their input, bad command-line values. Each
# case runs `gavel run ci` to a small strain on Serial; tests/faults/faults.py says what each
# checks. They need Python with h5py (like tests/regression).
if(NOT GAVEL_PYTHON)
  return()
endif()
execute_process(COMMAND ${GAVEL_PYTHON} -c "import h5py, numpy" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
if(NOT _rc EQUAL 0)
  message(WARNING "gavel: no Python with h5py and numpy; the fault-injection tests are not registered")
  return()
endif()
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(_script ${CMAKE_CURRENT_SOURCE_DIR}/faults.py)
add_test(NAME faults.reference COMMAND ${GAVEL_PYTHON} ${_script} $<TARGET_FILE:gavel> ${_work} reference)
set_tests_properties(faults.reference PROPERTIES FIXTURES_SETUP faults_reference TIMEOUT 600)
foreach(_case outputs locking kills disk corrupt inputs backup)
  add_test(NAME faults.${_case} COMMAND ${GAVEL_PYTHON} ${_script} $<TARGET_FILE:gavel> ${_work} ${_case})
  set_tests_properties(faults.${_case} PROPERTIES FIXTURES_REQUIRED faults_reference TIMEOUT 900)
endforeach()
