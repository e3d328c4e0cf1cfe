#!/usr/bin/env python3
"""--max-wall-time and the checkpoint at the start of loading, against the uninterrupted run.

1. `--stop-at-step 0` stops right after the checkpoint written at the start of loading (the
   prepared sample); its resume must give the uninterrupted run's catalog, time series and
   traces bit for bit.
2. `--max-wall-time T`, with T the preparation's time plus half the loading's, must stop during
   loading with exit status 75, a checkpoint and finished = 0, and its resume must again give
   the uninterrupted run bit for bit.
3. A limit that runs out during the preparation fails with a message naming --max-wall-time;
   zero, negative and NaN limits are refused before anything is written.

Usage: wall_time_test.py GAVEL WORKDIR
"""
import os
import shutil
import subprocess
import sys
import time

import h5py

from resume_test import compare

EXIT_OUT_OF_WALL_TIME = 75


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    start = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True)
    print(done.stdout, end="")
    print(done.stderr, end="")
    return done, time.monotonic() - start


def main():
    gavel, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    base = [gavel, "run", "ci", "--overwrite", "--set", "loading.until_strain=0.00175"]
    straight, prepared, limited = (os.path.join(work, n) for n in
                                   ("straight.h5", "prepared.h5", "limited.h5"))
    failures = []

    done, straight_seconds = run(base + ["--out", straight, "-q"])
    if done.returncode != 0:
        print("FAIL: the uninterrupted run failed")
        return 1

    # 1. the checkpoint at the start of loading; over an old run file (--overwrite), which the
    # stopped run replaces: a later --resume of the name continues the new run, not the old one
    shutil.copyfile(straight, prepared)
    done, prepare_seconds = run(base + ["--out", prepared, "-q", "--stop-at-step", "0"])
    with h5py.File(prepared, "r") as f:
        step = int(f["checkpoint"].attrs["step"]) if "checkpoint" in f else -1
        rows = len(f["timeseries/step"])
    if done.returncode != 0 or step != 0 or rows != 0:
        failures.append(f"--stop-at-step 0: exit {done.returncode}, checkpoint at step {step}, "
                        f"{rows} time-series rows (expected 0, 0, 0)")
    done, _ = run([gavel, "run", "--resume", prepared, "-q"])
    differences, events, rows = compare(straight, prepared)
    print(f"resumed from the start of loading: {events} avalanches, {rows} rows, "
          f"{len(differences)} differing datasets")
    failures += [f"resumed from step 0: {d}" for d in differences]
    if events < 2:
        failures.append("the test run needs at least 2 avalanches")

    # 2. a wall-time limit that falls during loading: the preparation's time (measured above)
    # plus half the loading's (the uninterrupted run less its preparation), so that the limit
    # falls mid-loading however fast this build and machine run
    loading_seconds = max(straight_seconds - prepare_seconds, 0.0)
    print(f"preparation {prepare_seconds:.2f} s, loading {loading_seconds:.2f} s", flush=True)
    if loading_seconds < 1.0:
        failures.append(f"the test run's loading takes {loading_seconds:.2f} s: too short to "
                        "stop in its middle (expected at least 1 s)")
    for limit in (prepare_seconds + 0.5 * loading_seconds,
                  2.0 * prepare_seconds + 0.5 * loading_seconds):
        done, seconds = run(base + ["--out", limited, "--max-wall-time", f"{limit:.2f}"])
        if "ran out during" not in done.stderr:
            break
        print(f"(the preparation took longer than {limit:.1f} s this time; once more)")
    if done.returncode != EXIT_OUT_OF_WALL_TIME or "stopped at the wall-time limit" not in done.stderr:
        failures.append(f"--max-wall-time {limit:.1f}: exit {done.returncode} (expected "
                        f"{EXIT_OUT_OF_WALL_TIME} and 'stopped at the wall-time limit')")
    elif seconds > limit + 0.5:  # what the process takes to start and to be waited for
        failures.append(f"--max-wall-time {limit:.1f}: the command took {seconds:.1f} s")
    with h5py.File(limited, "r") as f:
        finished = int(f.attrs.get("finished", -1))
        stopped_at = int(f["checkpoint"].attrs["step"]) if "checkpoint" in f else -1
    print(f"stopped at step {stopped_at} after {seconds:.1f} s (limit {limit:.1f} s)")
    if finished != 0 or stopped_at <= 0:
        failures.append(f"after the wall-time stop: finished = {finished}, checkpoint step "
                        f"{stopped_at} (expected 0 and > 0)")
    done, _ = run([gavel, "run", "--resume", limited, "-q"])
    differences, events, rows = compare(straight, limited)
    print(f"resumed after the wall-time stop: {events} avalanches, {rows} rows, "
          f"{len(differences)} differing datasets")
    failures += [f"resumed after the wall-time stop: {d}" for d in differences]

    # 3. limits that cannot be met or are not limits
    done, _ = run(base + ["--out", os.path.join(work, "short.h5"), "--max-wall-time", "0.001"])
    if done.returncode == 0 or "--max-wall-time ran out during" not in done.stderr:
        failures.append(f"--max-wall-time 0.001: exit {done.returncode}, expected an error "
                        "naming --max-wall-time")
    for bad in ("0", "-5", "nan"):
        out = os.path.join(work, f"bad{bad}.h5")
        done, _ = run(base + ["--out", out, "--max-wall-time", bad])
        if done.returncode == 0 or "is not a positive number of seconds" not in done.stderr \
                or os.path.exists(out):
            failures.append(f"--max-wall-time {bad}: exit {done.returncode}, file written "
                            f"{os.path.exists(out)}; expected a named error and no file")

    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("wall-time stops and the start-of-loading checkpoint resume bitwise")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
