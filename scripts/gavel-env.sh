# Shared by the setup scripts: where dependency builds are cached, outside the clone.
# Source this file; it defines no commands, only variables.
#   GAVEL_CACHE   root of the dependency cache (default: $XDG_CACHE_HOME/gavel or ~/.cache/gavel)
: "${GAVEL_CACHE:=${XDG_CACHE_HOME:-$HOME/.cache}/gavel}"
export GAVEL_CACHE
GAVEL_KOKKOS_VERSION=3.4.01
