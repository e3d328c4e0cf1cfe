#!/usr/bin/env bash
# Configures and builds gavel into a build directory (dependencies: scripts/install-system-deps.sh;
# Kokkos is found or built into the cache by CMake itself).
# Usage: scripts/build.sh [BUILD_DIR] [extra cmake arguments...]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build=${1:-$root/build}
shift || true
jobs=${GAVEL_JOBS:-$(nproc)}
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j "$jobs"
