# Installs the build tree BUILD_DIR into WORK_DIR/prefix, as the README says
#   cmake --install <build> --prefix <prefix>
# then configures, builds and runs CONSUMER_DIR against it with CMAKE_PREFIX_PATH=<prefix> only,
# and runs the installed gavel. Fails naming the step that failed.
set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/consumer-build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(step name)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "install.consumer: ${name}: status ${rc}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install.consumer: ${name} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# what the package promises (README): its config files, the exported targets, headers,
# libraries, the executable
foreach(file ${LIBDIR}/cmake/gavel/gavelConfig.cmake ${LIBDIR}/cmake/gavel/gavelConfigVersion.cmake
             ${LIBDIR}/cmake/gavel/gavelTargets.cmake ${LIBDIR}/libgavel_analysis.a
             ${LIBDIR}/libgavel_core.a include/gavel/analysis/PowerLawFit.hpp
             include/gavel/core/Hdf5.hpp include/gavel/core/Error.hpp
             include/gavel/core/RunFileSchema.hpp bin/gavel)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "install.consumer: ${prefix}/${file} was not installed")
  endif()
endforeach()

# the consumer sees the prefix and the system, never this source or build tree
step("configure the consumer"
     ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${consumer_build} -G ${GENERATOR}
     -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
     -DCMAKE_C_COMPILER=${C_COMPILER} -DCMAKE_PREFIX_PATH=${prefix}
     -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DGAVEL_EXPECTED_VERSION=${VERSION})
string(FIND "${step_output}" "gavel ${VERSION} from ${prefix}/" at)
if(at LESS 0)
  message(FATAL_ERROR "install.consumer: the consumer did not find gavel ${VERSION} in ${prefix}:\n"
                      "${step_output}")
endif()
step("build the consumer" ${CMAKE_COMMAND} --build ${consumer_build})
step("run the consumer" ${consumer_build}/consumer ${WORK_DIR}/consumer.h5)
message(STATUS "${step_output}")
if(NOT step_output MATCHES "consumer: ok")
  message(FATAL_ERROR "install.consumer: the consumer did not print 'consumer: ok'")
endif()

step("the installed gavel --version" ${prefix}/bin/gavel --version)
if(NOT step_output MATCHES "gavel ${VERSION}")
  message(FATAL_ERROR "install.consumer: ${prefix}/bin/gavel --version printed '${step_output}'")
endif()
step("the installed gavel presets" ${prefix}/bin/gavel presets)
if(NOT step_output MATCHES "D2kSc5")
  message(FATAL_ERROR "install.consumer: ${prefix}/bin/gavel presets lists no D2kSc5")
endif()
message(STATUS "install.consumer: installed, found, linked and run from ${prefix}")
