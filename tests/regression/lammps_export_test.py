#!/usr/bin/env python3
"""`gavel export --format lammps-data` replayed in LAMMPS (Debian's lmp): the exported state of a
run file's checkpoint, read by the input deck written beside the data file, run for STEPS steps.

Checked against the checkpoint read with h5py (the reference, computed here independently of
gavel's export code):
  - at step 0: every disk's mass (LAMMPS' areal density m/(pi r^2), min and max, and the total
    mass), the translational and rotational kinetic energy, and the number of disk-disk
    contacts (brute force over all pairs of the checkpoint's positions and radii);
  - after STEPS steps: no atom lost, and the kinetic energy at most the mechanical energy LAMMPS
    started with (kinetic + normal springs of disks and walls: the walls are fixed, so nothing
    does work on the disks, and friction only dissipates).
  - the IDs: the .xyz export and the LAMMPS data file number the same disk alike.

Usage: lammps_export_test.py GAVEL LMP RUN.h5 WORKDIR [--steps 300]
"""
import argparse
import os
import re
import subprocess
import sys

import h5py
import numpy as np

failures = []


def check(condition, message):
    print(("ok:   " if condition else "FAIL: ") + message)
    if not condition:
        failures.append(message)


def relative(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def thermo_rows(log):
    """The thermo rows of a LAMMPS log as dicts keyed by the header's column names."""
    rows, header = [], None
    for line in open(log):
        words = line.split()
        if words[:2] == ["Step", "Atoms"]:
            header = words
            continue
        if header and len(words) == len(header):
            try:
                rows.append(dict(zip(header, map(float, words))))
            except ValueError:
                header = None
        elif header and words[:2] == ["Loop", "time"]:
            header = None
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("gavel")
    parser.add_argument("lmp")
    parser.add_argument("run")
    parser.add_argument("work")
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    data = os.path.join(args.work, "state.data")
    deck = os.path.join(args.work, "state.in")
    xyz = os.path.join(args.work, "state.xyz")
    for path in (data, deck, xyz):
        if os.path.exists(path):
            os.remove(path)
    subprocess.run([args.gavel, "export", args.run, "--format", "lammps-data", "--out", data],
                   check=True)
    subprocess.run([args.gavel, "export", args.run, "--format", "xyz", "--out", xyz], check=True)
    check(os.path.exists(deck), f"the input deck {deck} is written beside the data file")

    # the reference: the checkpoint as gavel stored it
    with h5py.File(args.run, "r") as f:
        c = f["checkpoint"]
        slot = c[c.attrs["current"].decode() if isinstance(c.attrs["current"], bytes)
                 else c.attrs["current"]]
        x, y = slot["x"][:], slot["y"][:]
        vx, vy, omega = slot["vx"][:], slot["vy"][:], slot["omega"][:]
        r, m, inertia, ids = slot["radius"][:], slot["mass"][:], slot["inertia"][:], slot["id"][:]
        step = int(slot.attrs["step"])
        ts_step, ts_z = int(f["timeseries/step"][-1]), float(f["timeseries/coordination"][-1])
        config = f["config/toml"][()]
        config = config.decode() if isinstance(config, bytes) else str(config)
    kn = float(re.search(r"normal_stiffness\s*=\s*([0-9.eE+-]+)", config).group(1))
    kw = float(re.search(r"wall_stiffness\s*=\s*([0-9.eE+-]+)", config).group(1))
    n = len(r)
    kinetic_translational = 0.5 * np.sum(m * (vx * vx + vy * vy))
    kinetic_rotational = 0.5 * np.sum(inertia * omega * omega)
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    overlap = (r[:, None] + r[None, :]) - np.sqrt(dx * dx + dy * dy)
    upper = np.triu(np.ones((n, n), dtype=bool), 1)
    touching = (overlap > 0) & upper
    contacts = int(np.count_nonzero(touching))
    walls = [float(v) for v in re.search(r"xplane (\S+) (\S+)", open(deck).read()).groups()]
    walls += [float(v) for v in re.search(r"yplane (\S+) (\S+)", open(deck).read()).groups()]
    wall_overlap = np.concatenate([np.maximum(0, r - (x - walls[0])),
                                   np.maximum(0, r - (walls[1] - x)),
                                   np.maximum(0, r - (y - walls[2])),
                                   np.maximum(0, r - (walls[3] - y))])
    spring_energy = 0.5 * kn * np.sum(overlap[touching] ** 2) + 0.5 * kw * np.sum(wall_overlap ** 2)
    density = m / (np.pi * r * r)
    # gavel's own count, Z = 2 C / N, in the last time-series row (the run's last step, one step
    # before the checkpoint's): at most a contact or two opens or closes in one step
    gavel_contacts = ts_z * n / 2
    check(step - ts_step <= 1 and abs(gavel_contacts - contacts) <= 2,
          f"brute-force contacts {contacts} against gavel's Z N / 2 = {gavel_contacts:.6g} at step "
          f"{ts_step}")
    print(f"checkpoint at step {step}: N = {n}, E_K = {kinetic_translational:.6e} + "
          f"{kinetic_rotational:.6e} J, {contacts} contacts, normal springs {spring_energy:.6e} J")

    # one ID convention: gavel global ID + 1 in both exports, each disk at the same place
    def rows_of(lines, id_col, x_col, y_col):
        out = {}
        for line in lines:
            w = line.split()
            out[int(w[id_col])] = (float(w[x_col]), float(w[y_col]))
        return out
    lines = open(data).read().splitlines()
    atoms = lines.index("Atoms # sphere") + 2
    in_data = rows_of(lines[atoms:atoms + n], 0, 4, 5)
    in_xyz = rows_of(open(xyz).read().splitlines()[2:2 + n], 0, 1, 2)
    reference = {int(i) + 1: (float(a), float(b)) for i, a, b in zip(ids, x, y)}
    check(in_data == reference, "LAMMPS atom IDs are gavel global IDs + 1, at gavel's positions")
    check(in_xyz == reference, ".xyz IDs are the same as the LAMMPS ones")

    log = os.path.join(args.work, "log.lammps")
    run = subprocess.run([args.lmp, "-in", os.path.basename(deck), "-var", "steps", str(args.steps),
                          "-var", "thermo_every", str(args.steps), "-log", "log.lammps",
                          "-screen", "none"], cwd=args.work)
    check(run.returncode == 0, f"lmp ran {args.steps} steps (exit status {run.returncode}, see {log})")
    rows = thermo_rows(log) if os.path.exists(log) else []
    first = next((row for row in rows if row["Step"] == 0), None)
    last = next((row for row in rows if row["Step"] == args.steps), None)
    if first is None or last is None:
        check(False, f"thermo rows at steps 0 and {args.steps} in {log}")
        return
    print("LAMMPS step 0:", first)
    print(f"LAMMPS step {args.steps}:", last)
    # Tolerances. Masses: the density column is written with 17 digits and LAMMPS multiplies it
    # by 4/3 pi r^3, a few roundings of 1.1e-16 each: 1e-12 leaves room and still sees the old
    # export's error (masses 4r/3 m, a factor of about 750). Kinetic energies: the velocities
    # are written with 17 digits too and summed in another order, so 1e-10 (the thermo rows
    # carry 17 significant digits).
    check(relative(first["v_mass_ratio"], 1.0) < 1e-12,
          f"total mass: LAMMPS / gavel = {first['v_mass_ratio']:.17g}")
    check(relative(first["c_density_min"], density.min()) < 1e-12 and
          relative(first["c_density_max"], density.max()) < 1e-12,
          f"areal density m/(pi r^2) of every disk: LAMMPS [{first['c_density_min']:.10g}, "
          f"{first['c_density_max']:.10g}], gavel [{density.min():.10g}, {density.max():.10g}] kg/m^2")
    check(relative(first["c_translational"], kinetic_translational) < 1e-10,
          f"translational E_K at step 0: LAMMPS {first['c_translational']:.10e}, gavel "
          f"{kinetic_translational:.10e} J")
    check(relative(first["c_rotational"], kinetic_rotational) < 1e-10,
          f"rotational E_K at step 0 (I = m r^2/2): LAMMPS {first['c_rotational']:.10e}, gavel "
          f"{kinetic_rotational:.10e} J")
    # contacts: LAMMPS' contact/atom counts a pair when its distance is below the radius sum,
    # the same criterion as gavel's (delta > 0); both count from the same 17-digit positions
    check(int(first["v_contacts"]) == contacts,
          f"disk-disk contacts at step 0: LAMMPS {int(first['v_contacts'])}, gavel {contacts}")
    check(int(last["Atoms"]) == n, f"no atom lost in {args.steps} steps ({int(last['Atoms'])} of {n})")
    # energy bound: velocity Verlet keeps the energy of a linear spring system to O(dt^2) of its
    # oscillation energy, far below the 1 % allowed here; an unstable step (masses too small for
    # the timestep) grows the kinetic energy without bound
    start = first["c_translational"] + first["c_rotational"] + spring_energy
    end = last["c_translational"] + last["c_rotational"]
    check(end <= 1.01 * start,
          f"E_K after {args.steps} steps {end:.6e} J <= 1.01 x the mechanical energy at step 0 "
          f"{start:.6e} J")
    print(f"contacts after {args.steps} steps: {int(last['v_contacts'])}")


if __name__ == "__main__":
    main()
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")
