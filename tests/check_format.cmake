# Fails when a C++ source of the project differs from what clang-format makes of it with the
# repository's .clang-format, or nests namespaces in the pre-C++17 form. Run by CTest as style.clang_format (tests/CMakeLists.txt).
#   cmake -DCLANG_FORMAT=<program> -DSOURCE_DIR=<repository root> -P tests/check_format.cmake
set(_files)
foreach(_dir core kernels host analysis app tests bench scripts python)
  file(GLOB_RECURSE _found ${SOURCE_DIR}/${_dir}/*.cpp ${SOURCE_DIR}/${_dir}/*.hpp ${SOURCE_DIR}/${_dir}/*.h)
  list(APPEND _files ${_found})
endforeach()
list(LENGTH _files _count)
if(_count EQUAL 0)
  message(FATAL_ERROR "check_format: no sources found under ${SOURCE_DIR}")
endif()
set(_bad)
foreach(_file ${_files})
  execute_process(COMMAND ${CLANG_FORMAT} --style=file --dry-run -Werror ${_file}
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT _rc EQUAL 0)
    file(RELATIVE_PATH _rel ${SOURCE_DIR} ${_file})
    list(APPEND _bad ${_rel})
  endif()
  # the dialect of CONTRIBUTING.md: nested namespaces in the C++17 form (namespace a::b {), not
  # as two adjacent blocks, which clang-format does not rewrite
  file(READ ${_file} _text)
  if(_text MATCHES "(^|\n)namespace [A-Za-z_][A-Za-z_0-9:]* {\nnamespace [A-Za-z_][A-Za-z_0-9:]* {")
    file(RELATIVE_PATH _rel ${SOURCE_DIR} ${_file})
    list(APPEND _bad "${_rel} (namespace a { namespace b {: write namespace a::b {)")
  endif()
endforeach()
if(_bad)
  list(LENGTH _bad _nbad)
  string(REPLACE ";" "\n  " _list "${_bad}")
  message(FATAL_ERROR "check_format: ${_nbad} of ${_count} files differ from clang-format's output "
                      "(fix with: clang-format -i <file>):\n  ${_list}")
endif()
message(STATUS "check_format: all ${_count} files follow .clang-format")
