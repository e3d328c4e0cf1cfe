#!/usr/bin/env python3
"""Interrupted and resumed equals uninterrupted, bit for bit.

Runs `gavel run ci` with the same configuration: once straight through; once stopped with
--stop-at-step and resumed; once interrupted by SIGTERM while loading (wherever the signal
lands) and resumed; and, with --other-backend B, once on Serial stopped with --stop-at-step and
resumed with `--set run.backend=B` (a run moved to another backend, or machine). The catalogs,
time series, traces and snapshots must be bitwise equal.

Usage: resume_test.py GAVEL WORKDIR [--until-strain X] [--stop-at-step N] [--other-backend B]
"""
import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np


def run(cmd, **kw):
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, **kw)


def snapshot_attributes_equal(a, b):
    """The step, eps_y, target strain and walls of every snapshot, bit for bit."""
    differences = []
    for k in a["snapshots"]:
        if k in b["snapshots"]:
            x, y = dict(a["snapshots"][k].attrs), dict(b["snapshots"][k].attrs)
            if sorted(x) != sorted(y) or any(np.asarray(x[n]).tobytes() !=
                                             np.asarray(y[n]).tobytes() for n in x):
                differences.append(f"/snapshots/{k} attributes: {x} vs {y}")
    return differences


def groups_equal(a, b, name):
    differences = []
    if sorted(a[name]) != sorted(b[name]):
        return [f"/{name} members differ: {sorted(a[name])} vs {sorted(b[name])}"]
    for key in a[name]:
        x, y = a[name][key], b[name][key]
        if isinstance(x, h5py.Group):
            differences += [f"{name}/{d}" for d in groups_equal(a[name], b[name], key)]
            continue
        x, y = x[()], y[()]
        if x.shape != y.shape or x.tobytes() != y.tobytes():
            differences.append(f"/{name}/{key}: shapes {x.shape} {y.shape}")
    return differences


def compare(reference, other):
    with h5py.File(reference, "r") as a, h5py.File(other, "r") as b:
        differences = []
        for g in ["catalog", "timeseries", "traces", "snapshots"]:
            differences += groups_equal(a, b, g)
        differences += snapshot_attributes_equal(a, b)
        events = len(a["catalog/index"])
        rows = len(a["timeseries/step"])
    return differences, events, rows


def main():
    gavel, work = sys.argv[1], sys.argv[2]
    until = "0.00175"
    stop_at = "430800"
    other_backend = None
    for i, arg in enumerate(sys.argv):
        if arg == "--other-backend":
            other_backend = sys.argv[i + 1]
        if arg == "--until-strain":
            until = sys.argv[i + 1]
        if arg == "--stop-at-step":
            stop_at = sys.argv[i + 1]
    os.makedirs(work, exist_ok=True)
    base = [gavel, "run", "ci", "--overwrite", "--set", f"loading.until_strain={until}"]
    straight = os.path.join(work, "straight.h5")
    stopped = os.path.join(work, "stopped.h5")
    signalled = os.path.join(work, "signalled.h5")
    run(base + ["--out", straight, "-q"])

    run(base + ["--out", stopped, "-q", "--stop-at-step", stop_at])
    run([gavel, "run", "--resume", stopped, "-q"])

    # SIGTERM a few seconds into the loading stage
    process = subprocess.Popen(base + ["--out", signalled], stderr=subprocess.PIPE, text=True)
    for line in process.stderr:
        print(line, end="")
        if line.startswith("gavel: prepared"):
            break
    time.sleep(2.0)
    process.send_signal(signal.SIGTERM)
    rest, _ = process.communicate()
    print(rest, end="")
    print(f"interrupted run exited with status {process.returncode}")
    if process.returncode not in (0, 143):  # 143 = 128 + SIGTERM
        print("FAIL: the interrupted run did not stop cleanly")
        return 1
    if process.returncode == 143:
        run([gavel, "run", "--resume", signalled, "-q"])

    others = [stopped, signalled]
    if other_backend:
        moved = os.path.join(work, f"moved-{other_backend}.h5")
        run(base + ["--out", moved, "-q", "--stop-at-step", stop_at, "--set", "run.backend=serial"])
        r = run([gavel, "run", "--resume", moved, "--set", f"run.backend={other_backend}"],
                capture_output=True, text=True)
        resuming = [l for l in r.stderr.splitlines() if l.startswith("gavel: resuming")]
        print(resuming[0] if resuming else r.stderr)
        if not resuming or not resuming[0].lower().endswith(f" on {other_backend.lower()}"):
            print(f"FAIL: the resume did not say it ran on {other_backend}")
            return 1
        others.append(moved)

    failed = False
    for other in others:
        differences, events, rows = compare(straight, other)
        print(f"{os.path.basename(other)} vs {os.path.basename(straight)}: {events} avalanches, "
              f"{rows} time-series rows, {len(differences)} differing datasets")
        for d in differences:
            print("  DIFF", d)
        failed = failed or bool(differences)
    with h5py.File(straight, "r") as f:
        if len(f["catalog/index"]) < 2:
            print("FAIL: the test run needs at least 2 avalanches to compare catalogs")
            failed = True
    print("FAIL" if failed else "resumed runs are bitwise identical to the uninterrupted run")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
