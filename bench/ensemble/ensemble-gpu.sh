#!/usr/bin/env bash
# Ensemble throughput on one GPU: K copies of one prepared sample of PRESET, each its own
# `gavel run --resume` process on Cuda (through CUDA MPS when its daemon starts, so that the
# processes' kernels run side by side), from eps_y of the preparation to STRAIN, for each K of
# KLIST and each step kernel of KERNELS. Copies of one sample follow one trajectory, so every K
# does the same work per sample; the samples of an ensemble differ only in their seeds.
# The kernel "group" runs the K copies in one process instead (`gavel run --resume DIR --group K`,
# app/Group.hpp: one launch per batch, a team per sample, the resident step); its K = 1 is the
# resident step of one sample alone (a group of one is not started).
# Per K it prints the wall time, the aggregate loading steps per second two ways (the sum over
# the samples of each one's loading steps over its loading seconds, from its "gavel: stopped at
# step" line; and all loading steps over the wall time, process starts included) and the
# aggregate particle-steps per second (times N); for the group, also the steady rate: all
# loading steps over the span from the group's first launch to the end of its last (the samples'
# resumes before it and their final checkpoints after it take turns under the host lock).
# BACKEND (environment, default cuda) is the backend of the preparation and of the separate
# processes, GROUP_BACKEND (default BACKEND) that of the group: BACKEND=serial GROUP_BACKEND=openmp
# measures the same loading on the host (docs/benchmarks.md, "Ensembles on the host").
# Usage: bench/ensemble/ensemble-gpu.sh GAVEL [PRESET=D2kSc5] [STRAIN=2e-4] [KLIST="1 8 32"]
#        [KERNELS="launches resident group"] [WORKDIR=/tmp/gavel-ensemble-gpu] [SECONDS_PER_RUN=120]
set -uo pipefail
# GROUP_KLIST (environment) gives the group kernel its own K list (default: KLIST), since one
# process holds many more samples than the card takes processes.
gavel=$1 preset=${2:-D2kSc5} strain=${3:-2e-4} klist=${4:-1 8 32} kernels=${5:-launches resident group}
work=${6:-/tmp/gavel-ensemble-gpu} limit=${7:-120}
backend=${BACKEND:-cuda} group_backend=${GROUP_BACKEND:-${BACKEND:-cuda}}
rm -rf "$work"; mkdir -p "$work"
particles=$("$gavel" presets | awk -v p="$preset" '$1 == p { print $2 }')
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/rates.sh"
source "$here/../../scripts/gpu/mps.sh"
mps_start "$work/mps.log"
echo "gavel ensemble-gpu bench: $preset (N = $particles) to eps_y $strain on $backend (group: $group_backend); CUDA MPS $([ $mps -eq 1 ] && echo on || echo off); $(nvidia-smi --query-gpu=name --format=csv,noheader 2>/dev/null | head -n 1)$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2) ($(nproc) cores)"
source "$here/../../scripts/gpu/quick-prep.sh"
# the short preparation (not measured); PREP_KERNEL (environment, default launches) is its step kernel
"$gavel" run "$preset" "${quick_prep[@]}" --set run.backend="$backend" --set run.step_kernel="${PREP_KERNEL:-launches}" \
  --until-strain 1e-6 \
  --out "$work/prepared.h5" 2> "$work/prepare.log" || { echo "preparation failed: $(tail -n 3 "$work/prepare.log")"; exit 1; }
grep -E "^gavel: prepared" "$work/prepare.log"
for kernel in $kernels; do
  ks=$klist; [ "$kernel" = group ] && ks=${GROUP_KLIST:-$klist}
  for k in $ks; do
    dir="$work/$kernel-$k"; mkdir -p "$dir"
    t0=$(date +%s.%N)
    span=0
    if [ "$kernel" = group ]; then
      # an ensemble folder of K copies (its list names them as seeds 1..K), resumed as one group
      printf 'format = "gavel-ensemble"\nformat_version = 1\ntarget = "%s"\nstem = "sample"\nseeds = [%s]\nsets = []\n' \
        "$preset" "$(seq -s, 1 "$k")" > "$dir/ensemble.toml"
      for s in $(seq 1 "$k"); do cp "$work/prepared.h5" "$dir/sample-seed$(printf %04d "$s").h5"; done
      t0=$(date +%s.%N)
      # --group 1 starts no group (a plain `gavel run` per sample, app/Ensemble.cpp), so K = 1
      # asks for the resident step itself: the one-team kernel alone, to set beside the group's
      one=(); [ "$k" = 1 ] && one=(--set run.step_kernel=resident)
      timeout -s TERM -k 20 "$limit" "$gavel" run --resume "$dir" --group "$k" --jobs 1 \
        --set run.backend="$group_backend" "${one[@]}" --until-strain "$strain" 2> "$dir/ensemble.log"
      t1=$(date +%s.%N)
      grep -h "^gavel run-group:" "$dir"/*.log
      # the group's steady span: from its first launch to the end of its last (app/Group.cpp)
      span=$(grep -h "^gavel run-group:" "$dir"/*.log | sed -nE 's/.* ([0-9.e+]+) s from the first launch.*/\1/p' | head -n 1)
    else
      for s in $(seq 1 "$k"); do cp "$work/prepared.h5" "$dir/sample-$s.h5"; done
      t0=$(date +%s.%N)
      for s in $(seq 1 "$k"); do
        timeout -s TERM -k 20 "$limit" "$gavel" run --resume "$dir/sample-$s.h5" --set run.backend="$backend" --set run.step_kernel="$kernel" \
          --until-strain "$strain" 2> "$dir/sample-$s.log" &
      done
      wait
      t1=$(date +%s.%N)
    fi
    loading_rates "$dir"/sample-*.log |
      awk -v n="$particles" -v k="$k" -v kernel="$kernel" -v wall="$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" \
        -v span="${span:-0}" \
        '{ r += $2; steps += $1; c += 1 }
         END { printf "%-8s K = %3d: %d of %d samples ended, %.1f s wall, %.4g loading steps/s (sum of rates), %.4g (steps / wall), %.4g particle-steps/s\n",
               kernel, k, c, k, wall, r, steps / wall, r * n
               # a group: every loading step ran inside its launches, so steps / span is the
               # rate without the samples taking turns to start and to stop
               if (span > 0) printf "%-8s K = %3d: steady %.4g loading steps/s (steps / %.1f s from the first launch to the last), %.4g particle-steps/s\n",
                                    kernel, k, steps / span, span, steps / span * n }'
  done
done
mps_stop
exit 0
