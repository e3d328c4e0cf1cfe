# meta.version: the version lives in CMakeLists.txt (project(gavel VERSION ...)); CITATION.cff and
# the newest release heading of CHANGELOG.md repeat it (CHANGELOG.md, "Versions and tags").
#   cmake -DVERSION=X.Y.Z -DSOURCE_DIR=... -P check_version.cmake
file(READ ${SOURCE_DIR}/CITATION.cff _citation)
if(NOT _citation MATCHES "\nversion: ([^\n]+)\n")
  message(FATAL_ERROR "CITATION.cff has no 'version:' line")
endif()
if(NOT CMAKE_MATCH_1 STREQUAL VERSION)
  message(FATAL_ERROR "CITATION.cff says version ${CMAKE_MATCH_1}, CMakeLists.txt ${VERSION}")
endif()
file(READ ${SOURCE_DIR}/CHANGELOG.md _changelog)
if(NOT _changelog MATCHES "\n## \\[([0-9]+\\.[0-9]+\\.[0-9]+)\\]")
  message(FATAL_ERROR "CHANGELOG.md has no release heading '## [X.Y.Z]'")
endif()
if(NOT CMAKE_MATCH_1 STREQUAL VERSION)
  message(FATAL_ERROR "CHANGELOG.md's newest release is ${CMAKE_MATCH_1}, CMakeLists.txt says ${VERSION}")
endif()
message(STATUS "version ${VERSION} in CMakeLists.txt, CITATION.cff and CHANGELOG.md")
