# RAII wrapper over the HDF5 C API, shared by the run-file writer (host) and reader (analysis).
# Plain host C++: no Kokkos.
add_library(gavel_hdf5io Hdf5.cpp FileLock.cpp)
add_library(gavel::hdf5io ALIAS gavel_hdf5io)
target_include_directories(gavel_hdf5io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(gavel_hdf5io PUBLIC gavel::hdf5)
gavel_target_options(gavel_hdf5io)
