# The direction of the layers (ARCHITECTURE.md): core/ is the leaf (it includes nothing of
# host/, analysis/, kernels/ or app/), analysis/ includes nothing of host/, kernels/ or app/,
# host/ and kernels/ nothing of analysis/ or app/, kernels/ nothing of host/; bench/ nothing of
# tests/ or app/. Only app/ (the gavel executable) includes both host/ and analysis/. Run by CTest as layers.direction
# (tests/CMakeLists.txt): before the tree is checked, the check must find one planted violation
# of each rule in a scratch tree, so that it can fail.
#   cmake -DSOURCE_DIR=<repository root> -DSCRATCH=<scratch folder> -P tests/check_layers.cmake

# layer: the folders it may not include from
set(_forbidden_core host analysis kernels app)
set(_forbidden_analysis host kernels app)
set(_forbidden_host analysis app)
set(_forbidden_kernels host analysis app)
set(_forbidden_bench tests app)

# Sets ${out} to the "file: line" of every #include in `root` that breaks a rule.
function(gavel_layer_violations root out)
  set(_found)
  foreach(_layer core analysis host kernels bench)
    file(GLOB_RECURSE _files ${root}/${_layer}/*.cpp ${root}/${_layer}/*.hpp ${root}/${_layer}/*.h)
    foreach(_file ${_files})
      file(RELATIVE_PATH _rel ${root} ${_file})
      file(STRINGS ${_file} _includes REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]")
      foreach(_line ${_includes})
        foreach(_target ${_forbidden_${_layer}})
          if(_line MATCHES "#[ \t]*include[ \t]*[\"<]${_target}/")
            list(APPEND _found "${_rel}: ${_line}")
          endif()
        endforeach()
      endforeach()
    endforeach()
  endforeach()
  set(${out} "${_found}" PARENT_SCOPE)
endfunction()

# the check against planted violations, one per rule
file(REMOVE_RECURSE ${SCRATCH})
set(_planted core:host core:analysis core:kernels analysis:host analysis:kernels host:analysis
             host:app kernels:host kernels:analysis bench:tests bench:app)
foreach(_rule ${_planted})
  string(REPLACE ":" ";" _pair ${_rule})
  list(GET _pair 0 _from)
  list(GET _pair 1 _to)
  file(WRITE ${SCRATCH}/${_from}/Planted_${_to}.hpp "#pragma once\n#include \"${_to}/X.hpp\"\n")
endforeach()
file(WRITE ${SCRATCH}/app/Allowed.cpp "#include \"host/X.hpp\"\n#include \"analysis/X.hpp\"\n")
gavel_layer_violations(${SCRATCH} _caught)
list(LENGTH _caught _ncaught)
list(LENGTH _planted _nplanted)
if(NOT _ncaught EQUAL _nplanted)
  string(REPLACE ";" "\n  " _list "${_caught}")
  message(FATAL_ERROR "check_layers: found ${_ncaught} of the ${_nplanted} planted violations "
                      "in ${SCRATCH}:\n  ${_list}")
endif()
file(REMOVE_RECURSE ${SCRATCH})

gavel_layer_violations(${SOURCE_DIR} _violations)
if(_violations)
  list(LENGTH _violations _n)
  string(REPLACE ";" "\n  " _list "${_violations}")
  message(FATAL_ERROR "check_layers: ${_n} includes go against the layers (ARCHITECTURE.md):\n"
                      "  ${_list}")
endif()
message(STATUS "check_layers: core/, kernels/, host/, analysis/ and bench/ include only downwards; "
               "the ${_nplanted} planted violations were found")
