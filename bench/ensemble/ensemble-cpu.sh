#!/usr/bin/env bash
# Ensemble throughput on the host: K samples of PRESET to eps_y = STRAIN run three ways,
#   alone      one sample by itself (seed 1)
#   separate   K `gavel run` processes started side by side by this script (seeds 1..K)
#   ensemble   `gavel run PRESET --seeds 1-K --jobs K` (app/Ensemble.cpp)
#   grouped    `gavel run PRESET --seeds 1-K --group K --set run.backend=openmp`: one process,
#              one launch per batch for the K samples, one sample per OpenMP thread
# and for each: the wall time, the aggregate loading steps per second (the sum over the samples
# of the loading steps over the loading seconds, from each run's "gavel: stopped at step" line)
# and the aggregate particle-steps per second (times N).
# Usage: bench/ensemble/ensemble-cpu.sh GAVEL [PRESET=ci] [STRAIN=2e-3] [K=2] [WORKDIR=/tmp/gavel-ensemble-bench]
set -euo pipefail
gavel=$1 preset=${2:-ci} strain=${3:-2e-3} k=${4:-2} work=${5:-/tmp/gavel-ensemble-bench}
rm -rf "$work"; mkdir -p "$work"
particles=$("$gavel" presets | awk -v p="$preset" '$1 == p { print $2 }')
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/rates.sh"
aggregate() { # the logs' "stopped/finished at step" lines -> "samples, sum of steps/s"
  loading_rates "$@" |
    awk -v n="$particles" '{ s += $2; c += 1 } END { printf "%d samples, %.4g loading steps/s, %.4g particle-steps/s", c, s, s * n }'
}
echo "gavel ensemble bench: $preset (N = $particles) to eps_y $strain, K = $k; $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
t0=$(date +%s.%N)
"$gavel" run "$preset" --set run.seed=1 --until-strain "$strain" --out "$work/alone.h5" 2> "$work/alone.log"
t1=$(date +%s.%N)
echo "alone:    $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s wall, $(aggregate "$work/alone.log")"
t0=$(date +%s.%N)
for s in $(seq 1 "$k"); do
  "$gavel" run "$preset" --set run.seed="$s" --until-strain "$strain" --out "$work/separate-$s.h5" 2> "$work/separate-$s.log" &
done
wait
t1=$(date +%s.%N)
echo "separate: $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s wall, $(aggregate "$work"/separate-*.log)"
t0=$(date +%s.%N)
"$gavel" run "$preset" --seeds "1-$k" --jobs "$k" --until-strain "$strain" --out "$work/ensemble" 2> "$work/ensemble.log"
t1=$(date +%s.%N)
echo "ensemble: $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s wall, $(aggregate "$work"/ensemble/*.log)"
t0=$(date +%s.%N)
"$gavel" run "$preset" --seeds "1-$k" --group "$k" --set run.backend=openmp --until-strain "$strain" \
  --out "$work/grouped" 2> "$work/grouped.log"
t1=$(date +%s.%N)
echo "grouped:  $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s wall, $(aggregate "$work"/grouped/*-seed*.log); $(grep -h "^gavel run-group:" "$work"/grouped/*.log | sed 's/^gavel run-group: //')"
