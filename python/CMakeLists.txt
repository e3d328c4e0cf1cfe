# The Python package `gavel` (docs/python.md): the compiled module gavel/_gavel over the project's
# own libraries (analysis estimators, the `gavel run` driver, the run-file lock) and the pure
# Python gavel/__init__.py and gavel/analysis.py, all placed in <build>/python/gavel so that
# PYTHONPATH=<build>/python makes `import gavel` work. Built by default when the interpreter's
# development files (python3-dev) and pybind11 (pybind11-dev) are found; not by default with
# sanitizers (ASan in an extension module needs the runtime preloaded into the interpreter) nor
# in a CUDA build (the module compiled by nvcc_wrapper is untested: -DGAVEL_BUILD_PYTHON=ON).
set(Python3_EXECUTABLE ${GAVEL_PYTHON})
if(CMAKE_VERSION VERSION_LESS 3.18) # no Development.Module component before CMake 3.18
  find_package(Python3 COMPONENTS Interpreter Development QUIET)
else()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
endif()
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(_gavel_python_default OFF)
if(Python3_FOUND AND pybind11_FOUND AND NOT GAVEL_SANITIZE AND NOT "CUDA" IN_LIST GAVEL_BACKENDS)
  set(_gavel_python_default ON)
endif()
option(GAVEL_BUILD_PYTHON "Build the Python package gavel (pybind11)" ${_gavel_python_default})
if(NOT GAVEL_BUILD_PYTHON)
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(STATUS "gavel: the Python package is not built (needs python3-dev and pybind11-dev)")
  else()
    message(STATUS "gavel: the Python package is not built (GAVEL_BUILD_PYTHON=OFF; the default "
                   "with GAVEL_SANITIZE or CUDA)")
  endif()
  return()
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(FATAL_ERROR "gavel: GAVEL_BUILD_PYTHON=ON needs Python 3 development files and pybind11 "
                      "(apt-get install python3-dev pybind11-dev)")
endif()
message(STATUS "gavel: Python package for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

# The module links the libraries statically, so they are compiled position independent.
set_target_properties(gavel_run gavel_config gavel_core gavel_analysis
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(_package_dir ${PROJECT_BINARY_DIR}/python/gavel)
pybind11_add_module(gavel_python_module NO_EXTRAS src/Module.cpp)
set_target_properties(gavel_python_module PROPERTIES OUTPUT_NAME _gavel
                      LIBRARY_OUTPUT_DIRECTORY ${_package_dir})
target_link_libraries(gavel_python_module PRIVATE gavel_run gavel_analysis)
target_include_directories(gavel_python_module PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(gavel_python_module gavel_version_header)
gavel_target_options(gavel_python_module KERNELS)

set(_package_sources gavel/__init__.py gavel/analysis.py)
foreach(_file ${_package_sources})
  configure_file(${_file} ${PROJECT_BINARY_DIR}/python/${_file} COPYONLY)
endforeach()

# `cmake --install`: <prefix>/<GAVEL_PYTHON_INSTALL_DIR>/gavel, a site-packages directory; the
# package alone with `cmake --install <build> --component python`.
set(GAVEL_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where `cmake --install` puts the Python package gavel, relative to the prefix")
install(TARGETS gavel_python_module LIBRARY DESTINATION ${GAVEL_PYTHON_INSTALL_DIR}/gavel
        COMPONENT python)
install(FILES ${_package_sources} DESTINATION ${GAVEL_PYTHON_INSTALL_DIR}/gavel COMPONENT python)

# Tests (ctest -R python): with pandas and h5py; ~15 s.
if(GAVEL_BUILD_TESTS)
  execute_process(COMMAND ${GAVEL_PYTHON} -c "import h5py, numpy, pandas, scipy" RESULT_VARIABLE _rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT _rc EQUAL 0)
    message(WARNING "gavel: no pandas, h5py, numpy or scipy for ${GAVEL_PYTHON}; the python.* tests are "
                    "not registered (apt-get install python3-pandas python3-h5py)")
    return()
  endif()
  set(_work ${PROJECT_BINARY_DIR}/tests/python)
  file(MAKE_DIRECTORY ${_work})
  set(_tools --gavel $<TARGET_FILE:gavel> --synthetic $<TARGET_FILE:gavel_synthetic_run>)
  # the estimators against scipy/numpy references and against `gavel analyze`
  add_test(NAME python.analysis
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_analysis.py ${_tools}
                   --work ${_work}/analysis)
  # gavel.run: progress, the same bits as `gavel run`, interruption and resume, bad input; its
  # run file is python.read's
  add_test(NAME python.run
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_run.py ${_tools}
                   --work ${_work}/run)
  set_tests_properties(python.run PROPERTIES FIXTURES_SETUP python_run)
  # gavel.open against h5py, snapshots, the writer's lock
  add_test(NAME python.read
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_read.py ${_tools}
                   --run-file ${_work}/run/run.h5 --work ${_work}/read)
  set_tests_properties(python.read PROPERTIES FIXTURES_REQUIRED python_run)
  # cmake --install --component python into a fresh prefix, imported from there
  add_test(NAME python.install
           COMMAND ${GAVEL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_install.py
                   --cmake ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR}
                   --site-packages ${GAVEL_PYTHON_INSTALL_DIR} --work ${_work}/install)
  file(MAKE_DIRECTORY ${_work}/install)
  set_tests_properties(python.analysis python.run python.read python.install PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OMP_NUM_THREADS=1"
                       TIMEOUT 300)
endif()
