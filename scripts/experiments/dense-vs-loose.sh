#!/usr/bin/env bash
# Dense and loose samples at the same confining stress (the paper's Fig. 1): a dense sample shows a
# stress peak and softening, a loose one hardens monotonically. Small samples driven fast, so that
# it runs in minutes: the demo sample (N = 400, sigma_x = 1e5 N/m) at strain rate 4e-7 /s
# (S = 1e-6), to eps_y = 0.08; dense: compaction friction 0; loose: compaction friction 1.
# Prints, per sample, the porosity after preparation and the peak and final sigma_y/sigma_x with
# their strains; the run files and gavel plot's figures go to OUTDIR.
# Usage: scripts/experiments/dense-vs-loose.sh GAVEL OUTDIR [extra gavel run arguments ...]
set -euo pipefail
gavel=$1; out=$2; shift 2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
mkdir -p "$out"
common=(--overwrite --quiet --set loading.strain_rate=4e-7 --until-strain 0.08 "$@")
"$gavel" run demo --out "$out/dense.h5" --set preparation.friction=0 "${common[@]}" > "$out/dense.log" 2>&1 &
"$gavel" run demo --out "$out/loose.h5" --set preparation.friction=1 --set sample.packing=loose \
  --set sample.porosity=0.2 "${common[@]}" > "$out/loose.log" 2>&1 &
wait
${PYTHON:-/usr/bin/python3} "$here/stress_peaks.py" "$out/dense.h5" "$out/loose.h5" | tee "$out/summary.txt"
"$gavel" plot "$out/dense.h5" "$out/loose.h5" --out "$out/figures" > "$out/plot.log" 2>&1 || echo "(gavel plot failed: $out/plot.log)"
