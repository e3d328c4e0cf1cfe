#!/usr/bin/env bash
# Syntax-checks every header and translation unit of kernels/, core/, host/ and app/ against the
# headers of a Kokkos release other than the 3.4.01 that the build uses: Debian sid's libkokkos-dev
# (Kokkos 5.2.2, package 5.2.2-2, in December 2026), fetched with apt-get download from the
# machine's own Debian mirror (its sources with the suite set to sid) into the dependency cache
# ($GAVEL_CACHE, default ~/.cache/gavel), keyed by the package version. A cached copy of the
# wanted version is used when present; without one the package is fetched, so the check does
# not rely on the cache. When sid no longer carries the wanted version, the version it carries
# is checked instead (and named in the output).
#
# Headers only (the library is not linked, no kernel runs): g++ -std=c++20 -fsyntax-only with
# the backends of Debian's build (OpenMP; no Serial, no CUDA).
#
# Usage: scripts/check-kokkos-headers.sh [--version 5.2.2-2] [--cxx g++] [--jobs N]
#                                        [-I DIR]...   (HDF5's, the generated version header's)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
want=5.2.2-2
cxx=${CXX:-g++}
jobs=${GAVEL_JOBS:-$(nproc)}
includes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --version) want=$2; shift 2 ;;
    --cxx) cxx=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -I) includes+=(-I "$2"); shift 2 ;;
    -I*) includes+=("$1"); shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "check-kokkos-headers.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
cache=${GAVEL_CACHE:-$HOME/.cache/gavel}

# the machine's Debian mirror: the first deb entry of the main archive (not -security)
mirror() {
  local uri=""
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    uri=$(awk 'BEGIN{RS=""} /(^|\n)Types:[ \t]*deb([ \t]|\n|$)/ && !/security/ {
                 if (match($0, /URIs:[ \t]*[^ \t\n]+/)) { s = substr($0, RSTART, RLENGTH);
                   sub(/URIs:[ \t]*/, "", s); print s; exit } }' "$f")
    [ -n "$uri" ] && break
  done
  if [ -z "$uri" ] && [ -f /etc/apt/sources.list ]; then
    uri=$(awk '$1 == "deb" && $0 !~ /security/ { for (i = 2; i <= NF; ++i) if ($i ~ /^[a-z]+:\/\//) { print $i; exit } }' /etc/apt/sources.list)
  fi
  echo "${uri:-http://deb.debian.org/debian}"
}

fetch() { # fetch VERSION-OR-EMPTY: downloads libkokkos-dev into the cache, prints its include dir
  local scratch version
  scratch=$(mktemp -d "${TMPDIR:-/tmp}/gavel-kokkos-headers.XXXXXX")
  mkdir -p "$scratch/lists/partial" "$scratch/cache/archives/partial"
  echo "deb $(mirror) sid main" > "$scratch/sources.list"
  local apt=(-o Dir::Etc::SourceList="$scratch/sources.list" -o Dir::Etc::SourceParts=-
             -o Dir::State::Lists="$scratch/lists" -o Dir::Cache="$scratch/cache"
             -o APT::Sandbox::User=root)
  apt-get "${apt[@]}" -q update >&2
  version=$(apt-cache "${apt[@]}" show libkokkos-dev 2>/dev/null | sed -n 's/^Version: //p' | head -n1)
  [ -n "$version" ] || { echo "check-kokkos-headers.sh: sid has no libkokkos-dev" >&2; return 1; }
  if apt-cache "${apt[@]}" show "libkokkos-dev=$want" >/dev/null 2>&1; then
    version=$want
  else
    echo "check-kokkos-headers.sh: note: sid no longer carries libkokkos-dev $want; checking $version" >&2
  fi
  (cd "$scratch" && apt-get "${apt[@]}" -q download "libkokkos-dev=$version" >&2)
  mkdir -p "$cache"
  local dest="$cache/kokkos-headers-$version"
  rm -rf "$dest.tmp"
  dpkg -x "$scratch"/libkokkos-dev_*.deb "$dest.tmp"
  rm -rf "$dest"
  mv "$dest.tmp" "$dest"
  rm -rf "$scratch"
  echo "$dest/usr/include/kokkos"
}

if [ -f "$cache/kokkos-headers-$want/usr/include/kokkos/Kokkos_Core.hpp" ]; then
  include="$cache/kokkos-headers-$want/usr/include/kokkos"
  echo "== Kokkos headers: $include (cached)"
else
  include=$(fetch)
  echo "== Kokkos headers: $include (fetched)"
fi
number=$(sed -n 's/^#define KOKKOS_VERSION \([0-9]*\)$/\1/p' "$include/KokkosCore_config.h")
version="$((number / 10000)).$((number / 100 % 100)).$((number % 100))"
echo "   KOKKOS_VERSION $number (Kokkos $version)"

# every header (included alone, so that each is self-contained) and every translation unit
cd "$root"
units=$(ls kernels/*.hpp core/*.hpp core/*.cpp host/*.hpp host/*/*.hpp host/*/*.cpp app/*.hpp app/*.cpp)
check_one() {
  local unit=$1 log
  log=$(mktemp)
  if printf '#include "%s"\n' "$unit" | "$cxx" -std=c++20 -fsyntax-only -fopenmp -Wall -Wextra \
       -Werror -I "$root" "${includes[@]}" -isystem "$include" -x c++ - >"$log" 2>&1; then
    rm -f "$log"
    echo "ok   $unit"
  else
    echo "FAIL $unit"
    sed 's/^/     /' "$log" | head -n 20
    rm -f "$log"
    return 1
  fi
}
export -f check_one
export cxx root include
export includes_flat="${includes[*]}"
status=0
# shellcheck disable=SC2016
printf '%s\n' $units | xargs -P "$jobs" -I{} bash -c 'includes=($includes_flat); check_one "$1"' _ {} \
  || status=1
count=$(printf '%s\n' $units | wc -l)
if [ "$status" -ne 0 ]; then
  echo "check-kokkos-headers.sh: some of the $count files do not compile against Kokkos $version"
  exit 1
fi
echo "check-kokkos-headers.sh: all $count kernels/, core/, host/ and app/ files compile against Kokkos $version"
