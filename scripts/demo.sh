#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: installs what is missing, builds gavel, runs the
# `demo` preset (a small dense sample under biaxial loading with kinetic-energy-gated driving),
# then analyses the run file and draws the figures.
#   out/demo.h5        the run file (docs/format.md)
#   out/demo-report.md the statistics (Table II-like)
#   out/figures/       PNG figures in the manner of the paper
# Usage: scripts/demo.sh [extra `gavel run` arguments, e.g. --set loading.until_strain=0.005]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
"$here/install-system-deps.sh"
"$here/build.sh" "$root/build" -DGAVEL_BUILD_TESTS=OFF -DGAVEL_BUILD_BENCH=OFF
mkdir -p "$root/out"
gavel="$root/build/app/gavel"
"$gavel" run demo --out "$root/out/demo.h5" --overwrite "$@"
"$gavel" analyze "$root/out/demo.h5" --format md --out "$root/out/demo-report.md" --overwrite || true
"$gavel" plot "$root/out/demo.h5" --out "$root/out/figures" || echo "gavel demo: some figures need more events than this run has (messages above); the others are in out/figures/"
echo "gavel demo: run file out/demo.h5, report out/demo-report.md, figures out/figures/"
