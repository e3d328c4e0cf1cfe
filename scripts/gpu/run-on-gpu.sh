#!/usr/bin/env bash
# Run ON the GPU machine, in a copy of the working tree that carries .carry/ (made on the CPU
# machine by scripts/gpu/prepare-carry.sh). In one go, needing no network:
#   1. records the machine: card (nvidia-smi -L), cmake, nvcc, g++, glibc, cores
#   2. unpacks .carry/: the Kokkos 3.4.01 source, Debian's header-only packages (and Debian's
#      HDF5 if the machine has no HDF5 development files) into build-gpu/, never into /
#   3. builds Kokkos 3.4.01 Serial+Cuda with the patches in cmake/kokkos-patches/ (build-kokkos.sh)
#   4. builds and runs scripts/gpu/smoke (a few Kokkos constructs checked against closed forms)
#   5. configures gavel against that Kokkos with nvcc_wrapper, builds it, runs ctest
# Every step logs to $OUT (or build-gpu/logs without it), written as it goes, so a run cut off by
# the time limit still returns what it did. Prints a short summary; exits non-zero if a step failed.
#
# Usage: bash scripts/gpu/run-on-gpu.sh [--skip-project] [--ctest-args "ARGS"]
# Environment: GAVEL_CUDA_ARCH (default sm_90), GAVEL_JOBS (default nproc), CXX (host compiler,
#   default g++), GAVEL_GPU_HDF5=system|carried (default: system when its headers are found),
#   GAVEL_GPU_CMAKE_ARGS (extra arguments for the project's configure), GAVEL_CTEST_JOBS (default 4:
#   test processes sharing the one GPU).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"

skip_project=0
ctest_args=""
while [ $# -gt 0 ]; do
  case "$1" in
    --skip-project) skip_project=1; shift ;;
    --ctest-args) ctest_args=$2; shift 2 ;;
    *) echo "run-on-gpu.sh: unknown argument '$1' (expected --skip-project, --ctest-args \"ARGS\")" >&2; exit 2 ;;
  esac
done

arch=${GAVEL_CUDA_ARCH:-sm_90}
jobs=${GAVEL_JOBS:-$(nproc)}
export CXX=${CXX:-g++}
work="$root/build-gpu"
logs=${OUT:-$work/logs}
mkdir -p "$work" "$logs"
summary="$logs/summary.txt"
: > "$summary"
failed=0
t_start=$(date +%s)

note() { echo "$*" | tee -a "$summary"; }
# step NAME COMMAND...: runs COMMAND with its output in $logs/NAME.log; on failure prints the tail.
# (A step called left of || or in an if runs with set -e ignored: the functions below return
# their failures explicitly.)
step() {
  local name=$1; shift
  local t0 rc
  t0=$(date +%s)
  set +e
  ( set -e; "$@" ) > "$logs/$name.log" 2>&1
  rc=$?
  set -e
  if [ "$rc" -eq 0 ]; then
    note "gavel-gpu: [ok]   $name ($(( $(date +%s) - t0 )) s)"
  else
    note "gavel-gpu: [FAIL] $name (exit $rc after $(( $(date +%s) - t0 )) s); last lines of $name.log:"
    tail -n 40 "$logs/$name.log" | sed 's/^/    /'
    failed=1
  fi
  return "$rc"
}
finish() {
  note "gavel-gpu: finished in $(( $(date +%s) - t_start )) s; $([ "$failed" -eq 0 ] && echo 'all steps ok' || echo 'SOME STEPS FAILED'); logs in $logs"
  exit "$failed"
}

# --- 1. the machine ------------------------------------------------------------------------
if ! command -v nvcc >/dev/null 2>&1; then
  for d in "${CUDA_HOME:-}" "${CUDA_PATH:-}" /usr/local/cuda; do
    if [ -n "$d" ] && [ -x "$d/bin/nvcc" ]; then export PATH="$d/bin:$PATH"; break; fi
  done
fi
{
  echo "== card";   nvidia-smi -L 2>&1 || echo "nvidia-smi failed"
  echo "== cmake";  cmake --version 2>&1 | sed -n 1p
  echo "== nvcc";   { nvcc --version 2>&1 || echo "nvcc not found (PATH=$PATH)"; } | tail -n2
  echo "== $CXX";   "$CXX" --version 2>&1 | sed -n 1p
  echo "== glibc";  ldd --version 2>&1 | sed -n 1p
  echo "== cores";  nproc
  echo "== os";     grep PRETTY_NAME /etc/os-release 2>/dev/null || uname -a
  echo "== tree";   sed -n 1,2p .carry/MANIFEST 2>/dev/null || echo "no .carry/MANIFEST"
} | tee "$logs/environment.txt"
nvidia-smi > "$logs/nvidia-smi.txt" 2>&1 || true

