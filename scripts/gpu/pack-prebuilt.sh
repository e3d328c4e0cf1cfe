#!/usr/bin/env bash
# On the CPU machine: copies the CUDA build's binaries (default build-cuda, made as docs/gpu.md
# says) into the ignored folder .gpu-bin/ for scripts/gpu/run-prebuilt.sh on the GPU machine,
# stripped and gzipped (run-prebuilt.sh unpacks them), with a MANIFEST (commit, sha256 of the
# .gz files). Carry [".carry", ".gpu-bin"] (64 MiB in all).
# GAVEL_BASELINE_BENCH=FILE.gz (with GAVEL_BASELINE_COMMIT) also carries an earlier build's
# gzipped gavel-bench as .gpu-bin/baseline/gavel-bench.gz, for run-prebuilt.sh's `launches`
# stage (the same benchmark on the same card with both builds); GAVEL_BASELINE_GAVEL=FILE.gz an
# earlier build's gzipped gavel as .gpu-bin/baseline/gavel.gz (with GAVEL_BASELINE_GAVEL_COMMIT),
# for the `ensemble` stage.
# Usage: scripts/gpu/pack-prebuilt.sh [BUILD_DIR] [RUN_FILE_TO_RESUME ...]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${1:-$root/build-cuda}
shift || true
dest="$root/.gpu-bin"
keep=$(mktemp -d)
[ -n "${GAVEL_BASELINE_BENCH:-}" ] && cp "$GAVEL_BASELINE_BENCH" "$keep/gavel-bench.gz"
[ -n "${GAVEL_BASELINE_GAVEL:-}" ] && cp "$GAVEL_BASELINE_GAVEL" "$keep/gavel.gz"
rm -rf "$dest"; mkdir -p "$dest/runs"
if compgen -G "$keep/*.gz" > /dev/null; then mkdir -p "$dest/baseline"; mv "$keep"/*.gz "$dest/baseline/"; fi
rmdir "$keep"
for f in app/gavel bench/gavel-bench tests/unit/gavel_unit_tests tests/host/gavel_config_tests \
         tests/analysis/gavel_analysis_tests; do
  if [ -x "$build/$f" ]; then
    b=$(basename "$f")
    cp "$build/$f" "$dest/"; strip --strip-unneeded "$dest/$b"; gzip -9 "$dest/$b"
  else echo "pack-prebuilt.sh: $build/$f not built (skipped)" >&2; fi
done
for run in "$@"; do cp "$run" "$dest/runs/"; done
{
  echo "# .gpu-bin from $build, gavel commit $(git -C "$root" rev-parse --short=12 HEAD)$(git -C "$root" diff --quiet || echo '+dirty'), $(date -u +%FT%TZ)"
  echo "# $(grep -E '^CMAKE_CXX_FLAGS:' "$build/CMakeCache.txt" 2>/dev/null) $(grep -E '^Kokkos_DIR:' "$build/CMakeCache.txt" 2>/dev/null)"
  if [ -f "$dest/baseline/gavel-bench.gz" ]; then
    echo "# baseline/gavel-bench.gz: gavel commit ${GAVEL_BASELINE_COMMIT:-unknown}"
  fi
  if [ -f "$dest/baseline/gavel.gz" ]; then
    echo "# baseline/gavel.gz: gavel commit ${GAVEL_BASELINE_GAVEL_COMMIT:-${GAVEL_BASELINE_COMMIT:-unknown}}"
  fi
  (cd "$dest" && find . -type f ! -name MANIFEST | sort | xargs sha256sum)
} > "$dest/MANIFEST"
du -sh "$dest"/* >&2
du -sh "$dest" >&2
