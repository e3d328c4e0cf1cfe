#!/usr/bin/env bash
# Builds Kokkos 3.4.01 from Debian's `trilinos` source package (packages/kokkos) into a cache
# outside the clone, keyed by Kokkos version, backend set and compiler, and prints the install
# prefix on its last line of stdout. Reuses a finished install when present; rebuilds when absent.
#
# Usage: scripts/build-kokkos.sh [--backend openmp|cuda] [--cuda-arch sm_90]
#   openmp (default): Serial + OpenMP host backends.
#   cuda:             Serial + Cuda (see docs/gpu.md), with the patches in cmake/kokkos-patches/,
#                     nvcc_wrapper around CXX as the host compiler, lambda support, and the
#                     architecture given explicitly (-arch in CMAKE_CXX_FLAGS plus the matching
#                     Kokkos_ARCH_* option). nvcc is taken from PATH, $CUDA_HOME/bin or
#                     /usr/local/cuda/bin. Needs no GPU: builds on a CPU-only machine.
# Environment: GAVEL_CACHE (cache root), CXX (host compiler), GAVEL_JOBS (build parallelism).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/gavel-env.sh"

backend=openmp
cuda_arch=sm_90
while [ $# -gt 0 ]; do
  case "$1" in
    --backend) backend=$2; shift 2 ;;
    --cuda-arch) cuda_arch=$2; shift 2 ;;
    *) echo "build-kokkos.sh: unknown argument '$1' (expected --backend openmp|cuda, --cuda-arch sm_XY)" >&2; exit 2 ;;
  esac
done
case "$backend" in openmp|cuda) ;; *) echo "build-kokkos.sh: --backend must be openmp or cuda, got '$backend'" >&2; exit 2 ;; esac

cxx=${CXX:-c++}
cxx_id=$("$cxx" -dumpfullversion -dumpversion 2>/dev/null | head -n1)
cxx_tag="$(basename "$cxx")-${cxx_id}"
patch_tag=""
if [ "$backend" = cuda ]; then
  # Kokkos 3.4.01's option for each architecture nvcc 13 still accepts (HOPPER90 comes from
  # cmake/kokkos-patches/0003-hopper90-arch.patch).
  case "$cuda_arch" in
    sm_75) kokkos_arch=TURING75 ;;
    sm_80) kokkos_arch=AMPERE80 ;;
    sm_86) kokkos_arch=AMPERE86 ;;
    sm_90) kokkos_arch=HOPPER90 ;;
    *) echo "build-kokkos.sh: --cuda-arch must be one of sm_75, sm_80, sm_86, sm_90, got '$cuda_arch'" >&2; exit 2 ;;
  esac
  if ! command -v nvcc >/dev/null 2>&1; then
    for d in "${CUDA_HOME:-}" "${CUDA_PATH:-}" /usr/local/cuda; do
      if [ -n "$d" ] && [ -x "$d/bin/nvcc" ]; then export PATH="$d/bin:$PATH"; break; fi
    done
  fi
  if ! command -v nvcc >/dev/null 2>&1; then
    echo "build-kokkos.sh: --backend cuda needs nvcc: not on PATH, nor in \$CUDA_HOME/bin, \$CUDA_PATH/bin or /usr/local/cuda/bin" >&2
    exit 1
  fi
  nvcc_version=$(nvcc --version | sed -nE 's/.*release ([0-9]+\.[0-9]+).*/\1/p')
  patches=("$here"/../cmake/kokkos-patches/*.patch)
  if [ ! -f "${patches[0]}" ]; then
    echo "build-kokkos.sh: no patches in $here/../cmake/kokkos-patches/ (expected the three Kokkos 3.4.01 CUDA patches)" >&2
    exit 1
  fi
  patch_tag="-nvcc${nvcc_version}-$(cat "${patches[@]}" | sha1sum | cut -c1-8)-${cuda_arch}"
fi
prefix="$GAVEL_CACHE/kokkos-${GAVEL_KOKKOS_VERSION}-${backend}-${cxx_tag}${patch_tag}"

if [ -f "$prefix/.complete" ]; then
  echo "gavel: using cached Kokkos in $prefix" >&2
  echo "$prefix"; exit 0
fi

mkdir -p "$GAVEL_CACHE"
src="$GAVEL_CACHE/src/kokkos-${GAVEL_KOKKOS_VERSION}"
# Two builds at once (openmp and cuda side by side) share the source and the cache: the source
# is fetched under one lock, and a prefix is built under its own, so neither removes a tree the
# other is reading. A build that waited for the lock finds the other's result complete.
exec 8>"$GAVEL_CACHE/.src-kokkos-${GAVEL_KOKKOS_VERSION}.lock"
flock 8
if [ ! -f "$src/.complete" ]; then
  work=$(mktemp -d "$GAVEL_CACHE/download.XXXXXX")
  trap 'rm -rf "$work"' EXIT
  echo "gavel: fetching Debian's trilinos source package for Kokkos ${GAVEL_KOKKOS_VERSION}" >&2
  if ! (cd "$work" && apt-get source --download-only trilinos >&2); then
    echo "gavel: 'apt-get source trilinos' failed; run scripts/install-system-deps.sh as root first (it adds deb-src entries)" >&2
    exit 1
  fi
  tarball=$(ls "$work"/trilinos_*.orig.tar.* | head -n1)
  tar -xf "$tarball" -C "$work" --wildcards '*/packages/kokkos/*'
  kokkos_dir=$(ls -d "$work"/*/packages/kokkos)
  version=$(grep -E 'tag: *3\.' "$kokkos_dir/master_history.txt" | tail -n1 | awk '{print $2}')
  if [ "$version" != "$GAVEL_KOKKOS_VERSION" ]; then
    echo "gavel: trilinos ships Kokkos '$version', expected ${GAVEL_KOKKOS_VERSION}" >&2; exit 1
  fi
  rm -rf "$src"; mkdir -p "$(dirname "$src")"
  mv "$kokkos_dir" "$src"
  touch "$src/.complete"
  rm -rf "$work"; trap - EXIT
