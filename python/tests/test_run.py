#!/usr/bin/env python3
"""gavel.run: `gavel run` in-process.

- a short ci run (loading.until_strain 5e-4, a snapshot at 2.5e-4) with a progress callback:
  called in preparation and loading, strain and events non-decreasing; the file is bit for bit
  the one `gavel run` writes with the same --set (catalog, time series, snapshot);
- a KeyboardInterrupt raised by the callback during loading stops the run with a checkpoint and
  is raised by gavel.run; gavel.resume then finishes it, bit for bit the uninterrupted run;
- SIGINT (Ctrl-C) during loading does the same (KeyboardInterrupt, resumable file), and
  Python's own SIGINT handling is back afterwards;
- a bad key or value raises ValueError (gavel.Error) with the configuration's message; an
  existing file without overwrite, or one open in gavel.open, is refused; a second run started
  from the progress callback is refused (and its error stops the first).
The run file of the first run is left in WORK/run.h5 for python.read.

Usage: test_run.py --gavel GAVEL --synthetic GAVEL_SYNTHETIC_RUN --work DIR
"""
import argparse
import math
import os
import signal
import subprocess
import sys

import h5py
import numpy as np

import gavel

failures = []
SETTINGS = {"loading.until_strain": 5e-4, "output.snapshot_strains": [2.5e-4]}


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message, flush=True)
    if not condition:
        failures.append(message)


