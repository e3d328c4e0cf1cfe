#!/usr/bin/env python3
"""Bad input to `gavel`: each case exits non-zero with a message that names what is wrong, and
no file is lost or corrupted.

Usage: bad_input_test.py GAVEL WORKDIR
"""
import hashlib
import os
import subprocess
import sys

import h5py

failures = 0


def expect_error(cmd, *fragments):
    global failures
    p = subprocess.run(cmd, capture_output=True, text=True)
    message = (p.stdout + p.stderr).strip()
    ok = p.returncode != 0 and all(f in message for f in fragments)
    print(("ok  " if ok else "FAIL"), " ".join(cmd[1:]), "->", p.returncode, "|", message.splitlines()[-1] if message else "")
    if not ok:
        failures += 1
        print("   expected non-zero exit and", fragments, "in:\n", message)


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def main():
    gavel, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    # configuration errors stop before anything is written
    out = os.path.join(work, "never.h5")
    if os.path.exists(out):
        os.remove(out)
    expect_error([gavel, "run", "ci", "--out", out, "--set", "loading.resume_factor=5"], "loading.resume_factor", "halt_factor")
    expect_error([gavel, "run", "ci", "--out", out, "--set", "sample.porosity=1.0"], "sample.porosity", "1")
    expect_error([gavel, "run", "ci", "--out", out, "--set", "sample.particles=1"], "sample.particles", ">= 2")
    expect_error([gavel, "run", "ci", "--out", out, "--set", "loading.strain_rat=1e-8"], "unknown key", "loading.strain_rate")
    expect_error([gavel, "run", "ci", "--out", out, "--set", "sample.particles=abc"], "sample.particles", "abc")
    expect_error([gavel, "run", "D5kSC5", "--out", out], "D5kSC5", "D5kSc5")
    expect_error([gavel, "run", "ci", "--out", out, "--set", "preparation.taps=-1"], "preparation.taps", ">= 0", "-1")
    expect_error([gavel, "run", "ci", "--out", out, "--set", "preparation.tap_energy=0"], "preparation.tap_energy", "> 0")
    global failures
    if os.path.exists(out):
        print("FAIL: a run file was written although the configuration was rejected")
        failures += 1
    # an existing file is not overwritten without --overwrite
    existing = os.path.join(work, "existing.h5")
    with open(existing, "w") as f:
        f.write("precious data\n")
    before = digest(existing)
    expect_error([gavel, "run", "ci", "--out", existing], "exists", "--overwrite")
    if digest(existing) != before:
        print("FAIL: the existing file changed")
        failures += 1
    # a corrupt or foreign file given to --resume or info
    expect_error([gavel, "run", "--resume", existing], existing, "not an HDF5 file")
    expect_error([gavel, "info", existing], existing, "not an HDF5 file")
    foreign = os.path.join(work, "foreign.h5")
    with h5py.File(foreign, "w") as f:
        f["data"] = [1, 2, 3]
    expect_error([gavel, "run", "--resume", foreign], "not a gavel run file")
    expect_error([gavel, "info", foreign], "not a gavel run file")
    expect_error([gavel, "export", foreign, "--format", "xyz"], "not a gavel run file")
    truncated = os.path.join(work, "truncated.h5")
    with open(foreign, "rb") as f, open(truncated, "wb") as g:
        g.write(f.read()[:600])
    expect_error([gavel, "info", truncated], truncated)
    expect_error([gavel, "info", os.path.join(work, "missing.h5")], "missing.h5")
    expect_error([gavel, "export", foreign, "--format", "pdb"], "--format",
                 "lammps-data, lammps-dump, xyz, vtu or catalog")
    print(f"{failures} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