fi
flock -u 8
exec 9>"$prefix.lock"
flock 9
if [ -f "$prefix/.complete" ]; then
  echo "gavel: using cached Kokkos in $prefix (built by another process meanwhile)" >&2
  echo "$prefix"; exit 0
fi

build=$(mktemp -d "$GAVEL_CACHE/build.XXXXXX")
trap 'rm -rf "$build"' EXIT
srcdir="$src"
options=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_STANDARD=17 -DCMAKE_CXX_EXTENSIONS=OFF
         -DBUILD_SHARED_LIBS=OFF -DCMAKE_POSITION_INDEPENDENT_CODE=ON
         -DKokkos_ENABLE_SERIAL=ON -DKokkos_ENABLE_TESTS=OFF -DKokkos_ENABLE_EXAMPLES=OFF)
if [ "$backend" = openmp ]; then
  options+=(-DKokkos_ENABLE_OPENMP=ON -DCMAKE_CXX_COMPILER="$cxx")
else
  # CUDA: patched copy of the source, nvcc_wrapper as the compiler, explicit architecture.
  srcdir="$build/src"; cp -r "$src" "$srcdir"
  for p in "${patches[@]}"; do
    if ! patch -d "$srcdir" -p1 --forward --quiet < "$p" >&2; then
      echo "build-kokkos.sh: patch $(basename "$p") does not apply to Kokkos ${GAVEL_KOKKOS_VERSION} in $src" >&2
      exit 1
    fi
  done
  command -v "$cxx" >/dev/null 2>&1 || { echo "build-kokkos.sh: host compiler '$cxx' (CXX) not found" >&2; exit 1; }
  export NVCC_WRAPPER_DEFAULT_COMPILER="$cxx"
  echo "gavel: nvcc $(command -v nvcc) (CUDA ${nvcc_version}), host compiler $cxx ${cxx_id}, Kokkos_ARCH_${kokkos_arch}" >&2
  options+=(-DKokkos_ENABLE_CUDA=ON -DKokkos_ENABLE_CUDA_LAMBDA=ON -DKokkos_ARCH_${kokkos_arch}=ON
            -DCMAKE_CXX_COMPILER="$srcdir/bin/nvcc_wrapper" -DCMAKE_CXX_FLAGS="-arch=${cuda_arch}")
fi
echo "gavel: building Kokkos ${GAVEL_KOKKOS_VERSION} ($backend) into $prefix" >&2
cmake -S "$srcdir" -B "$build/b" -DCMAKE_INSTALL_PREFIX="$prefix.partial" "${options[@]}" >&2
cmake --build "$build/b" -j "${GAVEL_JOBS:-$(nproc)}" >&2
rm -rf "$prefix.partial"
cmake --install "$build/b" >&2
if [ "$backend" = cuda ]; then cp "$srcdir/bin/nvcc_wrapper" "$prefix.partial/bin/" 2>/dev/null || true; fi
rm -rf "$prefix"; mv "$prefix.partial" "$prefix"
touch "$prefix/.complete"
echo "$prefix"
