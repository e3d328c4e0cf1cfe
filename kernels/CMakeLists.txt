# Device kernels: header-only, templated on the execution/memory space.
add_library(gavel_kernels INTERFACE)
add_library(gavel::kernels ALIAS gavel_kernels)
target_include_directories(gavel_kernels INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_kernels INTERFACE Kokkos::kokkos)
