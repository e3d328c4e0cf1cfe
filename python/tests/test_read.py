#!/usr/bin/env python3
"""gavel.open: run files into pandas, against the same files read with h5py.

- a synthetic run file (gavel-synthetic-run, 300 avalanches) and the short ci run of python.run:
  catalog and time series column by column (names, dtypes, values, units), root attributes,
  the configuration (nested dicts) against the values the run was given;
- the snapshot of the ci run: disks sorted by ID, positions, velocities, radii, strain and step,
  its contacts; a missing snapshot and a file that is not a run file raise gavel.Error;
- a file under an exclusive lock (what a writing run holds) is refused with the message of
  `gavel info`, and read once the lock is gone.

Usage: test_read.py --gavel GAVEL --synthetic GAVEL_SYNTHETIC_RUN --run-file RUN.h5 --work DIR
"""
import argparse
import math
import os
import subprocess
import sys

import h5py
import numpy as np

import gavel

failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message, flush=True)
    if not condition:
        failures.append(message)


def same_tables(path, run):
    with h5py.File(path, "r") as f:
        for group, frame in (("catalog", run.catalog), ("timeseries", run.timeseries)):
            names = sorted(k for k in f[group] if f[group][k].ndim == 1)
            ok = list(frame.columns) == names and len(frame) == f[group][names[0]].shape[0]
            for name in names:
                column = f[group][name][()]
                ok &= frame[name].dtype == column.dtype
                ok &= frame[name].to_numpy().tobytes() == column.tobytes()
                unit = f[group][name].attrs["unit"]
                ok &= run.units[group][name] == (unit.decode() if isinstance(unit, bytes) else unit)
                ok &= frame.attrs["units"][name] == run.units[group][name]
            check(ok, f"{os.path.basename(path)}: /{group} {len(frame)} rows x {len(names)} "
                      "columns = h5py's (names, dtypes, values, units)")
        attrs = run.attrs
        check(set(attrs) == set(f.attrs) and
              all(attrs[k] == (v.decode() if isinstance(v, bytes) else v)
                  for k, v in f.attrs.items()),
              f"{os.path.basename(path)}: {len(attrs)} root attributes = h5py's")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--gavel", required=True)
    parser.add_argument("--synthetic", required=True)
    parser.add_argument("--run-file", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)

    synthetic = os.path.join(args.work, "synthetic.h5")
    subprocess.run([args.synthetic, synthetic, "--events", "300", "--seed", "3"], check=True,
                   stdout=subprocess.DEVNULL)
    with gavel.open(synthetic) as run:
        same_tables(synthetic, run)
        check(len(run.catalog) == 300 and run.units["catalog"]["energy_drop"] == "J",
              f"synthetic: 300 avalanches, energy_drop in {run.units['catalog']['energy_drop']}")

    path = args.run_file
    with gavel.open(path) as run:
        same_tables(path, run)
        c = run.config
        check(c["run"]["preset"] == "ci" and c["loading"]["until_strain"] == 5e-4 and
              c["output"]["snapshot_strains"] == [2.5e-4] and c["sample"]["particles"] == 200,
              f"config: preset {c['run']['preset']}, loading.until_strain "
              f"{c['loading']['until_strain']}, output.snapshot_strains "
              f"{c['output']['snapshot_strains']}, sample.particles {c['sample']['particles']}")
        check(run.snapshot_count == 1 and len(run) == 1, f"{run.snapshot_count} snapshot")
        s = run.snapshot(0)
        with h5py.File(path, "r") as f:
            g = f["snapshots/0"]
            position, velocity, radius = g["position"][()], g["velocity"][()], g["radius"][()]
            contacts = g["contacts"][()]
            strain, step = float(g.attrs["strain_y"]), int(g.attrs["step"])
        check(list(s["id"]) == list(range(200)) and np.array_equal(s[["x", "y"]], position) and
              np.array_equal(s[["vx", "vy"]], velocity) and np.array_equal(s["radius"], radius),
              "snapshot 0: 200 disks by ID, positions, velocities, radii = h5py's")
        check(s.attrs["strain_y"] == strain and 2.5e-4 <= strain < 2.6e-4 and
              s.attrs["step"] == step > 0,
              f"snapshot 0: eps_y {s.attrs['strain_y']:.6g}, step {s.attrs['step']}")
        pairs = run.snapshot_contacts(0)
        check(len(pairs) == contacts.shape[0] > 0 and bool((pairs["i"] < pairs["j"]).all()) and
              bool((pairs["overlap"] > 0).all()),
              f"snapshot 0: {len(pairs)} contacts, i < j, overlaps > 0")
        try:
            run.snapshot(1)
            check(False, "snapshot 1: no error")
        except gavel.Error as error:
            check("no snapshot 1" in str(error), f"snapshot 1: {error}")

    plain = os.path.join(args.work, "plain.h5")
    with h5py.File(plain, "w") as f:
        f["x"] = np.arange(3)
    try:
        gavel.open(plain)
        check(False, "a plain HDF5 file: no error")
    except gavel.Error as error:
        check("not a gavel run file" in str(error), f"a plain HDF5 file: {error}")

    # a writer's lock: flock(LOCK_EX) held by another process, as `gavel run` holds it
    holder = subprocess.Popen(
        [sys.executable, "-c",
         "import fcntl, sys; f = open(sys.argv[1], 'rb'); fcntl.flock(f, fcntl.LOCK_EX); "
         "print('locked', flush=True); sys.stdin.read()", path],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        check(holder.stdout.readline().strip() == "locked", "another process holds LOCK_EX")
        try:
            gavel.open(path)
            check(False, "a file being written: opened")
        except gavel.Error as error:
            info = subprocess.run([args.gavel, "info", path], capture_output=True, text=True)
            tail = str(error).split(": ", 1)[1]
            check("being written by another process" in str(error) and info.returncode != 0 and
                  tail in info.stderr,
                  f"a file being written: refused as gavel info refuses it: {error}")
    finally:
        holder.communicate("")
    with gavel.open(path) as run:
        check(run.attrs["finished"] == 1, "the lock gone: the file opens")
    print(f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
