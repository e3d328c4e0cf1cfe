#!/usr/bin/env bash
# Run ON the GPU machine: gavel's CUDA binaries built on the CPU machine (build-cuda, nvcc 13.0,
# sm_90) and carried in .gpu-bin/ by scripts/gpu/pack-prebuilt.sh, so that no device time goes to
# compiling. Each call is self-contained (the machine may be a fresh one). Stages, in the order
# given; every log goes to $OUT (or build-gpu/logs):
#   tests       the unit tests (templated over Serial and Cuda: every case on both), the
#               configuration and analysis tests
#   ci          `gavel run ci` on Serial and on Cuda (run files to $OUT for compare_catalogs.py)
#   bench       gavel-bench: copy bandwidth, N = 1e3 ... 1e7 on Cuda
#   layouts     gavel-bench with each contact layout (--layout pairs: the two passes; rows: the
#               row step, kernels/RowPass.hpp), N in GAVEL_LAYOUT_SIZES (default 1e5, 1e6, 1e7),
#               GAVEL_LAYOUT_ROUNDS rounds (default 1) of the two in turn, copy bandwidth first
#   protocol    `gavel run` D5kSc5, D20kSc5 (compaction friction 0, eps_y to 2e-4):
#               loading steps per second under the full protocol
#   resident    the resident step (run.step_kernel=resident, kernels/ResidentStep.hpp) on Cuda:
#               `gavel run ci` on Serial, Cuda launches and Cuda resident, final states compared
#               as 17-digit text (equal text: equal bits; the files come back for same_catalog.py);
#               then each preset of GAVEL_RESIDENT_PRESETS (default D5kSc5; PRESET:N for the
#               preset with N disks; compaction friction 0, looser preparation tolerances)
#               prepared once and resumed to eps_y
#               GAVEL_PROTOCOL_STRAIN (default 2e-4) with each step kernel of
#               GAVEL_RESIDENT_KERNELS (default "launches resident"; resident:T sets
#               run.resident_teams=T; baseline:KERNEL runs KERNEL with .gpu-bin/baseline/
#               gavel.gz, pack-prebuilt.sh GAVEL_BASELINE_GAVEL) (at most GAVEL_RESIDENT_SECONDS,
#               default 90, each):
#               loading steps per second, each end state compared with the launches'.
#               GAVEL_RESIDENT_CI=0 skips the ci part. A later reproduce stage takes the
#               resident step when it kept the bits and was faster
#   fig1        scripts/experiments/dense-vs-loose.sh on the Serial backend (CPU cores, background)
#   production  D2kSc5 (calibrated preparation) to eps_y = 0.02, stopped with SIGTERM before
#               the end of the call (GAVEL_CALL_SECONDS, default 570) and resumed by the next call from the run
#               file carried back in .gpu-bin/runs/ (or in $OUT's copy)
#   lprep       L5kSc5 preparation only (calibrated, eps_y to 1e-6), for its porosity
#   consistency the backend consistency test and the resident step tests ([resident])
#   quickbench  copy bandwidth and gavel-bench at N = 1e6 and 1e7 only
#   launches    gavel-bench at N in GAVEL_LAUNCH_SIZES (default 5000, 20000, 100000), where a
#               step is bound by its launches, with this build and, when .gpu-bin/baseline/
#               gavel-bench.gz is there (pack-prebuilt.sh GAVEL_BASELINE_BENCH), with that earlier
#               build, in turn, GAVEL_LAUNCH_ROUNDS rounds (default 2)
#   reproduce   scripts/reproduce/reproduce.py on this machine until the call's time is nearly up
#               (GAVEL_CALL_SECONDS, default 570): the presets of GAVEL_REPRO_GPU (default
#               D5kFc5,D5kFc6,D5kFc7) on Cuda side by side (through CUDA MPS when its daemon starts),
#               and those of GAVEL_REPRO_CPU (default D2kFc5,D2kFc6,D2kFc7) with the seeds
#               GAVEL_REPRO_SEEDS (default 2-5) on GAVEL_REPRO_CPU_BACKEND (default serial, one CPU
#               core each; cuda: on the card too, when MPS runs; auto: cuda when the resident
#               step was chosen); the Cuda runs take the step
#               kernel GAVEL_REPRO_STEP_KERNEL (set by the resident stage; default launches). The
#               run files stay in build-gpu/runs for the next call on a warm machine (resumed),
#               and the reduced files, ledgers, logs and the full files' checksums (reproduce.py
#               pack) come back in $OUT/results.tar.gz, for reproduce.py reduce --packed here;
#               the full run files named in GAVEL_RETURN_RUNS come back beside it;
#               GAVEL_REPRO_MORE="PRESETS:SEEDS" resumes (or starts) those on Cuda as well
#   ensemble    bench/ensemble/ensemble-gpu.sh: K copies of one prepared GAVEL_ENSEMBLE_PRESET
#               (default D2kSc5) resumed side by side on Cuda (MPS when it starts) to eps_y
#               GAVEL_ENSEMBLE_STRAIN (2e-4), K in GAVEL_ENSEMBLE_K ("1 8 16"), each step kernel of
#               GAVEL_ENSEMBLE_KERNELS ("launches resident group"; group: one process of K
#               samples, one launch per batch, K in GAVEL_ENSEMBLE_GROUP_K, "1 8 32 132 264"):
#               aggregate loading steps/s; then, when .gpu-bin/baseline/gavel.gz is there
#               (pack-prebuilt.sh GAVEL_BASELINE_GAVEL), the same with that earlier build for K
#               in GAVEL_ENSEMBLE_BASELINE_K (default "8 32")
#   groupbits   GAVEL_GROUPBITS_K (default 4) copies of the ensemble stage's prepared sample (or
#               of a new one) resumed as one group on Cuda to eps_y GAVEL_GROUPBITS_STRAIN
#               (default 3e-5), and one copy alone with each step kernel: every final state
#               compared as 17-digit text (a grouped sample keeps the bits of a single run)
#   crosscard   `gavel run GAVEL_CROSSCARD_PRESET (D5kFc5) --set run.seed=GAVEL_CROSSCARD_SEED (2)`
#               on Cuda with --max-wall-time GAVEL_CROSSCARD_SECONDS (default 200), as the
#               reproduce driver starts a run: the run file comes back, to be resumed on another
#               backend and compared with a run of the same seed (tests/regression/same_trajectory.py)
#   chain       one run, GAVEL_CHAIN_PRESET (D5kSc5) seed GAVEL_CHAIN_SEED (1), started or resumed
#               on Cuda by scripts/reproduce/reproduce.py (run.step_kernel GAVEL_REPRO_STEP_KERNEL,
#               default resident) until the call's time is nearly up (GAVEL_CALL_SECONDS, default
#               570); the full run file, its ledger and log come back in results.tar.gz
#   wait        waits for background stages (fig1)
# The `gavel run` stages do not pass --quiet: with it gavel prints nothing, and the summary's
# "finished" / steps-per-second lines come from those logs (one progress line per 30 s).
# Usage: bash scripts/gpu/run-prebuilt.sh STAGE [STAGE ...]
set -uo pipefail
call_start=$(date +%s)
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
source "$root/scripts/gpu/mps.sh"
source "$root/scripts/gpu/quick-prep.sh"
cd "$root"
bin="$root/.gpu-bin"
out=${OUT:-$root/build-gpu/logs}
mkdir -p "$out" "$root/build-gpu"
summary="$out/summary.txt"
note() { echo "$*" | tee -a "$summary"; }
note "gavel-gpu: $(date -u +%FT%TZ) stages: $*; $(sed -n 1,2p "$bin/MANIFEST" 2>/dev/null | tr '\n' ' ')"
nvidia-smi -L | tee -a "$summary"
nvidia-smi --query-gpu=name,memory.total,clocks.max.sm,clocks.max.mem,driver_version --format=csv,noheader | tee -a "$summary"

