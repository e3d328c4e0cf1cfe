# The C++ package: `cmake --install <build> --prefix P` puts the analysis library, the core
# library it reads run files with (error type, HDF5 wrapper, file locks, run-file schema), their headers and the gavel executable under P, with a CMake
# package config, so that another project links the analysis library with
#   find_package(gavel 0.1 REQUIRED)   # CMAKE_PREFIX_PATH=P
#   target_link_libraries(app PRIVATE gavel::analysis)
# Exported targets: gavel::analysis, gavel::core, gavel::hdf5 (the HDF5 C library as found
# here) and the executable gavel::gavel. Headers go to P/include/gavel and are included as in
# this tree: #include "analysis/PowerLawFit.hpp". tests/install/ checks all of this.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GAVEL_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/gavel)

set_target_properties(gavel_analysis PROPERTIES EXPORT_NAME analysis)
set_target_properties(gavel_core PROPERTIES EXPORT_NAME core)
set_target_properties(gavel_hdf5_dep PROPERTIES EXPORT_NAME hdf5)
set_target_properties(gavel PROPERTIES EXPORT_NAME gavel)
# A sanitizer build's objects call the sanitizer runtimes: whatever links them needs the same
# -fsanitize at its link step.
if(GAVEL_SANITIZE)
  foreach(_target gavel_analysis gavel_core)
    target_link_options(${_target} INTERFACE $<INSTALL_INTERFACE:-fsanitize=${GAVEL_SANITIZE}>)
  endforeach()
endif()

install(TARGETS gavel_analysis gavel_core gavel_hdf5_dep gavel
        EXPORT gavelTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gavel)
file(GLOB _analysis_headers ${PROJECT_SOURCE_DIR}/analysis/*.hpp)
install(FILES ${_analysis_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gavel/analysis)
file(GLOB _core_headers ${PROJECT_SOURCE_DIR}/core/*.hpp)
install(FILES ${_core_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gavel/core)

install(EXPORT gavelTargets NAMESPACE gavel:: DESTINATION ${GAVEL_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/gavelConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/gavelConfig.cmake
                              INSTALL_DESTINATION ${GAVEL_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the interface, so only the same 0.minor is compatible
write_basic_package_version_file(${PROJECT_BINARY_DIR}/gavelConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/gavelConfig.cmake ${PROJECT_BINARY_DIR}/gavelConfigVersion.cmake
        DESTINATION ${GAVEL_INSTALL_CMAKEDIR})
