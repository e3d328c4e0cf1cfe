#!/usr/bin/env bash
# Installs the Debian 12 packages gavel needs (as root; a no-op for what is already there) and
# adds deb-src entries derived from the machine's own apt sources, so that `apt-get source`
# can fetch the trilinos source package from which Kokkos 3.4.01 is built. No mirror host is
# written here: the entries are copies of the machine's own `deb` entries with the type changed.
#
# Usage: scripts/install-system-deps.sh [--with-bench] [--with-tests]
#   --with-bench   also install lammps (the peer code used by bench/compare_lammps.sh)
#   --with-tests   also install clang-format (the style check of the test suite) and lammps
#                  (export.lammps replays an exported state in it)
set -euo pipefail

packages=(build-essential cmake git ca-certificates dpkg-dev xz-utils
          libeigen3-dev libhdf5-dev catch2 libcli11-dev libtoml11-dev libfmt-dev
          python3 python3-h5py python3-matplotlib python3-numpy python3-scipy
          python3-dev pybind11-dev python3-pandas)
for arg in "$@"; do
  case "$arg" in
    --with-bench) packages+=(lammps) ;;
    --with-tests) packages+=(clang-format lammps) ;;
    *) echo "install-system-deps.sh: unknown option '$arg' (expected --with-bench or --with-tests)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# deb-src entries, derived from the deb entries this machine already uses.
add_deb_src() {
  local changed=0
  if ! grep -rqsE '^(deb-src|Types:.*deb-src)' /etc/apt/sources.list /etc/apt/sources.list.d/ 2>/dev/null; then
    for f in /etc/apt/sources.list.d/*.sources; do
      [ -f "$f" ] || continue
      case "$f" in *gavel-deb-src*) continue ;; esac
      # deb822: copy every stanza whose Types is exactly "deb", as deb-src.
      awk 'BEGIN{RS="";ORS="\n\n"} /(^|\n)Types:[ \t]*deb[ \t]*(\n|$)/ {sub(/Types:[ \t]*deb/,"Types: deb-src"); print}' "$f" \
        | as_root tee -a /etc/apt/sources.list.d/gavel-deb-src.sources >/dev/null
      changed=1
    done
    if [ -f /etc/apt/sources.list ] && grep -qE '^deb ' /etc/apt/sources.list; then
      sed -nE 's/^deb (.*)$/deb-src \1/p' /etc/apt/sources.list \
        | as_root tee /etc/apt/sources.list.d/gavel-deb-src.list >/dev/null
      changed=1
    fi
  fi
  return $((1 - changed))
}

need_update=0
[ ${#missing[@]} -gt 0 ] && need_update=1
if add_deb_src; then need_update=1; fi
if [ "$need_update" -eq 1 ]; then
  echo "gavel: apt-get update" >&2
  as_root apt-get update -q
fi
if [ ${#missing[@]} -gt 0 ]; then
  echo "gavel: installing ${missing[*]}" >&2
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