# the binaries travel gzipped (pack-prebuilt.sh: a third of the size, inside the carry limit);
# they are checked against the MANIFEST and unpacked into build-gpu/bin/
exe="$bin"
if compgen -G "$bin/*.gz" > /dev/null; then
  (cd "$bin" && grep -v '^#' MANIFEST | sha256sum --check --quiet) ||
    { note "gavel-gpu: .gpu-bin/ does not match its MANIFEST"; exit 1; }
  exe="$root/build-gpu/bin"
  rm -rf "$exe"; mkdir -p "$exe"
  for gz in "$bin"/*.gz; do
    f="$exe/$(basename "$gz" .gz)"
    gzip -dc "$gz" > "$f" && chmod +x "$f"
  done
fi
# HDF5: the machine's own when the binaries find it, else Debian's carried in .carry/debs
if ldd "$exe/gavel" | grep -q "not found"; then
  deps="$root/build-gpu/deps"
  rm -rf "$deps"; mkdir -p "$deps"
  for deb in .carry/debs/libhdf5*.deb .carry/debs/libsz2*.deb .carry/debs/libaec0*.deb; do dpkg -x "$deb" "$deps"; done
  export LD_LIBRARY_PATH="$deps/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  note "gavel-gpu: HDF5 from the carried Debian packages"
fi
ldd "$exe/gavel" | grep -E "hdf5|not found" | tee -a "$summary"
export OMP_PROC_BIND=false
python=""
for p in python3 /usr/bin/python3; do
  if command -v "$p" >/dev/null && "$p" -c "import h5py, numpy" 2>/dev/null; then python=$p; break; fi
done
note "gavel-gpu: python with h5py: ${python:-none}"

timed() { # timed NAME COMMAND...: output to $out/NAME.log, one summary line with the time
  local name=$1; shift
  local t0 rc
  t0=$(date +%s.%N)
  "$@" > "$out/$name.log" 2>&1
  rc=$?
  note "gavel-gpu: [$([ $rc -eq 0 ] && echo ok || echo "FAIL $rc")] $name ($(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s)"
  return $rc
}

runs="$root/build-gpu/runs"
mkdir -p "$runs"
# run files carried in .gpu-bin/runs/ (pack-prebuilt.sh's extra arguments) are resumed, unless this
# (warm) machine already holds a later copy of the same run
for f in "$bin"/runs/*.h5 "$bin"/runs/*.ledger.jsonl; do
  [ -f "$f" ] && [ ! -f "$runs/$(basename "$f")" ] && cp "$f" "$runs/" && note "gavel-gpu: carried run $(basename "$f")"
done
for stage in "$@"; do
  case "$stage" in
    tests)
      timed unit-tests "$exe/gavel_unit_tests" --durations yes
      tail -n 4 "$out/unit-tests.log" | tee -a "$summary"
      grep -E "max relative difference|FAILED|failed" "$out/unit-tests.log" | head -n 20 | tee -a "$summary"
      timed config-tests "$exe/gavel_config_tests"; tail -n 2 "$out/config-tests.log" | tee -a "$summary"
      (cd "$root" && timed analysis-tests "$exe/gavel_analysis_tests"); tail -n 2 "$out/analysis-tests.log" | tee -a "$summary"
      ;;
    ci)
      timed ci-serial "$exe/gavel" run ci --set run.backend=serial --out "$out/ci-serial.h5" --overwrite &
      timed ci-cuda "$exe/gavel" run ci --set run.backend=cuda --out "$out/ci-cuda.h5" --overwrite
      wait
      grep -h "^gavel: finished\|steps/s" "$out/ci-serial.log" "$out/ci-cuda.log" | tee -a "$summary"
      if [ -n "$python" ]; then "$python" tests/regression/compare_catalogs.py "$out/ci-serial.h5" "$out/ci-cuda.h5" | tee -a "$summary"; fi
      ;;
    bench)
      timed bench-small "$exe/gavel-bench" --stream --stream-elements 268435456 --cache .carry/bench --tile 1000 \
        --sizes 1000,2000 --particle-steps 1e9 --max-steps 20000 --json "$out/bench-gpu.jsonl"
      timed bench-large "$exe/gavel-bench" --cache .carry/bench --tile 5000 \
        --sizes ${GAVEL_BENCH_SIZES:-5000,20000,100000,1000000,10000000} \
        --particle-steps 4e9 --max-steps 20000 --json "$out/bench-gpu.jsonl"
      grep -v '^{' "$out/bench-small.log" "$out/bench-large.log" | tee -a "$summary"
      ;;
    protocol)
      for preset in ${GAVEL_PROTOCOL_PRESETS:-D5kSc5 D20kSc5}; do
        timed "protocol-$preset" "$exe/gavel" run "$preset" --out "$runs/protocol-$preset.h5" --overwrite \
          --set preparation.friction=0 --until-strain "${GAVEL_PROTOCOL_STRAIN:-0.0002}"
        grep -E "^gavel: (prepared|finished|stopped)|steps/s" "$out/protocol-$preset.log" | tee -a "$summary"
      done
      ;;
    resident)
      # GAVEL_RESIDENT_CI=0 skips the ci comparison (a later call on the same binaries); the
      # preparations below then take GAVEL_RESIDENT_PREP_KERNEL (default launches)
      bitwise=0
      prep_kernel=${GAVEL_RESIDENT_PREP_KERNEL:-launches}
      # final states as 17-digit text without the file name (equal text: equal bits)
      state() { "$exe/gavel" export "$1" --format xyz --out "$1.xyz" --overwrite > /dev/null 2>&1; sed 's/ Comment=.*//' "$1.xyz"; }
      if [ "${GAVEL_RESIDENT_CI:-1}" = 1 ]; then
        timed resident-ci-serial "$exe/gavel" run ci --set run.backend=serial --out "$out/ci-serial.h5" --overwrite &
        timed resident-ci-cuda "$exe/gavel" run ci --set run.backend=cuda --out "$out/ci-cuda.h5" --overwrite &
        timed resident-ci-cuda-resident "$exe/gavel" run ci --set run.backend=cuda --set run.step_kernel=resident \
          --out "$out/ci-cuda-resident.h5" --overwrite
        wait
        grep -h "^gavel: finished\|steps/s" "$out"/resident-ci-*.log | tee -a "$summary"
        for name in ci-serial ci-cuda ci-cuda-resident; do
          note "gavel-gpu: $name final state sha256 $(state "$out/$name.h5" | sha256sum | cut -c1-16)"
        done
        cmp -s <(state "$out/ci-cuda.h5") <(state "$out/ci-cuda-resident.h5") && \
          cmp -s <(state "$out/ci-serial.h5") <(state "$out/ci-cuda-resident.h5") && bitwise=1
        note "gavel-gpu: ci final state, Serial = Cuda launches = Cuda resident: $([ $bitwise -eq 1 ] && echo yes || echo NO)"
        if [ -n "$python" ]; then
          "$python" tests/regression/same_catalog.py "$out/ci-cuda.h5" "$out/ci-cuda-resident.h5" | tee -a "$summary"
          "$python" tests/regression/same_catalog.py "$out/ci-serial.h5" "$out/ci-cuda-resident.h5" | tee -a "$summary"
        fi
        # the preparations below take the resident step when it kept the bits (they are not measured)
        [ $bitwise -eq 1 ] && prep_kernel=resident
      fi
      # loading steps/s of one prepared sample per preset of GAVEL_RESIDENT_PRESETS (default
      # D5kSc5), prepared once (quick-prep.sh: the loading that follows has the same N and a
      # jammed packing), resumed to eps_y = GAVEL_PROTOCOL_STRAIN with each step kernel; the two
      # end states compared too
      declare -A rate
      for entry in ${GAVEL_RESIDENT_PRESETS:-${GAVEL_RESIDENT_PRESET:-D5kSc5}}; do
        # PRESET or PRESET:N (the preset with sample.particles = N)
        preset=$entry; sets=()
        if [[ $entry == *:* ]]; then preset=${entry/:/-N}; sets=(--set "sample.particles=${entry#*:}"); fi
        timed "resident-prepare-$preset" "$exe/gavel" run "${entry%%:*}" "${sets[@]}" --out "$runs/resident-prep-$preset.h5" --overwrite \
          "${quick_prep[@]}" --set run.backend=cuda --set run.step_kernel=$prep_kernel --until-strain 1e-6
        grep -E "^gavel: (prepared|finished|stopped)" "$out/resident-prepare-$preset.log" | tee -a "$summary"
        # GAVEL_RESIDENT_KERNELS: launches, resident (run.resident_teams chosen) and
        # resident:T (T teams per sample); each one's end state is compared with the launches'
        for kernel in ${GAVEL_RESIDENT_KERNELS:-launches resident}; do
          # baseline:KERNEL runs KERNEL with .gpu-bin/baseline/gavel.gz (an earlier build)
          gavel="$exe/gavel"; prefix=""
          if [[ $kernel == baseline:* ]]; then
            kernel=${kernel#baseline:}; prefix=baseline-; gavel="$root/build-gpu/baseline-gavel"
            if [ -z "${baseline_unpacked:-}" ]; then
              baseline_unpacked=1
              gzip -dc "$bin/baseline/gavel.gz" > "$gavel" && chmod +x "$gavel"
              note "gavel-gpu: baseline gavel: $(grep '^# baseline/gavel.gz' "$bin/MANIFEST" | cut -c3-)"
            fi
          fi
          teams=(); name=$prefix$kernel
          if [[ $kernel == *:* ]]; then teams=(--set "run.resident_teams=${kernel#*:}"); name=$prefix${kernel/:/-T}; fi
          cp "$runs/resident-prep-$preset.h5" "$runs/resident-$preset-$name.h5"
          timed "resident-protocol-$preset-$name" timeout -s TERM -k 20 "${GAVEL_RESIDENT_SECONDS:-90}" "$gavel" run \
            --resume "$runs/resident-$preset-$name.h5" --set run.step_kernel=${kernel%%:*} "${teams[@]}" \
            --until-strain "${GAVEL_PROTOCOL_STRAIN:-0.0002}"
          grep -E "^gavel: (finished|stopped)|steps/s" "$out/resident-protocol-$preset-$name.log" | tail -n 3 | tee -a "$summary"
          # "gavel: stopped at step S, ... of loading (K steps, R steps/s)": the loading rate
          rate[$preset-$name]=$(grep -E "^gavel: (finished|stopped)" "$out/resident-protocol-$preset-$name.log" | grep -oE "[0-9.e+]+ steps/s\)" | tail -n 1 | cut -d' ' -f1)
          note "gavel-gpu: $preset loading steps/s, $name: ${rate[$preset-$name]:-?}"
          same=0
          if [ "$name" != launches ]; then
            cmp -s <(state "$runs/resident-$preset-launches.h5") <(state "$runs/resident-$preset-$name.h5") && same=1
            note "gavel-gpu: $preset resumed to eps_y ${GAVEL_PROTOCOL_STRAIN:-0.0002}, launches = $name final state: $([ $same -eq 1 ] && echo yes || echo NO)"
          fi
          if [ "$name" = resident ]; then same_resident=$same; fi
        done
        same=${same_resident:-0}; unset same_resident
        # the reproduce stage's Cuda runs take the resident step when it kept the bits and was faster
        if [ $bitwise -eq 1 ] && [ $same -eq 1 ] && [ -n "${rate[$preset-resident]}" ] && [ -n "${rate[$preset-launches]}" ] && \
           awk -v a="${rate[$preset-resident]}" -v b="${rate[$preset-launches]}" 'BEGIN { exit !(a + 0 > b + 0) }'; then
          export GAVEL_REPRO_STEP_KERNEL=resident
        fi
      done
      note "gavel-gpu: reproduce runs take run.step_kernel=${GAVEL_REPRO_STEP_KERNEL:-launches}"
      ;;
    fig1)
      (bash scripts/experiments/dense-vs-loose.sh "$exe/gavel" "$out/fig1" --set run.backend=serial \
         > "$out/fig1.log" 2>&1; echo "fig1 exit $?" >> "$out/fig1.log") &
      note "gavel-gpu: fig1 started in the background (Serial backend, CPU cores)"
      ;;
    production)
      # what is left of the call (GAVEL_CALL_SECONDS, default 570 s) less 25 s for the checkpoint
      limit=$(( call_start + ${GAVEL_CALL_SECONDS:-570} - $(date +%s) - 25 ))
      [ -n "${GAVEL_PRODUCTION_SECONDS:-}" ] && [ "$GAVEL_PRODUCTION_SECONDS" -lt "$limit" ] && limit=$GAVEL_PRODUCTION_SECONDS
      note "gavel-gpu: production for at most $limit s"
      file="$runs/D2kSc5.h5"
      [ -f "$file" ] || { [ -f "$bin/runs/D2kSc5.h5" ] && cp "$bin/runs/D2kSc5.h5" "$file"; }
      if [ -f "$file" ]; then
        timed production timeout -s TERM -k 60 "$limit" "$exe/gavel" run --resume "$file"
      else
        timed production timeout -s TERM -k 60 "$limit" "$exe/gavel" run D2kSc5 --out "$file" --until-strain 0.02
      fi
      grep -E "^gavel: " "$out/production.log" | tail -n 8 | tee -a "$summary"
      "$exe/gavel" info "$file" > "$out/production-info.txt" 2>&1
      cp "$file" "$out/D2kSc5.h5"
      ;;
    lprep)
      timed lprep "$exe/gavel" run L5kSc5 --out "$runs/L5kSc5-prep.h5" --overwrite --until-strain 1e-6
      grep -E "^gavel: " "$out/lprep.log" | tee -a "$summary"
      ;;
    layouts)
      for round in $(seq 1 "${GAVEL_LAYOUT_ROUNDS:-1}"); do
        for layout in pairs rows; do
          stream=(); [ "$round" = 1 ] && [ "$layout" = pairs ] && stream=(--stream --stream-elements 268435456)
          timed "layout-$layout-$round" "$exe/gavel-bench" "${stream[@]}" --cache .carry/bench --tile 5000 \
            --layout "$layout" --sizes "${GAVEL_LAYOUT_SIZES:-100000,1000000,10000000}" --particle-steps 4e9 \
            --max-steps 1000 --repeats 2 --json "$out/bench-gpu.jsonl"
          grep -v '^{' "$out/layout-$layout-$round.log" | tee -a "$summary"
        done
      done
      ;;
    consistency)
      timed consistency timeout -s TERM -k 10 "${GAVEL_CONSISTENCY_SECONDS:-240}" "$exe/gavel_unit_tests" "Backend consistency*,[resident],[rows]" --durations yes
      grep -E "max relative difference|passed|failed" "$out/consistency.log" | head -n 6 | tee -a "$summary"
      ;;
    launches)
      builds=(this)
      if [ -f "$bin/baseline/gavel-bench.gz" ]; then
        gzip -dc "$bin/baseline/gavel-bench.gz" > "$root/build-gpu/baseline-gavel-bench" &&
          chmod +x "$root/build-gpu/baseline-gavel-bench" && builds+=(baseline)
        note "gavel-gpu: baseline gavel-bench: $(grep '^# baseline' "$bin/MANIFEST" | cut -c3-)"
      fi
      for round in $(seq 1 "${GAVEL_LAUNCH_ROUNDS:-2}"); do
        for build in "${builds[@]}"; do
          b="$exe/gavel-bench"; [ "$build" = baseline ] && b="$root/build-gpu/baseline-gavel-bench"
          timed "launches-$build-$round" "$b" --cache .carry/bench --tile 5000 \
            --sizes "${GAVEL_LAUNCH_SIZES:-5000,20000,100000}" --particle-steps 1e9 --max-steps 20000 \
            --repeats 2 --json "$out/bench-gpu-$build.jsonl"
          grep -v '^{' "$out/launches-$build-$round.log" | tee -a "$summary"
        done
      done
      ;;
    quickbench)
      timed quickbench "$exe/gavel-bench" --stream --stream-elements 268435456 --cache .carry/bench --tile 5000 \
        --sizes "${GAVEL_BENCH_SIZES:-1000000,10000000}" --particle-steps 4e9 --max-steps 2000 --repeats 2 \
        --json "$out/bench-gpu.jsonl"
      grep -v '^{' "$out/quickbench.log" | tee -a "$summary"
      ;;
    reproduce)
      limit=$(( call_start + ${GAVEL_CALL_SECONDS:-570} - $(date +%s) - 60 ))
      note "gavel-gpu: reproduce for at most $limit s"
      mps_start "$out/mps.log"
      note "gavel-gpu: CUDA MPS daemon: $([ $mps -eq 1 ] && echo started || echo 'not available')"
      gpu_presets=${GAVEL_REPRO_GPU:-D5kFc5,D5kFc6,D5kFc7}
      [ $mps -eq 1 ] || gpu_presets=${gpu_presets%%,*}
      # GAVEL_REPRO_CPU_BACKEND=cuda puts the second list on the card as well (one MPS client per
      # sample, each driven by a CPU core); without MPS it stays on the CPU cores
      cpu_backend=${GAVEL_REPRO_CPU_BACKEND:-serial}
      # auto: on the card when the resident step was chosen (one SM per sample), else the CPU
      [ "$cpu_backend" = auto ] && { [ "${GAVEL_REPRO_STEP_KERNEL:-}" = resident ] && cpu_backend=cuda || cpu_backend=serial; }
      [ $mps -eq 1 ] || cpu_backend=serial
      note "gavel-gpu: the second list (${GAVEL_REPRO_CPU:-D2kFc5,D2kFc6,D2kFc7}, seeds ${GAVEL_REPRO_SEEDS:-2-5}) on $cpu_backend"
      repro=(python3 scripts/reproduce/reproduce.py run --gavel "$exe/gavel" --runs "$runs" --budget "$limit" --chunk "$limit" --min-chunk 30)
      note "gavel-gpu: the Cuda runs with run.step_kernel=${GAVEL_REPRO_STEP_KERNEL:-launches}"
      "${repro[@]}" --presets "$gpu_presets" --seeds 1 --backend cuda --jobs 8 \
        --step-kernel "${GAVEL_REPRO_STEP_KERNEL:-launches}" > "$out/repro-gpu.log" 2>&1 &
      cpu_kernel=launches; [ "$cpu_backend" = cuda ] && cpu_kernel=${GAVEL_REPRO_STEP_KERNEL:-launches}
      "${repro[@]}" --presets "${GAVEL_REPRO_CPU:-D2kFc5,D2kFc6,D2kFc7}" --seeds "${GAVEL_REPRO_SEEDS:-2-5}" --backend "$cpu_backend" \
        --step-kernel "$cpu_kernel" --jobs "${GAVEL_REPRO_CPU_JOBS:-12}" > "$out/repro-cpu.log" 2>&1 &
      # GAVEL_REPRO_MORE="PRESETS:SEEDS" (e.g. "D2kFc5,D2kFc6:1", runs carried in .gpu-bin/runs/
      # from another machine): resumed on Cuda beside the others, with the same step kernel
      if [ -n "${GAVEL_REPRO_MORE:-}" ]; then
        "${repro[@]}" --presets "${GAVEL_REPRO_MORE%%:*}" --seeds "${GAVEL_REPRO_MORE##*:}" --backend cuda \
          --step-kernel "${GAVEL_REPRO_STEP_KERNEL:-launches}" --jobs 8 > "$out/repro-more.log" 2>&1 &
      fi
      wait
      mps_stop
      tail -n 20 "$out"/repro-*.log | tee -a "$summary"
      for f in "$runs"/*.log; do grep -h "steps/s\|^gavel: \(prepared\|finished\|stopped\)" "$f" | tail -n 3 | sed "s|^|$(basename "$f"): |"; done | tee -a "$summary"
      # pack, not reduce: that machine's Python has no h5py; here: reproduce.py reduce --packed DIR
      python3 scripts/reproduce/reproduce.py pack --gavel "$exe/gavel" --runs "$runs" --into "$out/reproduction" > "$out/pack.log" 2>&1
      tail -n 20 "$out/pack.log" | tee -a "$summary"
      # GAVEL_RETURN_RUNS="D5kFc5-seed0001 ...": those full run files come back beside the archive
      # (the device tool returns at most 8 files of 16 MiB each), to be resumed in a later session
      for name in ${GAVEL_RETURN_RUNS:-}; do
        f="$runs/$name.h5"
        if [ -f "$f" ] && [ "$(stat -c %s "$f")" -le $((16 * 1024 * 1024)) ]; then cp "$f" "$out/$name.h5"; echo "$name.h5" >> "$out/.returned"
        else note "gavel-gpu: $name.h5 not returned (absent or over 16 MiB)"; fi
      done
      ;;
    ensemble)
      PREP_KERNEL=${GAVEL_REPRO_STEP_KERNEL:-launches} GROUP_KLIST=${GAVEL_ENSEMBLE_GROUP_K:-1 8 32 132 264} timed ensemble-gpu bash bench/ensemble/ensemble-gpu.sh "$exe/gavel" "${GAVEL_ENSEMBLE_PRESET:-D2kSc5}" \
        "${GAVEL_ENSEMBLE_STRAIN:-2e-4}" "${GAVEL_ENSEMBLE_K:-1 8 16}" "${GAVEL_ENSEMBLE_KERNELS:-launches resident group}" \
        "$runs/ensemble-gpu" "${GAVEL_ENSEMBLE_SECONDS:-90}"
      tee -a "$summary" < "$out/ensemble-gpu.log"
      if [ -f "$bin/baseline/gavel.gz" ]; then
        gzip -dc "$bin/baseline/gavel.gz" > "$root/build-gpu/baseline-gavel" && chmod +x "$root/build-gpu/baseline-gavel"
        note "gavel-gpu: baseline gavel: $(grep '^# baseline/gavel.gz' "$bin/MANIFEST" | cut -c3-)"
        PREP_KERNEL=launches GROUP_KLIST=${GAVEL_ENSEMBLE_BASELINE_K:-8 32} timed ensemble-gpu-baseline bash bench/ensemble/ensemble-gpu.sh \
          "$root/build-gpu/baseline-gavel" "${GAVEL_ENSEMBLE_PRESET:-D2kSc5}" "${GAVEL_ENSEMBLE_STRAIN:-2e-4}" \
          "${GAVEL_ENSEMBLE_K:-1 8 16}" group "$runs/ensemble-gpu-baseline" "${GAVEL_ENSEMBLE_SECONDS:-90}"
        sed 's/^/baseline: /' "$out/ensemble-gpu-baseline.log" | tee -a "$summary"
      fi
      ;;
    groupbits)
      gb="$runs/groupbits"; rm -rf "$gb"; mkdir -p "$gb/group"
      prep="$runs/ensemble-gpu/prepared.h5"
      if [ ! -f "$prep" ]; then
        prep="$gb/prepared.h5"
        timed groupbits-prepare "$exe/gavel" run "${GAVEL_ENSEMBLE_PRESET:-D2kSc5}" "${quick_prep[@]}" --set run.backend=cuda \
          --until-strain 1e-6 --out "$prep"
      fi
      k=${GAVEL_GROUPBITS_K:-4} strain=${GAVEL_GROUPBITS_STRAIN:-3e-5}
      state() { "$exe/gavel" export "$1" --format xyz --out "$1.xyz" --overwrite > /dev/null 2>&1; sed 's/ Comment=.*//' "$1.xyz"; }
      printf 'format = "gavel-ensemble"\nformat_version = 1\ntarget = "%s"\nstem = "sample"\nseeds = [%s]\nsets = []\n' \
        "${GAVEL_ENSEMBLE_PRESET:-D2kSc5}" "$(seq -s, 1 "$k")" > "$gb/group/ensemble.toml"
      for s in $(seq 1 "$k"); do cp "$prep" "$gb/group/sample-seed$(printf %04d "$s").h5"; done
      timed groupbits-group "$exe/gavel" run --resume "$gb/group" --group "$k" --jobs 1 --set run.backend=cuda --until-strain "$strain"
      grep -h "^gavel run-group:" "$gb/group"/*.log | tee -a "$summary"
      for kernel in resident launches; do
        cp "$prep" "$gb/alone-$kernel.h5"
        timed "groupbits-$kernel" "$exe/gavel" run --resume "$gb/alone-$kernel.h5" --set run.backend=cuda \
          --set run.step_kernel=$kernel --until-strain "$strain"
      done
      reference=$(state "$gb/alone-resident.h5" | sha256sum | cut -c1-16)
      note "gavel-gpu: groupbits alone, resident: final state sha256 $reference; launches: $(state "$gb/alone-launches.h5" | sha256sum | cut -c1-16)"
      same=0
      for s in $(seq 1 "$k"); do
        [ "$(state "$gb/group/sample-seed$(printf %04d "$s").h5" | sha256sum | cut -c1-16)" = "$reference" ] && same=$((same + 1))
      done
      note "gavel-gpu: groupbits: $same of $k grouped samples end in the state of the sample alone"
      ;;
    crosscard)
      preset=${GAVEL_CROSSCARD_PRESET:-D5kFc5} seed=${GAVEL_CROSSCARD_SEED:-2}
      name="$preset-seed$(printf %04d "$seed")-cuda"
      timed crosscard "$exe/gavel" run "$preset" --out "$out/$name.h5" --overwrite --set run.seed="$seed" \
        --set run.backend=cuda --max-wall-time "${GAVEL_CROSSCARD_SECONDS:-200}"
      grep -E "^gavel: " "$out/crosscard.log" | tail -n 6 | tee -a "$summary"
      [ -f "$out/$name.h5" ] && echo "$name.h5" >> "$out/.returned"
      ;;
    chain)
      # one run on Cuda, started or resumed, for the rest of the call; the full run file, its
      # ledger and log come back in results.tar.gz (sha256 in the summary), to be resumed by the
      # next call on a warm machine (the file stays in build-gpu/runs), from .gpu-bin/runs/ on a
      # fresh one, or on another backend
      preset=${GAVEL_CHAIN_PRESET:-D5kSc5} seed=${GAVEL_CHAIN_SEED:-1}
      name=$(printf '%s-seed%04d' "$preset" "$seed")
      limit=$(( call_start + ${GAVEL_CALL_SECONDS:-570} - $(date +%s) - 10 ))
      kernel=${GAVEL_REPRO_STEP_KERNEL:-resident}
      note "gavel-gpu: chain $name on Cuda (run.step_kernel=$kernel) for at most $limit s"
      timed chain python3 scripts/reproduce/reproduce.py run --gavel "$exe/gavel" --runs "$runs" \
        --presets "$preset" --seeds "$seed" --backend cuda --step-kernel "$kernel" \
        --budget "$limit" --chunk "$limit" --min-chunk 30 --jobs 1
      grep -E "^gavel: |steps/s" "$runs/$name.log" | tail -n 4 | tee -a "$summary"
      mkdir -p "$out/chain"
      [ -f "$runs/$name.h5" ] && (cd "$runs" && sha256sum "$name.h5") | tee -a "$summary"
      cp "$runs/$name.h5" "$runs/$name.ledger.jsonl" "$runs/$name.log" "$out/chain/" 2>/dev/null
      ;;
    wait)
      wait; note "gavel-gpu: background jobs done"; tail -n 5 "$out/fig1/summary.txt" 2>/dev/null | tee -a "$summary"
      ;;
    *) note "run-prebuilt.sh: unknown stage '$stage' (tests ci resident bench protocol fig1 production lprep consistency quickbench launches layouts reproduce ensemble groupbits crosscard chain wait)" ;;
  esac
done
wait
note "gavel-gpu: done $(date -u +%FT%TZ)"
# the device tool returns a few files only: everything but the summary, the production run
# file, and the run files named in GAVEL_RETURN_RUNS, goes into one archive
keep=(! -name summary.txt ! -name D2kSc5.h5 ! -name results.tar.gz ! -name .returned)
if [ -f "$out/.returned" ]; then while read -r name; do keep+=(! -path "./$name"); done < "$out/.returned"; fi
(cd "$out" && find . -type f "${keep[@]}" -print0 | tar --null -czf results.tar.gz -T - \
   && find . -type f "${keep[@]}" -delete && rm -f .returned && find . -mindepth 1 -type d -empty -delete)
# the device tool returns files of at most 16 MiB: a larger archive comes back in parts
# (here: cat results.tar.gz.part-* > results.tar.gz)
if [ "$(stat -c %s "$out/results.tar.gz")" -gt $((15 * 1024 * 1024)) ]; then
  (cd "$out" && split -b 15m -d results.tar.gz results.tar.gz.part- && rm results.tar.gz)
fi
