#!/usr/bin/env bash
# Run on the CPU machine, from anywhere in the clone: fills the ignored folder .carry/ with what
# the GPU machine (no network) needs to build gavel with CUDA, and prints its size. Pass
# `.carry` as a carry path of the device call (see docs/gpu.md); scripts/gpu/run-on-gpu.sh
# uses it there.
#
#   .carry/kokkos-3.4.01.tar.gz   Kokkos 3.4.01 source as scripts/build-kokkos.sh caches it
#                                 (unpatched; the patches travel as tracked files)
#   .carry/debs/*.deb             Debian 12 packages, unpacked there with `dpkg -x` into a scratch
#                                 prefix, never into /: header-only Eigen 3, Catch2 2.13, CLI11,
#                                 toml11, and fmt; HDF5 (runtime + dev) as a fallback for a GPU
#                                 machine without its own HDF5 development files
#   .carry/bench/*.bin            the benchmark's cached jammed tiles (gavel-bench --cache), if any
#   .carry/MANIFEST               sha256 of every file, plus where each came from
#
# Usage: scripts/gpu/prepare-carry.sh [--no-hdf5]
# Needs: the Kokkos source in the cache (scripts/build-kokkos.sh fetches it), apt-get (Debian's
# package lists; run `apt-get update` once if downloads fail).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
source "$root/scripts/gavel-env.sh"

with_hdf5=1
for arg in "$@"; do
  case "$arg" in
    --no-hdf5) with_hdf5=0 ;;
    *) echo "prepare-carry.sh: unknown argument '$arg' (expected --no-hdf5)" >&2; exit 2 ;;
  esac
done

limit_mib=48   # the device call carries 64 MiB in all, tracked tree included
carry="$root/.carry"
if ! git -C "$root" check-ignore -q .carry/x; then
  echo "prepare-carry.sh: .carry/ is not ignored by git in $root (expected '/.carry/' in .gitignore)" >&2
  exit 1
fi
for tool in apt-get dpkg-deb gzip tar sha256sum; do
  command -v "$tool" >/dev/null 2>&1 || { echo "prepare-carry.sh: '$tool' not found (expected on Debian 12)" >&2; exit 1; }
done

src="$GAVEL_CACHE/src/kokkos-${GAVEL_KOKKOS_VERSION}"
if [ ! -f "$src/.complete" ]; then
  echo "gavel: Kokkos source not cached yet; fetching it with scripts/build-kokkos.sh" >&2
  "$root/scripts/build-kokkos.sh" --backend openmp >/dev/null
fi
[ -f "$src/.complete" ] || { echo "prepare-carry.sh: no Kokkos source in $src after build-kokkos.sh" >&2; exit 1; }

rm -rf "$carry.partial"
mkdir -p "$carry.partial/debs"
trap 'rm -rf "$carry.partial"' EXIT

echo "gavel: packing Kokkos ${GAVEL_KOKKOS_VERSION} source from $src" >&2
# Kokkos' CMake needs its example/ folder: the whole tree goes.
# gzip rather than xz: the GPU machine surely has gzip.
tar -C "$(dirname "$src")" -czf "$carry.partial/kokkos-${GAVEL_KOKKOS_VERSION}.tar.gz" "$(basename "$src")"

packages=(libeigen3-dev catch2 libcli11-dev libtoml11-dev libfmt-dev libfmt9)
if [ "$with_hdf5" -eq 1 ]; then
  # What a program linked against Debian's HDF5 needs besides the GPU machine's own libraries
  # (its libcurl serves; Debian's libcurl4 would pull in libssh2 and libldap: left behind).
  packages+=(libhdf5-dev libhdf5-103-1 libhdf5-cpp-103-1 libhdf5-hl-100 libsz2 libaec0)
fi
echo "gavel: apt-get download ${packages[*]}" >&2
if ! (cd "$carry.partial/debs" && apt-get download "${packages[@]}" >&2); then
  echo "prepare-carry.sh: 'apt-get download' failed for some of: ${packages[*]} (run 'apt-get update' first; expected Debian 12 package names)" >&2
  exit 1
fi

# The benchmark's jammed tiles (gavel-bench --cache), so the GPU machine need not prepare them.
bench_cache="${GAVEL_BENCH_CACHE:-$GAVEL_CACHE/bench}"
if compgen -G "$bench_cache/tile-v4-*.bin" >/dev/null; then
  mkdir -p "$carry.partial/bench"
  cp "$bench_cache"/tile-v4-*.bin "$carry.partial/bench/"
  echo "gavel: bench tiles from $bench_cache: $(ls "$carry.partial/bench" | tr '\n' ' ')" >&2
fi

{
  echo "# .carry/ made by scripts/gpu/prepare-carry.sh on $(hostname) at $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "# from gavel commit $(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)"
  echo "# kokkos-${GAVEL_KOKKOS_VERSION}.tar.gz: Debian trilinos source package, packages/kokkos"
  for deb in "$carry.partial"/debs/*.deb; do
    echo "# debs/$(basename "$deb"): Debian package $(dpkg-deb -f "$deb" Package) $(dpkg-deb -f "$deb" Version)"
  done
  (cd "$carry.partial" && find . -type f ! -name MANIFEST | sort | xargs sha256sum)
} > "$carry.partial/MANIFEST"

rm -rf "$carry"; mv "$carry.partial" "$carry"; trap - EXIT

size_kib=$(du -sk "$carry" | cut -f1)
tree_kib=$(git -C "$root" ls-files -z --cached --others --exclude-standard | (cd "$root" && xargs -0 du -ck 2>/dev/null) | tail -n1 | cut -f1)
echo "gavel: .carry/ is $((size_kib / 1024)).$(( (size_kib % 1024) * 10 / 1024 )) MiB (${size_kib} KiB); the rest of the tree that travels ${tree_kib} KiB" >&2
if [ "$size_kib" -gt $((limit_mib * 1024)) ]; then
  echo "prepare-carry.sh: .carry/ exceeds ${limit_mib} MiB; the device call carries 64 MiB in all" >&2
  exit 1
fi
du -sh "$carry"/* >&2
echo "$carry"
