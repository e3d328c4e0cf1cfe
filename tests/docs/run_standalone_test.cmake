# docs.standalone: the self-test (planted faults must be found) and then the check of the tree.
execute_process(COMMAND ${PYTHON} ${SCRIPT} --self-test RESULT_VARIABLE self_test)
if(NOT self_test EQUAL 0)
  message(FATAL_ERROR "standalone_test.py --self-test failed: the check misses a planted fault")
endif()
execute_process(COMMAND ${PYTHON} ${SCRIPT} ${SOURCE_DIR} RESULT_VARIABLE tree)
if(NOT tree EQUAL 0)
  message(FATAL_ERROR "the tree references something outside the repository or a missing "
                      "section (listed above)")
endif()
