# Configuration of `gavel run`: TOML files, --set overrides, presets, validation.
# Plain host C++17: no Kokkos; toml11 stays private (Config.hpp does not include it).
add_library(gavel_config Config.cpp ConfigKeys.cpp Presets.cpp)
add_library(gavel::config ALIAS gavel_config)
target_include_directories(gavel_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gavel_config PUBLIC gavel_core PRIVATE toml11::toml11)
gavel_target_options(gavel_config)

# Prints (or, with --update FILE, rewrites) the generated key reference of docs/configuration.md.
add_executable(gavel_config_reference ConfigReferenceMain.cpp)
target_link_libraries(gavel_config_reference PRIVATE gavel_config)
gavel_target_options(gavel_config_reference)
