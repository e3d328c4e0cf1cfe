#!/usr/bin/env python3
"""The warning for a single run on the resident step on a host backend of several threads.

The resident step is one team per sample, and a team on OpenMP is one thread: a single run on
it leaves the other threads idle. A run made on Cuda with the resident step and resumed on
OpenMP keeps the key from its run file, so `gavel run` says so, and names the way out.

1. `gavel run ci --set run.backend=openmp --set run.step_kernel=resident` with OMP_NUM_THREADS=2
   (stopped at the start of loading, --stop-at-step 0) warns, naming the key, OpenMP and the
   two threads.
2. Its `--resume` (the key from the file) warns again; `--resume --set
   run.step_kernel=launches` does not; with OMP_NUM_THREADS=1 neither does the resident step.
3. The launches' run and the resident run end in the same state, bit for bit (the warning's
   "with the same bits").

Usage: step_kernel_warning_test.py GAVEL WORKDIR
"""
import os
import subprocess
import sys

import h5py

WARNING = 'gavel: warning: run.step_kernel = "resident" runs this sample on one of OpenMP\'s'


def run(cmd, threads):
    print("+", f"OMP_NUM_THREADS={threads}", " ".join(cmd), flush=True)
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_PROC_BIND="false")
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    print(done.stdout, end="")
    print(done.stderr, end="")
    if done.returncode != 0:
        raise SystemExit(f"FAIL: exit status {done.returncode}")
    return done.stderr


def main():
    gavel, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    resident, launches = os.path.join(work, "resident.h5"), os.path.join(work, "launches.h5")
    base = [gavel, "run", "ci", "--overwrite", "--set", "run.backend=openmp",
            "--set", "loading.until_strain=0.0003"]
    failures = []

    def expect(stderr, wanted, what):
        if (WARNING in stderr) != wanted:
            failures.append(f"{what}: the warning {'missing' if wanted else 'printed'}")
        elif wanted and "2 threads" not in stderr.split(WARNING, 1)[1].split("\n", 1)[0]:
            failures.append(f"{what}: the warning does not name the 2 threads")

    err = run(base + ["--set", "run.step_kernel=resident", "--out", resident,
                      "--stop-at-step", "0"], 2)
    expect(err, True, "a new run on the resident step, 2 threads")
    err = run([gavel, "run", "--resume", resident, "--stop-at-step", "2000"], 2)
    expect(err, True, "its resume, the key from the file, 2 threads")
    err = run([gavel, "run", "--resume", resident, "--stop-at-step", "4000"], 1)
    expect(err, False, "its resume, 1 thread")
    err = run([gavel, "run", "--resume", resident, "--set", "run.step_kernel=launches"], 2)
    expect(err, False, "its resume with --set run.step_kernel=launches, 2 threads")
    err = run(base + ["--set", "run.step_kernel=launches", "--out", launches], 2)
    expect(err, False, "a new run on the launches, 2 threads")

    with h5py.File(resident, "r") as a, h5py.File(launches, "r") as b:
        sa, sb = (f["checkpoint"][f["checkpoint"].attrs["current"]] for f in (a, b))
        if int(sa.attrs["step"]) != int(sb.attrs["step"]) or int(sa.attrs["step"]) <= 4000:
            failures.append(f"final checkpoints at steps {int(sa.attrs['step'])} and "
                            f"{int(sb.attrs['step'])} (expected one step, past 4000)")
        for name in ("x", "y", "vx", "vy", "omega"):
            if sa[name][()].tobytes() != sb[name][()].tobytes():
                failures.append(f"/checkpoint {name}: the resident run, resumed, and the "
                                "launches' run differ")
        for name in a["timeseries"]:
            if a["timeseries"][name][()].tobytes() != b["timeseries"][name][()].tobytes():
                failures.append(f"/timeseries/{name}: the two runs differ")
    for line in failures:
        print("FAIL:", line)
    if not failures:
        print("step_kernel_warning_test: ok")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
