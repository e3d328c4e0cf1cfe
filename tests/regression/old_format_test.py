#!/usr/bin/env python3
"""A run file written by an earlier gavel still reads and resumes.

tests/data/run-format1-ci40.h5 is a run file of format_version 1, committed as it was written
by gavel 0.1.0 (commit dd00fb69a28b) with

    gavel run ci --out run-format1-ci40.h5 --set sample.particles=40 \\
        --set output.snapshot_intervals=1 --set "output.traces=[0]" \\
        --set output.trace_before=200 --until-strain 0.0003

(40 disks, stopped at eps_y = 3e-4 with a checkpoint: 131 time-series rows, 11 avalanches, one
trace, one snapshot). It is never rewritten when the format changes: a later gavel must
- describe it (`gavel info`: format version 1, the counts above),
- analyse it (`gavel analyze --format json`: the 11 events),
- export its reduced catalog (`gavel export --format catalog`), whose /catalog columns equal
  the file's bit for bit,
- resume a copy of it (`gavel run --resume`) to eps_y = 1e-3, keeping the 11 rows it had and
  adding new ones.

Usage: old_format_test.py GAVEL FILE WORKDIR
"""
import json
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

EVENTS = 11
ROWS = 131


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    done = subprocess.run(cmd, capture_output=True, text=True)
    print(done.stdout, end="")
    print(done.stderr, end="")
    if done.returncode != 0:
        raise SystemExit(f"old_format_test: exit status {done.returncode}: {' '.join(cmd)}")
    return done


def check(condition, message):
    if not condition:
        raise SystemExit(f"old_format_test: FAILED: {message}")
    print(f"ok: {message}")


def main():
    gavel, committed, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    old = os.path.join(work, "old.h5")
    shutil.copyfile(committed, old)
    os.chmod(old, 0o644)

    info = run([gavel, "info", old]).stdout
    check("format version 1," in info, "gavel info reads format version 1")
    check(f"timeseries: {ROWS} rows; catalog: {EVENTS} avalanches" in info,
          f"gavel info counts {ROWS} rows and {EVENTS} avalanches")
    check("checkpoint: slot" in info, "gavel info finds a resumable checkpoint")

    report = os.path.join(work, "old.json")
    done = subprocess.run([gavel, "analyze", old, "--format", "json", "--out", report,
                           "--overwrite"], capture_output=True, text=True)
    print(done.stdout, done.stderr, end="")
    check(done.returncode in (0, 1), "gavel analyze reads it (0, or 1: too few events to fit)")
    text = json.dumps(json.load(open(report)))
    check(f'"events": {EVENTS}' in text, f"gavel analyze counts {EVENTS} events")

    reduced = os.path.join(work, "old-reduced.h5")
    run([gavel, "export", old, "--format", "catalog", "--out", reduced, "--overwrite"])
    with h5py.File(old, "r") as a, h5py.File(reduced, "r") as b:
        names = sorted(a["catalog"].keys())
        check(len(names) > 0 and sorted(b["catalog"].keys()) == names,
              f"the reduced file has the {len(names)} catalog columns")
        for name in names:
            x, y = a["catalog"][name][()], b["catalog"][name][()]
            if not (x.shape == y.shape and x.tobytes() == y.tobytes()):
                raise SystemExit(f"old_format_test: FAILED: /catalog/{name} differs in the export")
        print(f"ok: /catalog exported bit for bit ({len(names)} columns x {EVENTS} rows)")
        before = {name: a["catalog"][name][()] for name in names}

    run([gavel, "run", "--resume", old, "--until-strain", "0.001", "--quiet"])
    with h5py.File(old, "r") as f:
        check(float(f.attrs["final_strain_y"]) >= 0.001 - 1e-9,
              "the resumed run reached eps_y = 1e-3")
        n = f["catalog/index"].shape[0]
        check(n > EVENTS, f"the resumed run has {n} > {EVENTS} avalanches")
        for name, x in before.items():
            y = f["catalog"][name][:EVENTS]
            if not np.array_equal(x.view(np.uint8), y.view(np.uint8)):
                raise SystemExit(f"old_format_test: FAILED: /catalog/{name} rows changed on resume")
        print(f"ok: the {EVENTS} rows written before the resume are unchanged")
    return 0


if __name__ == "__main__":
    sys.exit(main())
