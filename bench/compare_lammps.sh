#!/usr/bin/env bash
# Peer comparison: the same packing and the same number of steps in gavel (OpenMP)
# and in LAMMPS (Debian's lmp: pair gran/hooke/history, fix wall/gran, fix nve/sphere disc),
# printing both throughputs in particle-steps per second and their ratio.
#
#   bench/compare_lammps.sh [--build DIR] [--sizes "20000 100000"] [--particle-steps 4e7]
#                           [--repeats 3] [--threads 2] [--out DIR]
#
# gavel: gavel-bench with OMP_NUM_THREADS=--threads (OMP_PROC_BIND and OMP_PLACES as in the
# caller's environment; default false), one timed run per round; it also writes the
# packing as a LAMMPS data file. LAMMPS: bench/lammps/in.compare on that file, 1 rank and
# 2 MPI ranks (mpirun, one OpenMP thread each), "Loop time" of the run. --repeats rounds of
# (gavel, LAMMPS 1 rank, LAMMPS 2 ranks), interleaved so that the machine's drift hits both
# codes alike; best of the rounds for each. The ratio is gavel / best LAMMPS. Steps per case:
# max(20, particle-steps / N).
# Results: a table on stdout, JSON lines in DIR/compare.jsonl, logs in DIR.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build="$root/build-bench"
sizes="20000 100000"
particle_steps=40000000
repeats=3
threads=2
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --particle-steps) particle_steps=$(printf '%.0f' "$2"); shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "compare_lammps.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
bench="$build/bench/gavel-bench"
deck="$here/lammps/in.compare"
[ -x "$bench" ] || { echo "compare_lammps.sh: $bench not found; build it: cmake --build $build --target gavel_bench" >&2; exit 1; }
command -v lmp >/dev/null || { echo "compare_lammps.sh: lmp not on PATH (Debian: apt-get install -y lammps)" >&2; exit 1; }
command -v mpirun >/dev/null || { echo "compare_lammps.sh: mpirun not on PATH (Debian: openmpi-bin)" >&2; exit 1; }
[ -n "$out" ] || out=$(mktemp -d "${TMPDIR:-/tmp}/gavel-compare.XXXXXX")
mkdir -p "$out"
export OMP_PROC_BIND=${OMP_PROC_BIND:-false}
mpi_root=()
[ "$(id -u)" = 0 ] && mpi_root=(--allow-run-as-root)

json_number() { # json_number KEY FILE-LINE: the first number after "KEY":
  sed -n "s/.*\"$1\":\([-0-9.eE+]*\).*/\1/p" <<<"$2" | head -n1
}

echo "# gavel vs LAMMPS: $(lmp -h | sed -n 's/^Large-scale.* - \(.*\)$/\1/p'), $(mpirun --version 2>&1 | head -n1)"
echo "# commit $(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown), load $(cut -d' ' -f1-3 /proc/loadavg), out $out"
printf '%9s %6s | %14s | %14s %14s | %7s | %10s %10s\n' N steps "gavel p-st/s" "LAMMPS 1 rank" "LAMMPS 2 ranks" ratio "gavel E_K" "LAMMPS E_K"
for n in $sizes; do
  steps=$(( particle_steps / n ))
  [ "$steps" -ge 20 ] || steps=20
  # rounds of (gavel, LAMMPS 1 rank, LAMMPS 2 ranks), best of each: interleaved, so that a slow
  # spell of the machine (it drifts by up to 30 % within minutes) hits both codes alike
  declare -A best=([g]=0 [1]=0 [2]=0)
  gavel_line=""
  lammps_ke=""
  for r in $(seq 1 "$repeats"); do
    line=$(OMP_NUM_THREADS=$threads "$bench" --sizes "$n" --steps "$steps" --repeats 1 \
             --lammps "$out" 2>&1 | tee "$out/gavel-$n-$r.log" | grep '^{"bench":"gavel-step"' | tail -n1)
    [ -n "$line" ] || { echo "compare_lammps.sh: gavel-bench failed for N=$n (see $out/gavel-$n-$r.log)" >&2; exit 1; }
    rate=$(json_number particle_steps_per_second "$line")
    if awk -v a="$rate" -v b="${best[g]}" 'BEGIN { exit !(a > b) }'; then best[g]=$rate; gavel_line=$line; fi
    for np in 1 2; do
      log="$out/lammps-$n-np$np-$r.log"
      (cd "$out" && OMP_NUM_THREADS=1 mpirun "${mpi_root[@]}" -np "$np" lmp -in "$deck" \
         -var data "packing-$n.data" -var steps "$steps" -var thermo_every "$steps" \
         -log "$log" -screen none)
      loop=$(sed -n 's/^Loop time of \([0-9.e+-]*\) on .*/\1/p' "$log")
      rate=$(awk -v n="$n" -v s="$steps" -v t="$loop" 'BEGIN { printf "%.6e", n * s / t }')
      if awk -v a="$rate" -v b="${best[$np]}" 'BEGIN { exit !(a > b) }'; then best[$np]=$rate; fi
      # final thermo row: step, translational and rotational kinetic energy
      lammps_ke=$(awk -v s="$steps" '$1 == s && NF >= 3 { printf "%.3e", $2 + $3 }' "$log" | tail -n1)
    done
  done
  gavel_rate=${best[g]}
  gavel_ke=$(json_number kinetic_energy_end "$gavel_line")
  lammps_best=$(awk -v a="${best[1]}" -v b="${best[2]}" 'BEGIN { print (a > b) ? a : b }')
  ratio=$(awk -v g="$gavel_rate" -v l="$lammps_best" 'BEGIN { printf "%.2f", g / l }')
  printf '%9d %6d | %14.4e | %14.4e %14.4e | %7s | %10.3e %10s\n' "$n" "$steps" "$gavel_rate" \
    "${best[1]}" "${best[2]}" "$ratio" "${gavel_ke:-0}" "$lammps_ke"
  printf '{"bench":"gavel-vs-lammps","n":%d,"steps":%d,"gavel_threads":%d,"omp_proc_bind":"%s","gavel_particle_steps_per_second":%s,"lammps_1rank":%s,"lammps_2ranks":%s,"ratio":%s,"gavel_kinetic_energy_end":%s,"lammps_kinetic_energy_end":%s,"load":"%s"}\n' \
    "$n" "$steps" "$threads" "$OMP_PROC_BIND" "$gavel_rate" "${best[1]}" "${best[2]}" "$ratio" \
    "${gavel_ke:-0}" "${lammps_ke:-0}" "$(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/compare.jsonl"
  unset best
done
echo "# JSON lines: $out/compare.jsonl"
