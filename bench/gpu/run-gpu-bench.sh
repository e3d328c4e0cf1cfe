#!/usr/bin/env bash
# Run ON the GPU machine after scripts/gpu/run-on-gpu.sh has built gavel in build-gpu/project
# (a warm machine keeps it). The GPU benchmarks, every log written to $OUT as it goes:
#   1. the card (nvidia-smi) and the copy bandwidth (gavel-bench --stream);
#   2. throughput of the step on dense confined packings, N = 1e3 ... 1e7 (gavel-bench, Cuda);
#   3. the paper's sizes under the full protocol: `gavel run` of D2kSc5, D5kSc5, D20kSc5 (servo,
#      gate on the exact step, energy bookkeeping every step, batched readback), loading steps/s.
# The bench tiles come from .carry/bench (scripts/gpu/prepare-carry.sh), so none is prepared here.
# Usage: bash bench/gpu/run-gpu-bench.sh [--sizes-only | --protocol-only]
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$root"
build=${GAVEL_GPU_BUILD:-$root/build-gpu/project}
out=${OUT:-$root/build-gpu/logs}
mkdir -p "$out"
what=${1:-all}
bench="$build/bench/gavel-bench"
gavel="$build/app/gavel"
[ -x "$bench" ] && [ -x "$gavel" ] || { echo "run-gpu-bench.sh: no $bench or $gavel (run scripts/gpu/run-on-gpu.sh first)" >&2; exit 1; }
cache="$root/.carry/bench"
[ -d "$cache" ] || cache="$root/build-gpu/bench-cache"
nvidia-smi -L | tee "$out/card.txt"
nvidia-smi --query-gpu=name,memory.total,clocks.max.sm,clocks.max.mem --format=csv | tee -a "$out/card.txt"

if [ "$what" != --protocol-only ]; then
  "$bench" --stream --stream-elements 268435456 --cache "$cache" --tile 1000 --sizes 1000,2000 \
    --particle-steps 1e9 --max-steps 20000 --json "$out/bench-gpu.jsonl" 2>&1 | tee "$out/bench-gpu-small.txt" | grep -v '^{'
  "$bench" --cache "$cache" --tile 5000 \
    --sizes 5000,10000,20000,50000,100000,200000,500000,1000000,2000000,5000000,10000000 \
    --particle-steps 2e9 --max-steps 20000 --json "$out/bench-gpu.jsonl" 2>&1 | tee "$out/bench-gpu.txt" | grep -v '^{'
fi

if [ "$what" != --sizes-only ]; then
  runs="$root/build-gpu/runs"
  mkdir -p "$runs"
  for preset in D2kSc5 D5kSc5 D20kSc5; do
    # dense presets: compaction friction 0 (no calibration loop), a short loading window
    t0=$(date +%s.%N)
    "$gavel" run "$preset" --out "$runs/protocol-$preset.h5" --overwrite --quiet \
      --set preparation.friction=0 --until-strain 0.0004 > "$out/protocol-$preset.log" 2>&1
    echo "gavel: $preset: $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s in all" >> "$out/protocol-$preset.log"
    grep -E "^gavel: (prepared|finished|stopped)|steps/s| s in all" "$out/protocol-$preset.log"
  done
fi