def same_runs(a, b):
    """Whether two run files hold the same catalog, time series and snapshots, bit for bit."""
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        for group in ("catalog", "timeseries", "snapshots/0"):
            if sorted(fa[group]) != sorted(fb[group]):
                return False
            for name in fa[group]:
                x, y = fa[group][name][()], fb[group][name][()]
                if x.shape != y.shape or x.tobytes() != y.tobytes():
                    return False
        return fa.attrs["steps"] == fb.attrs["steps"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--gavel", required=True)
    parser.add_argument("--synthetic", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    path = os.path.join(args.work, "run.h5")

    # 1. a short run with a progress callback
    reports = []
    returned = gavel.run("ci", out=path, set=SETTINGS, progress=reports.append, overwrite=True,
                         quiet=True, progress_interval=0.2)
    loading = [r for r in reports if r["stage"] == "loading"]
    preparing = [r for r in reports if r["stage"] != "loading"]
    check(returned == path, f"gavel.run returned {returned!r}")
    check(len(preparing) > 0 and all(math.isnan(r["strain"]) and r["events"] == -1
                                     for r in preparing),
          f"progress: {len(preparing)} preparation reports (stages "
          f"{sorted(set(r['stage'] for r in preparing))})")
    strains = [r["strain"] for r in loading]
    events = [r["events"] for r in loading]
    check(len(loading) >= 2 and strains == sorted(strains) and events == sorted(events) and
          0 < strains[-1] <= 5.1e-4 and all(r["steps_per_second"] > 0 for r in loading[1:]),
          f"progress: {len(loading)} loading reports, eps_y {strains[0]:.3g} ... "
          f"{strains[-1]:.3g}, events {events[-1]}, {loading[-1]['steps_per_second']:.0f} steps/s")
    keys = {"stage", "step", "strain", "events", "steps_per_second", "fraction", "elapsed"}
    check(set(reports[0]) == keys, f"progress dict keys {sorted(reports[0])}")
    with gavel.open(path) as run:
        attrs = run.attrs
    check(attrs["finished"] == 1 and attrs["preset"] == "ci",
          f"run file: finished {attrs['finished']}, {attrs['avalanches']} avalanches, "
          f"{attrs['steps']} steps")

    # 1b. the same run through the gavel executable: the same bits
    cli = os.path.join(args.work, "cli.h5")
    sets = sum((["--set", a] for a in gavel._assignments(SETTINGS)), [])
    subprocess.run([args.gavel, "run", "ci", "--out", cli, "--overwrite", "--quiet"] + sets,
                   check=True)
    check(same_runs(path, cli), "gavel.run and `gavel run` wrote the same catalog, time series, "
                                "snapshot and step count")

    # 2. KeyboardInterrupt from the callback during loading, then gavel.resume
    interrupted = os.path.join(args.work, "interrupted.h5")

    def stop_in_loading(report):
        if report["stage"] == "loading" and report["step"] >= 20000:
            raise KeyboardInterrupt("stop from the callback")

    try:
        gavel.run("ci", out=interrupted, set=SETTINGS, progress=stop_in_loading, overwrite=True,
                  quiet=True, progress_interval=0.2)
        check(False, "KeyboardInterrupt from the callback: gavel.run returned")
    except KeyboardInterrupt as error:
        check(str(error) == "stop from the callback",
              f"KeyboardInterrupt from the callback raised by gavel.run ({error})")
    with gavel.open(interrupted) as run:
        a = run.attrs
        checkpoint = int(run._h5()["checkpoint"].attrs["step"])
    check(a["finished"] == 0 and checkpoint >= 20000 and checkpoint == a["steps"],
          f"interrupted file: finished {a['finished']}, checkpoint at step {checkpoint}")
    gavel.resume(interrupted, quiet=True)
    check(same_runs(path, interrupted), "interrupted + gavel.resume = the uninterrupted run, bit "
                                        "for bit")

    # 3. SIGINT (Ctrl-C) during loading
    signalled = os.path.join(args.work, "sigint.h5")

    def ctrl_c(report):
        if report["stage"] == "loading":
            os.kill(os.getpid(), signal.SIGINT)

    try:
        gavel.run("ci", out=signalled, set=SETTINGS, progress=ctrl_c, overwrite=True, quiet=True,
                  progress_interval=0.2)
        check(False, "SIGINT: gavel.run returned")
    except KeyboardInterrupt as error:
        check("gavel.resume" in str(error), f"SIGINT: KeyboardInterrupt ({error})")
    info = subprocess.run([args.gavel, "info", signalled], capture_output=True, text=True)
    check(info.returncode == 0 and "checkpoint" in info.stdout,
          f"SIGINT: gavel info reads {os.path.basename(signalled)} (exit {info.returncode})")
    try:
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # the handler runs between bytecodes
            pass
        check(False, "after the run, SIGINT no longer raises KeyboardInterrupt")
    except KeyboardInterrupt:
        check(True, "after the run, SIGINT raises KeyboardInterrupt again (Python's handler)")

    # 4. bad input
    for overrides, expected in (({"loading.nonsense": 1}, "loading.nonsense"),
                                ({"loading.strain_rate": -1.0}, "loading.strain_rate")):
        try:
            gavel.run("ci", out=os.path.join(args.work, "bad.h5"), set=overrides, quiet=True)
            check(False, f"{overrides}: no error")
        except ValueError as error:
            check(expected in str(error) and isinstance(error, gavel.Error),
                  f"{overrides}: ValueError: {error}")
    try:
        gavel.run("ci", out=path, set=SETTINGS, quiet=True)
        check(False, "existing file without overwrite: no error")
    except gavel.Error as error:
        check(path in str(error), f"existing file without overwrite: {error}")
    with gavel.open(path):
        try:
            gavel.run("ci", out=path, set=SETTINGS, quiet=True, overwrite=True)
            check(False, "a file open in gavel.open was overwritten")
        except gavel.Error as error:
            check("in use" in str(error), f"a file open in gavel.open: {error}")
    # one run at a time: a second one from the callback is refused, which stops the first
    def nested(report):
        gavel.run("ci", out=os.path.join(args.work, "nested.h5"), quiet=True)

    try:
        gavel.run("ci", out=os.path.join(args.work, "outer.h5"), progress=nested, quiet=True,
                  overwrite=True)
        check(False, "a run from the progress callback: no error")
    except gavel.Error as error:
        check("one run at a time" in str(error) and
              not os.path.exists(os.path.join(args.work, "nested.h5")),
              f"a run from the progress callback: {error}")
    print(f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
