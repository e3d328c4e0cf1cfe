#!/usr/bin/env python3
"""`gavel analyze` on the ci run as a new user runs it first: the run file is not changed (its
bytes before and after), the ci preset's own power-law windows are used and hold enough events
for kappa and epsilon, and the paper's window, asked for, fails with the data's range and a
window that holds them, which then fits.

Usage: analyze_ci_test.py GAVEL RUN.h5 WORKDIR
"""
import hashlib
import json
import os
import re
import subprocess
import sys


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def main():
    gavel, path, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    report = os.path.join(work, "ci.json")
    failures = []
    before = digest(path)
    subprocess.run([gavel, "analyze", path, "--format", "json", "--out", report, "--overwrite"])
    if digest(path) != before:
        failures.append("gavel analyze changed the run file")
    if os.path.exists(os.path.splitext(path)[0] + ".analysis.h5"):
        failures.append("gavel analyze wrote a sidecar without --store sidecar")
    run = json.load(open(report))["runs"][0]
    print("windows_source:", run["windows_source"])
    if run["windows_source"] != "preset ci":
        failures.append("the ci preset's windows were not used")
    for key in ("energy_exponent", "kinetic_exponent"):
        fit = run.get(key)
        if not fit or fit["events_in_window"] < 10:
            failures.append(f"{key} not computed in the preset window")
        else:
            print(f"{key}: window {fit['window_log10']}, {fit['events_in_window']} events, "
                  f"exponent {fit['exponent']:.3f} +- {fit['error']:.3f}")
    # the paper's window: too thin for 200 disks; the message says where the data lie
    result = subprocess.run([gavel, "analyze", path, "--energy-window=-13.05,-12.05", "--overwrite", "--out",
                             os.devnull], capture_output=True, text=True)
    match = re.search(r"a window that holds them: --energy-window (\S+)", result.stderr)
    print(result.stderr.splitlines()[0] if result.stderr else "(no message)")
    if not match or "positive values span log10 [" not in result.stderr:
        failures.append("no data range and window in the thin-window message")
    else:
        subprocess.run([gavel, "analyze", path, "--energy-window=" + match.group(1), "--format",
                        "json", "--out", report, "--overwrite"])
        fit = json.load(open(report))["runs"][0].get("energy_exponent")
        if not fit or fit["events_in_window"] != 36:
            failures.append(f"the suggested window {match.group(1)} does not hold all 36 events")
    if digest(path) != before:
        failures.append("gavel analyze changed the run file")
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
