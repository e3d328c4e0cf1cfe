#!/usr/bin/env python3
"""Reads a gavel run file with h5py and checks it against the run-file schema (the JSON that
`gavel_format_reference --json` writes from core/RunFileSchema.hpp, the tables of
docs/format.md): root attributes, groups, every column of /timeseries, /catalog and each
/traces/<k> present with the schema's type, `unit` and `description`, equal column lengths per
group, checkpoint. With --expect, also checks the results of a run: avalanche count, energy
residual, servo error.

The sample's metadata against the disks and the configuration: /sample mean_mass equals the
mean of the checkpoint's masses and the configuration's <m> = mean_mass_over_stiffness k_n, and
rate_parameter_S equals strain_rate sqrt(mean_mass_over_stiffness); porosity_target_missed is 1
exactly when porosity0 misses porosity_target by more than porosity_tolerance, and then the
warning is in /sample and in `gavel info` (with --gavel).

Usage: check_run_file.py RUN.h5 --schema SCHEMA.json [--min-avalanches N] [--max-residual X] [--max-servo-error X]
                         [--gavel GAVEL] [--expect-porosity-warning yes|no]
"""
import argparse
import json
import re
import subprocess
import sys

import h5py
import numpy as np

ROOT_ATTRIBUTES = ["format", "format_version", "gavel_version", "git_commit", "created",
                   "backend", "preset", "seed"]
SAMPLE_ATTRIBUTES = ["N", "porosity0", "friction_compaction", "width0", "height0", "mean_mass"]

failures = []


def fail(message):
    failures.append(message)
    print("FAIL:", message)


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


DTYPES = {"int64": np.int64, "float64": np.float64}


def check_columns(group, table, name):
    """The columns of `group` against the schema's `table`; returns their common length."""
    lengths = set()
    for spec in table["columns"]:
        column, unit = spec["name"], spec["unit"]
        if column not in group:
            fail(f"/{name}/{column} is missing")
            continue
        d = group[column]
        if d.dtype != DTYPES[spec["type"]]:
            fail(f"/{name}/{column} is {d.dtype}, the schema says {spec['type']}")
        if "unit" not in d.attrs:
            fail(f"/{name}/{column} has no unit attribute")
        elif text(d.attrs["unit"]) != unit:
            fail(f"/{name}/{column} has unit {text(d.attrs['unit'])!r}, the schema says {unit!r}")
        if "description" not in d.attrs or text(d.attrs["description"]) != spec["description"]:
            fail(f"/{name}/{column} has not the schema's description {spec['description']!r}")
        if d.ndim != 1 or d.maxshape[0] is not None or d.chunks is None:
            fail(f"/{name}/{column} is not a 1-D chunked extendible column")
        lengths.add(d.shape[0])
    for column in group:  # extra columns must carry units too
        if "unit" not in group[column].attrs:
            fail(f"/{name}/{column} (extra) has no unit attribute")
    if len(lengths) > 1:
        fail(f"/{name} columns have unequal lengths {sorted(lengths)}")
    return lengths.pop() if lengths else 0


def config_value(toml, section, key):
    block = re.search(r"^\[%s\]\n(.*?)(?=^\[|\Z)" % re.escape(section), toml, re.S | re.M)
    match = re.search(r"^%s\s*=\s*([^\s#]+)" % re.escape(key), block.group(1), re.M) if block else None
    return float(match.group(1)) if match else None


