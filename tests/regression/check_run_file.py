#!/usr/bin/env python3
"""Reads a gavel run file with h5py and checks it against shared/spec/format.md: root
attributes, groups, every column of /timeseries and /catalog present with its `unit` and
`description`, equal column lengths per group, traces, checkpoint. With --expect, also checks
the results of a run: avalanche count, energy residual, servo error.

Usage: check_run_file.py RUN.h5 [--min-avalanches N] [--max-residual X] [--max-servo-error X]
"""
import argparse
import sys

import h5py
import numpy as np

ROOT_ATTRIBUTES = ["format", "format_version", "gavel_version", "git_commit", "created",
                   "backend", "preset", "seed"]
TIMESERIES = {"step": "1", "time": "s", "strain_x": "1", "strain_y": "1", "strain_v": "1",
              "stress_x": "N/m", "stress_y": "N/m", "porosity": "1", "elastic_energy": "J",
              "kinetic_energy": "J", "friction_dissipation": "J", "damping_dissipation": "J",
              "work_x": "J", "work_y": "J", "energy_residual": "J", "coordination": "1",
              "coordination_mechanical": "1", "rigidity_ratio": "1", "anisotropy": "1",
              "driving": "1"}
CATALOG = {"index": "1", "step0": "1", "time0": "s", "strain_y0": "1", "strain_x0": "1",
           "stress_y_minus": "N/m", "stress_y_plus": "N/m", "stress_y_resume": "N/m",
           "stress_x0": "N/m", "duration": "s", "duration_stress": "s", "energy_drop": "J",
           "stress_drop": "N/m", "kinetic_peak": "J", "kinetic_max": "J",
           "kinetic_reference": "J", "friction_dissipation": "J", "damping_dissipation": "J",
           "dissipation": "J", "work_x": "J", "work_x_relax": "J",
           "energy_drop_squared": "J^2/s", "relaxation_time": "s", "coordination0": "1",
           "rigidity_ratio0": "1", "anisotropy0": "1", "restart_artefact": "1"}
TRACE = ["time", "kinetic_energy", "elastic_energy", "friction_dissipation",
         "damping_dissipation", "work_x", "work_y", "stress_y", "strain_y", "driving"]
SAMPLE_ATTRIBUTES = ["N", "porosity0", "friction_compaction", "width0", "height0", "mean_mass"]

failures = []


def fail(message):
    failures.append(message)
    print("FAIL:", message)


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def check_columns(group, expected, name):
    lengths = set()
    for column, unit in expected.items():
        if column not in group:
            fail(f"/{name}/{column} is missing")
            continue
        d = group[column]
        if "unit" not in d.attrs:
            fail(f"/{name}/{column} has no unit attribute")
        elif text(d.attrs["unit"]) != unit:
            fail(f"/{name}/{column} has unit {text(d.attrs['unit'])!r}, format.md says {unit!r}")
        if "description" not in d.attrs or not text(d.attrs["description"]):
            fail(f"/{name}/{column} has no description")
        if d.ndim != 1 or d.maxshape[0] is not None or d.chunks is None:
            fail(f"/{name}/{column} is not a 1-D chunked extendible column")
        lengths.add(d.shape[0])
    for column in group:  # extra columns must carry units too
        if "unit" not in group[column].attrs:
            fail(f"/{name}/{column} (extra) has no unit attribute")
    if len(lengths) > 1:
        fail(f"/{name} columns have unequal lengths {sorted(lengths)}")
    return lengths.pop() if lengths else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("--min-avalanches", type=int, default=0)
    parser.add_argument("--max-residual", type=float, default=None)
    parser.add_argument("--max-servo-error", type=float, default=None)
    args = parser.parse_args()
    with h5py.File(args.run, "r") as f:
        for a in ROOT_ATTRIBUTES:
            if a not in f.attrs:
                fail(f"root attribute {a} is missing")
        if text(f.attrs.get("format", "")) != "gavel-run":
            fail("root attribute format is not gavel-run")
        if "config/toml" not in f or "[loading]" not in text(f["config/toml"][()]):
            fail("/config/toml does not hold the resolved configuration")
        for a in SAMPLE_ATTRIBUTES:
            if a not in f["sample"].attrs:
                fail(f"/sample attribute {a} is missing")
        for d in ["radius", "position0"]:
            if d not in f["sample"] or "unit" not in f["sample"][d].attrs:
                fail(f"/sample/{d} missing or without unit")
        rows = check_columns(f["timeseries"], TIMESERIES, "timeseries")
        events = check_columns(f["catalog"], CATALOG, "catalog")
        print(f"{args.run}: {rows} time-series rows, {events} avalanches, every column with its unit")
        for k in f["traces"]:
            t = f["traces"][k]
            for c in TRACE:
                if c not in t or "unit" not in t[c].attrs:
                    fail(f"/traces/{k}/{c} missing or without unit")
        if "checkpoint" not in f or "current" not in f["checkpoint"].attrs:
            fail("no /checkpoint with a current slot")
        if events < args.min_avalanches:
            fail(f"{events} avalanches, at least {args.min_avalanches} expected")
        if events:
            c = f["catalog"]
            if not np.all(np.diff(c["time0"][:]) > 0):
                fail("catalog not in onset order")
            if not np.all(c["relaxation_time"][:] >= c["duration"][:]):
                fail("an avalanche lasts longer than its relaxation")
            d = c["dissipation"][:]
            if not np.allclose(d, c["friction_dissipation"][:] + c["damping_dissipation"][:], rtol=1e-12, atol=0):
                fail("dissipation != friction + damping dissipation")
        residual = abs(float(f.attrs["energy_residual_relative"]))
        servo = float(f.attrs["servo_error_max"])
        print(f"energy residual / work = {residual:.3g}, servo error max = {servo:.3g}, "
              f"rms = {float(f.attrs['servo_error_rms']):.3g}")
        if args.max_residual is not None and not residual < args.max_residual:
            fail(f"energy residual {residual} of the input work, expected < {args.max_residual}")
        if args.max_servo_error is not None and not servo < args.max_servo_error:
            fail(f"servo error {servo}, expected < {args.max_servo_error}")
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