missing=()
command -v nvcc >/dev/null 2>&1 || missing+=("nvcc (looked on PATH, \$CUDA_HOME/bin, /usr/local/cuda/bin)")
command -v cmake >/dev/null 2>&1 || missing+=("cmake")
command -v "$CXX" >/dev/null 2>&1 || missing+=("host compiler '$CXX' (CXX)")
[ -f .carry/MANIFEST ] || missing+=(".carry/ (run scripts/gpu/prepare-carry.sh on the CPU machine and pass .carry as a carry path)")
if [ ${#missing[@]} -gt 0 ]; then
  for m in "${missing[@]}"; do note "gavel-gpu: missing: $m"; done
  failed=1; finish
fi

# --- 2. unpack .carry -------------------------------------------------------------------------
export GAVEL_CACHE="$work/cache"
deps="$work/deps"
use_hdf5=${GAVEL_GPU_HDF5:-}
if [ -z "$use_hdf5" ]; then
  if [ -f /usr/include/hdf5/serial/hdf5.h ] || [ -f /usr/include/hdf5.h ]; then use_hdf5=system; else use_hdf5=carried; fi
fi
unpack() {
  (cd .carry && grep -v '^#' MANIFEST | sha256sum --check --quiet) || { echo "run-on-gpu.sh: .carry/ does not match its MANIFEST" >&2; return 1; }
  rm -rf "$GAVEL_CACHE/src" "$deps" || return 1
  mkdir -p "$GAVEL_CACHE/src" "$deps" || return 1
  tar -xzf .carry/kokkos-*.tar.gz -C "$GAVEL_CACHE/src" || return 1
  ls "$GAVEL_CACHE"/src/kokkos-*/.complete || return 1
  local deb
  for deb in .carry/debs/*.deb; do
    case "$(basename "$deb")" in
      libhdf5*|libsz2*|libaec0*) [ "$use_hdf5" = carried ] || continue ;;
    esac
    echo "dpkg -x $deb"
    dpkg -x "$deb" "$deps" || { echo "run-on-gpu.sh: dpkg -x $deb failed" >&2; return 1; }
  done
}
step unpack-carry unpack || finish
note "gavel-gpu: HDF5 from the $use_hdf5 packages"

# --- 3. Kokkos --------------------------------------------------------------------------------
kokkos_build() {
  # build-kokkos.sh prints the install prefix on its last line of stdout, everything else on stderr.
  GAVEL_JOBS="$jobs" bash scripts/build-kokkos.sh --backend cuda --cuda-arch "$arch" > "$work/kokkos-prefix.txt" || return 1
  cat "$work/kokkos-prefix.txt"
}
step kokkos-build kokkos_build || finish
kokkos=$(tail -n1 "$work/kokkos-prefix.txt")
[ -x "$kokkos/bin/nvcc_wrapper" ] || { note "gavel-gpu: no nvcc_wrapper in '$kokkos' (from build-kokkos.sh)"; failed=1; finish; }
note "gavel-gpu: Kokkos in $kokkos"

cuda_cmake=(-DCMAKE_BUILD_TYPE=Release -DKokkos_ROOT="$kokkos"
            -DCMAKE_CXX_COMPILER="$kokkos/bin/nvcc_wrapper" -DCMAKE_CXX_FLAGS="-arch=$arch"
            -DCMAKE_PROJECT_INCLUDE="$root/scripts/gpu/cuda-toolkit-first.cmake")

# --- 4. smoke test ----------------------------------------------------------------------------
rm -rf "$work/smoke"
if step smoke-configure cmake -S scripts/gpu/smoke -B "$work/smoke" "${cuda_cmake[@]}" &&
   step smoke-build cmake --build "$work/smoke" -j "$jobs" &&
   step smoke-run "$work/smoke/kokkos_smoke"; then
  grep -E "^kokkos_smoke|  (parallel|Team|  last)|Device Id|CUDA_VERSION|Kokkos::Cuda\[" "$logs/smoke-run.log" | sed -n 1,20p
fi

# --- 5. gavel ---------------------------------------------------------------------------------
if [ "$skip_project" -eq 1 ]; then finish; fi
project_cmake=("${cuda_cmake[@]}" -DGAVEL_BUILD_KOKKOS=OFF -DCMAKE_PREFIX_PATH="$deps/usr")
if [ "$use_hdf5" = carried ]; then
  project_cmake+=(-DHDF5_ROOT="$deps/usr/lib/x86_64-linux-gnu/hdf5/serial")
  export LD_LIBRARY_PATH="$deps/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
fi
# shellcheck disable=SC2206
project_cmake+=(${GAVEL_GPU_CMAKE_ARGS:-})
rm -rf "$work/project"
step project-configure cmake -S . -B "$work/project" "${project_cmake[@]}" || finish
cp "$work/project/CMakeCache.txt" "$logs/project-CMakeCache.txt" 2>/dev/null || true
grep -E "^-- gavel:" "$logs/project-configure.log" | sed 's/^/    /' || true
step project-build cmake --build "$work/project" -j "$jobs" || finish
# catch_discover_tests lists each test binary's cases after linking; a binary that cannot start
# Kokkos there registers no tests without failing the build, so say how many each one has.
ctest --test-dir "$work/project" -N > "$logs/ctest-list.log" 2>&1 || true
note "gavel-gpu: $(grep -c '^ *Test *#' "$logs/ctest-list.log" || true) tests registered (list in ctest-list.log)"
# shellcheck disable=SC2086
step ctest ctest --test-dir "$work/project" --output-on-failure --no-tests=error --timeout 300 -j "${GAVEL_CTEST_JOBS:-4}" \
  --output-junit "$logs/ctest-junit.xml" $ctest_args || true
cp "$work/project/Testing/Temporary/LastTest.log" "$logs/ctest-LastTest.log" 2>/dev/null || true
grep -E "tests passed|tests failed|Total Test time|^ *[0-9]+ - .*\((Failed|Timeout|SEGFAULT|Subprocess|Not Run|Exception)" "$logs/ctest.log" \
  | sed 's/^/    /' | tee -a "$summary" || true
finish