def check_sample(f, args):
    s = f["sample"].attrs
    toml = text(f["config/toml"][()])
    ratio = config_value(toml, "sample", "mean_mass_over_stiffness")
    kn = config_value(toml, "contact", "normal_stiffness")
    rate = config_value(toml, "loading", "strain_rate")
    mean_mass = float(s["mean_mass"])
    c = f["checkpoint"]
    if "current" in c.attrs:
        masses = c[text(c.attrs["current"])]["mass"][:]
        # the same disks: their masses do not change while loading; a mean of 200 to 2e4 values
        # rounds at 1e-15, so 1e-12 is rounding and a 3 % error is not
        if not abs(mean_mass / np.mean(masses) - 1) < 1e-12:
            fail(f"/sample mean_mass {mean_mass} is not the disks' mean mass {np.mean(masses)}")
    if not abs(mean_mass / (ratio * kn) - 1) < 1e-12:
        fail(f"/sample mean_mass {mean_mass} != mean_mass_over_stiffness k_n = {ratio * kn}")
    expected_s = rate * np.sqrt(ratio)
    if not abs(float(s["rate_parameter_S"]) / expected_s - 1) < 1e-12:
        fail(f"/sample rate_parameter_S {float(s['rate_parameter_S'])} != strain_rate "
             f"sqrt(<m>/k_n) = {expected_s}")
    for a in ["porosity_target", "porosity_tolerance", "porosity_target_missed", "wall_left",
              "wall_right", "wall_bottom", "wall_top"]:
        if a not in s:
            fail(f"/sample attribute {a} is missing")
            return
    missed = abs(float(s["porosity0"]) - float(s["porosity_target"])) > float(s["porosity_tolerance"])
    if int(s["porosity_target_missed"]) != int(missed):
        fail(f"/sample porosity_target_missed = {int(s['porosity_target_missed'])}, but porosity0 "
             f"{float(s['porosity0'])} against target {float(s['porosity_target'])}")
    if missed != ("warning" in s):
        fail("/sample has a warning attribute exactly when the porosity target is missed")
    if args.expect_porosity_warning is not None and missed != (args.expect_porosity_warning == "yes"):
        fail(f"porosity target missed: {missed}, expected {args.expect_porosity_warning}")
    print(f"/sample: <m> = {mean_mass:.6g} kg, S = {float(s['rate_parameter_S']):.6g}, porosity0 "
          f"{float(s['porosity0']):.4f} (target {float(s['porosity_target'])}, missed: {missed})")
    if args.gavel:
        info = subprocess.run([args.gavel, "info", f.filename], capture_output=True, text=True).stdout
        if missed and ("warning: " + text(s["warning"])) not in info:
            fail("`gavel info` does not print the /sample warning")
        if not missed and "warning:" in info:
            fail("`gavel info` prints a warning for a sample that met its target")
        if ("S = %s" % ("%.6g" % float(s["rate_parameter_S"]))) not in info:
            fail("`gavel info` does not print S as stored")
        rebuilds = int(f.attrs["neighbor_rebuilds"])
        if rebuilds < 1 or f"neighbour rebuilds {rebuilds}\n" not in info:
            fail(f"`gavel info` does not print neighbour rebuilds {rebuilds} (the root attribute)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run")
    parser.add_argument("--schema", required=True,
                        help="the run-file schema (gavel_format_reference --json)")
    parser.add_argument("--min-avalanches", type=int, default=0)
    parser.add_argument("--max-residual", type=float, default=None)
    parser.add_argument("--max-servo-error", type=float, default=None)
    parser.add_argument("--gavel", default=None, help="gavel binary, for the `gavel info` check")
    parser.add_argument("--expect-porosity-warning", choices=["yes", "no"], default=None)
    args = parser.parse_args()
    with open(args.schema) as schema_file:
        schema = json.load(schema_file)
    tables = schema["tables"]
    with h5py.File(args.run, "r") as f:
        for a in ROOT_ATTRIBUTES:
            if a not in f.attrs:
                fail(f"root attribute {a} is missing")
        if text(f.attrs.get("format", "")) != schema["format"]:
            fail(f"root attribute format is not {schema['format']}")
        if int(f.attrs.get("format_version", -1)) != schema["format_version"]:
            fail(f"root attribute format_version is not {schema['format_version']}")
        if "config/toml" not in f or "[loading]" not in text(f["config/toml"][()]):
            fail("/config/toml does not hold the resolved configuration")
        for a in SAMPLE_ATTRIBUTES:
            if a not in f["sample"].attrs:
                fail(f"/sample attribute {a} is missing")
        for d in ["radius", "position0"]:
            if d not in f["sample"] or "unit" not in f["sample"][d].attrs:
                fail(f"/sample/{d} missing or without unit")
        rows = check_columns(f["timeseries"], tables["timeseries"], "timeseries")
        events = check_columns(f["catalog"], tables["catalog"], "catalog")
        for k in f["traces"]:
            check_columns(f["traces"][k], tables["traces"], "traces/" + k)
        print(f"{args.run}: {rows} time-series rows, {events} avalanches, {len(f['traces'])} "
              "traces, their columns checked against the schema")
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
        check_sample(f, args)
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
