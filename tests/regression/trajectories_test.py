#!/usr/bin/env python3
"""Snapshots and their trajectory exports, read back independently.

Usage: trajectories_test.py GAVEL WORKDIR CASE [--lmp LMP]
  run       `gavel run ci` to a small strain with the default snapshot schedule (a CTest fixture)
  schedule  every snapshot at the first time-series row step (a multiple of
            output.timeseries_interval) at which the platens drive and eps_y reaches its
            strain of the schedule k until_strain / 10, the last one at the run's end; read from
            /timeseries with h5py
  xyz_dump  `gavel export --all-snapshots`: the multi-frame extended XYZ file and the LAMMPS dump
            parsed line by line against the snapshots read with h5py (IDs 1..N in order, every
            value bit for bit, box = walls, contact counts = the stored contact list); a single
            `--from snapshot:K` export equals frame K; with --lmp, LAMMPS' read_dump reads a
            frame into the exported data file's atoms and writes the same positions back
  vtu       `gavel export --all-snapshots --format vtu`: the .pvd and every .vtu parsed with
            xml.etree: one point per disk at its centre, the contact lines equal to the pairs that
            overlap by a brute-force N^2 search, normal_force = k_n * overlap recomputed here,
            tangential_force the stored one, contacts per disk = lines at the disk; also the
            sample (no stored contacts: found from positions, no tangential force) and the
            checkpoint; with VTK's Python module, its XML reader reads the same grids
"""
import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

UNTIL = 0.0004  # loading.until_strain of the fixture run: ci, a few seconds of loading
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def run(cmd):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stdout + p.stderr)
    return p


def run_file(work):
    return os.path.join(work, "traj.h5")


def snapshots(path):
    """Every /snapshots/<k> in order of k, as dicts of numpy arrays and attributes."""
    with h5py.File(path, "r") as f:
        names = sorted(f["snapshots"], key=int)
        out = []
        for name in names:
            g = f["snapshots"][name]
            s = {key: g[key][()] for key in g}
            s.update({key: g.attrs[key] for key in g.attrs})
            s["name"] = name
            out.append(s)
        return out


def stored_contact_counts(s):
    n = len(s["radius"])
    counts = np.zeros(n, dtype=np.int64)
    if len(s["contacts"]):
        np.add.at(counts, s["contacts"][:, 0], 1)
        np.add.at(counts, s["contacts"][:, 1], 1)
    return counts


def brute_force_pairs(position, radius):
    """Every pair (i < j) with r_i + r_j - |x_j - x_i| > 0, and that overlap."""
    d = position[None, :, :] - position[:, None, :]
    distance = np.sqrt(d[:, :, 0] ** 2 + d[:, :, 1] ** 2)
    overlap = radius[:, None] + radius[None, :] - distance
    i, j = np.nonzero(np.triu(overlap > 0, k=1))
    return {(int(a), int(b)): float(overlap[a, b]) for a, b in zip(i, j)}


# --------------------------------------------------------------------------------------------
def case_run(gavel, work, _):
    path = run_file(work)
    for stale in (path, path + ".partial", path + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)
    p = run([gavel, "run", "ci", "--set", f"loading.until_strain={UNTIL}", "--out", path, "-q"])
    check(p.returncode == 0, "the ci run to eps_y = %g finishes" % UNTIL)


def case_schedule(gavel, work, _):
    path = run_file(work)
    snaps = snapshots(path)
    with h5py.File(path, "r") as f:
        step = f["timeseries/step"][()]
        strain = f["timeseries/strain_y"][()]
        driving = f["timeseries/driving"][()]
        interval = int(re.search(r"^timeseries_interval = (\d+)",
                                 f["config/toml"][()].decode(), re.M).group(1))
        last_step = int(f.attrs["steps"]) - 1
    targets = [UNTIL * k / 10 for k in range(10)] + [UNTIL]
    check(len(snaps) == 11, f"11 snapshots (every 10 % of {UNTIL}), got {len(snaps)}")
    check([s["target_strain"] for s in snaps] == targets,
          "target_strain of snapshot k is k * until_strain / 10, the last until_strain")
    rows = {int(s): (float(e), int(d)) for s, e, d in zip(step, strain, driving)}
    for k, s in enumerate(snaps[:len(targets)]):
        n = int(s["step"])
        target = targets[k]
        at_row = n % interval == 0
        # the first driving row step at or beyond the target
        first = next((int(a) for a, e, d in zip(step, strain, driving)
                      if a % interval == 0 and d == 1 and e >= target), None)
        if k == len(targets) - 1 and not at_row:
            ok = n == last_step and s["strain_y"] >= target
            where = f"the run's last step {last_step}"
        else:
            ok = at_row and n == first and rows[n][0] == s["strain_y"] and rows[n][1] == 1
            where = f"the first driving row step with eps_y >= {target:.6g}: {first}"
        check(ok, f"snapshot {k} at step {n} (eps_y {s['strain_y']:.6g}) is {where}")


def parse_xyz(text):
    lines = text.splitlines()
    frames, at = [], 0
    while at < len(lines):
        n = int(lines[at])
        header = lines[at + 1]
        fields = dict(re.findall(r'(\w+)=("[^"]*"|\S+)', header))
        rows = [line.split() for line in lines[at + 2:at + 2 + n]]
        frames.append((fields, rows))
        at += 2 + n
    return frames


def parse_dump(text):
    lines = text.splitlines()
    frames, at = [], 0
    while at < len(lines):
        assert lines[at] == "ITEM: TIMESTEP", lines[at]
        timestep = int(lines[at + 1])
        assert lines[at + 2] == "ITEM: NUMBER OF ATOMS"
        n = int(lines[at + 3])
        assert lines[at + 4].startswith("ITEM: BOX BOUNDS")
        box = [tuple(float(v) for v in lines[at + 5 + i].split()) for i in range(3)]
        columns = lines[at + 8].split()[2:]
        rows = [line.split() for line in lines[at + 9:at + 9 + n]]
        frames.append((timestep, box, columns, rows))
        at += 9 + n
    return frames


def case_xyz_dump(gavel, work, lmp):
    path = run_file(work)
    snaps = snapshots(path)
    stem = os.path.join(work, "all")
    p = run([gavel, "export", path, "--all-snapshots", "--out", stem, "--overwrite"])
    check(p.returncode == 0 and os.path.exists(stem + ".xyz") and os.path.exists(stem + ".dump"),
          "export --all-snapshots writes all.xyz and all.dump")
    xyz = parse_xyz(open(stem + ".xyz").read())
    dump = parse_dump(open(stem + ".dump").read())
    check(len(xyz) == len(snaps) and len(dump) == len(snaps),
          f"{len(snaps)} frames in each ({len(xyz)} xyz, {len(dump)} dump)")
    for s, (fields, rows), (timestep, box, columns, drows) in zip(snaps, xyz, dump):
        n = len(s["radius"])
        ids = list(range(1, n + 1))
        counts = stored_contact_counts(s)
        walls = [s["wall_left"], s["wall_right"], s["wall_bottom"], s["wall_top"]]
        label = f"snapshot {s['name']}"
        # extended XYZ: Properties=id:I:1:pos:R:3:radius:R:1:velo:R:3:omega:R:1:contacts:I:1
        check(fields["Properties"] ==
              "id:I:1:pos:R:3:radius:R:1:velo:R:3:omega:R:1:contacts:I:1",
              f"{label}: xyz Properties")
        lattice = [float(v) for v in fields["Lattice"].strip('"').split()]
        origin = [float(v) for v in fields["Origin"].strip('"').split()]
        check(lattice[0] == walls[1] - walls[0] and lattice[4] == walls[3] - walls[2] and
              origin[:2] == walls[0:3:2], f"{label}: xyz Lattice and Origin are the walls")
        check(int(fields["Timestep"]) == s["step"] and float(fields["strain_y"]) == s["strain_y"],
              f"{label}: xyz Timestep and strain_y")
        a = np.array([[float(v) for v in r] for r in rows])
        check([int(r[0]) for r in rows] == ids, f"{label}: xyz IDs 1..{n} in order")
        check(np.array_equal(a[:, 1:3], s["position"]) and np.all(a[:, 3] == 0) and
              np.array_equal(a[:, 4], s["radius"]) and np.array_equal(a[:, 5:7], s["velocity"]) and
              np.array_equal(a[:, 8], s["angular_velocity"]) and
              np.array_equal(a[:, 9].astype(np.int64), counts),
              f"{label}: xyz positions, radii, velocities, spins bit for bit, contact counts")
        # LAMMPS dump
        check(columns == ["id", "type", "x", "y", "z", "radius", "vx", "vy", "vz", "omegaz",
                          "contacts"], f"{label}: dump columns {columns}")
        check(timestep == s["step"] and box[0] == (walls[0], walls[1]) and
              box[1] == (walls[2], walls[3]), f"{label}: dump TIMESTEP and BOX BOUNDS")
        d = np.array([[float(v) for v in r] for r in drows])
        check([int(r[0]) for r in drows] == ids, f"{label}: dump IDs 1..{n} in order")
        check(np.array_equal(d[:, 2:4], s["position"]) and np.array_equal(d[:, 5], s["radius"])
              and np.array_equal(d[:, 6:8], s["velocity"]) and
              np.array_equal(d[:, 9], s["angular_velocity"]) and
              np.array_equal(d[:, 10].astype(np.int64), counts),
              f"{label}: dump values bit for bit")
    # one writer: a single-snapshot export is the frame of the trajectory
    k = len(snaps) // 2
    one = os.path.join(work, "one.xyz")
    p = run([gavel, "export", path, "--format", "xyz", "--from", f"snapshot:{k}", "--out", one,
             "--overwrite"])
    text = open(stem + ".xyz").read().splitlines()
    n = len(snaps[0]["radius"])
    check(p.returncode == 0 and open(one).read().splitlines() ==
          text[k * (n + 2):(k + 1) * (n + 2)], f"--from snapshot:{k} --format xyz is frame {k}")
    # refusals: an existing output without --overwrite, --from with --all-snapshots
    p = run([gavel, "export", path, "--all-snapshots", "--out", stem])
    check(p.returncode != 0 and "--overwrite" in p.stderr, "an existing trajectory is kept")
    p = run([gavel, "export", path, "--all-snapshots", "--from", "sample"])
    check(p.returncode != 0 and "exclude each other" in p.stderr,
          "--from with --all-snapshots is refused")
    p = run([gavel, "export", path, "--all-snapshots", "--format", "lammps-data"])
    check(p.returncode != 0 and "lammps-dump" in p.stderr,
          "--all-snapshots --format lammps-data is refused, naming the formats that take it")
    if lmp:
        lammps_read_dump(gavel, work, lmp, path, stem + ".dump", snaps[k], k)


def lammps_read_dump(gavel, work, lmp, path, dump, snap, k):
    """LAMMPS reads frame k of the dump over the atoms of a data file, and writes them back."""
    data = os.path.join(work, "frame.data")
    p = run([gavel, "export", path, "--format", "lammps-data", "--from", "sample", "--out", data,
             "--overwrite"])
    check(p.returncode == 0, "export --from sample --format lammps-data for LAMMPS")
    deck = os.path.join(work, "read_dump.in")
    with open(deck, "w") as f:
        f.write("units si\ndimension 2\nboundary f f p\natom_style sphere\n"
                "atom_modify map array\nread_data frame.data\n"
                # 2D: LAMMPS reads no z field
                f"read_dump {os.path.basename(dump)} {int(snap['step'])} x y vx vy box no\n"
                "write_dump all custom back.dump id x y vx vy modify sort id format float %.17g\n")
    p = subprocess.run([lmp, "-in", "read_dump.in", "-log", "none", "-screen", "none"], cwd=work,
                       capture_output=True, text=True)
    back = os.path.join(work, "back.dump")
    if not check(p.returncode == 0 and os.path.exists(back), "LAMMPS read_dump reads the dump"):
        print(p.stdout + p.stderr)
        return
    lines = open(back).read().splitlines()
    at = lines.index(next(line for line in lines if line.startswith("ITEM: ATOMS"))) + 1
    rows = np.array([[float(v) for v in line.split()] for line in lines[at:]])
    n = len(snap["radius"])
    check(rows.shape == (n, 5) and np.array_equal(rows[:, 0], np.arange(1, n + 1)) and
          np.array_equal(rows[:, 1:3], snap["position"]) and
          np.array_equal(rows[:, 3:5], snap["velocity"]),
          f"LAMMPS' positions and velocities after read_dump of frame {k} are the snapshot's")


def vtu_arrays(path):
    root = ET.parse(path).getroot()
    piece = root.find("UnstructuredGrid/Piece")

    def values(element):
        return np.array([float(v) for v in (element.text or "").split()])

    def named(section):
        return {a.get("Name"): values(a) for a in piece.find(section)}
    points = values(piece.find("Points/DataArray")).reshape(-1, 3)
    cells = named("Cells")
    field = {a.get("Name"): values(a) for a in root.find("UnstructuredGrid/FieldData")}
    return (int(piece.get("NumberOfPoints")), int(piece.get("NumberOfCells")), points,
            named("PointData"), named("CellData"), cells, field)


def check_vtu(path, label, position, radius, kn, stored=None):
    """stored: (contacts, overlap, tangential) of the state, or None (no stored contacts)."""
    n_points, n_cells, points, point_data, cell_data, cells, field = vtu_arrays(path)
    vtk_reads(path, label)
    n = len(radius)
    check(n_points == n and np.array_equal(points[:, :2], position) and np.all(points[:, 2] == 0),
          f"{label}: {n} points at the disk centres")
    check(np.array_equal(point_data["id"], np.arange(1, n + 1)) and
          np.array_equal(point_data["radius"], radius), f"{label}: id 1..N and radius")
    connectivity = cells["connectivity"].astype(np.int64).reshape(-1, 2)
    check(len(connectivity) == n_cells and np.all(cells["types"] == 3) and
          np.array_equal(cells["offsets"], 2 * np.arange(1, n_cells + 1)),
          f"{label}: {n_cells} line cells")
    lines = [(int(a), int(b)) for a, b in connectivity]
    expected = brute_force_pairs(position, radius)
    check(set(lines) == set(expected) and len(lines) == len(set(lines)),
          f"{label}: the lines are the {len(expected)} overlapping pairs of a brute-force search")
    # F_n = k_n (r_a + r_b - |x_b - x_a|), recomputed here from the points and radii; the
    # overlap is a difference of numbers about 2 r: a few ulps of r_a + r_b are its rounding
    a, b = connectivity[:, 0], connectivity[:, 1]
    dx, dy = (position[b] - position[a]).T
    rsum = radius[a] + radius[b]
    overlap = rsum - np.sqrt(dx * dx + dy * dy)
    error = np.abs(cell_data["normal_force"] - kn * overlap)
    check(np.all(error <= kn * 4 * np.finfo(float).eps * rsum) and
          np.all(cell_data["normal_force"] > 0),
          f"{label}: normal_force = k_n overlap on every line (k_n = {kn:g} N/m, largest "
          f"difference {error.max(initial=0):.3g} N of forces up to "
          f"{cell_data['normal_force'].max(initial=0):.3g} N)")
    counts = np.bincount(connectivity.ravel(), minlength=n)
    check(np.array_equal(point_data["contacts"], counts), f"{label}: contacts = lines at a disk")
    if stored is None:
        check("tangential_force" not in cell_data,
              f"{label}: no tangential_force without stored contacts")
    else:
        pairs, stored_overlap, tangential = stored
        by_pair = {(int(p), int(q)): (o, t) for (p, q), o, t in
                   zip(pairs, stored_overlap, tangential)}
        check(set(by_pair) == set(lines) and
              all(by_pair[l][0] == o and by_pair[l][1] == t for l, o, t in
                  zip(lines, cell_data["overlap"], cell_data["tangential_force"])),
              f"{label}: overlap and tangential_force are the stored ones, bit for bit")
    return field


def vtk_reads(path, label):
    """With VTK's Python module (python3-vtk9), its XML reader, which ParaView uses, reads the
    file without an error: the same points, line cells and arrays as parsed here."""
    try:
        import vtk
        from vtk.util.numpy_support import vtk_to_numpy
    except ImportError:
        return
    errors = []
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.AddObserver("ErrorEvent", lambda *_: errors.append("error"))
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    n_points, n_cells, points, point_data, cell_data, _, _ = vtu_arrays(path)
    ok = not errors and grid.GetNumberOfPoints() == n_points and grid.GetNumberOfCells() == n_cells
    ok = ok and all(grid.GetCellType(c) == vtk.VTK_LINE for c in range(n_cells))
    ok = ok and np.array_equal(vtk_to_numpy(grid.GetPoints().GetData()), points)
    for data, arrays in ((grid.GetPointData(), point_data), (grid.GetCellData(), cell_data)):
        for name, values in arrays.items():
            array = data.GetArray(name)
            ok = ok and array is not None and np.array_equal(
                vtk_to_numpy(array).ravel().astype(float), values)
    check(ok, f"{label}: VTK {vtk.vtkVersion.GetVTKVersion()}'s XML reader reads the same grid")


def config_kn(path):
    with h5py.File(path, "r") as f:
        text = f["config/toml"][()].decode()
    return float(re.search(r"^normal_stiffness = (\S+)", text, re.M).group(1))


def case_vtu(gavel, work, _):
    path = run_file(work)
    snaps = snapshots(path)
    kn = config_kn(path)
    pvd = os.path.join(work, "frames.pvd")
    p = run([gavel, "export", path, "--all-snapshots", "--format", "vtu", "--out", pvd,
             "--overwrite"])
    check(p.returncode == 0, "export --all-snapshots --format vtu")
    data_sets = ET.parse(pvd).getroot().findall("Collection/DataSet")
    check([d.get("file") for d in data_sets] == [f"frames-{k:04d}.vtu" for k in range(len(snaps))]
          and [float(d.get("timestep")) for d in data_sets] == [s["strain_y"] for s in snaps],
          f"frames.pvd lists {len(snaps)} frames at their eps_y")
    for s, d in zip(snaps, data_sets):
        field = check_vtu(os.path.join(work, d.get("file")), f"snapshot {s['name']}",
                          s["position"], s["radius"], kn,
                          (s["contacts"], s["contact_overlap"], s["contact_tangential_force"]))
        check(field["step"][0] == s["step"] and field["strain_y"][0] == s["strain_y"],
              f"snapshot {s['name']}: step and strain_y as field data")
    # the sample stores no contacts: they are found from positions and radii
    one = os.path.join(work, "sample.vtu")
    p = run([gavel, "export", path, "--format", "vtu", "--from", "sample", "--out", one,
             "--overwrite"])
    with h5py.File(path, "r") as f:
        position0, radius0 = f["sample/position0"][()], f["sample/radius"][()]
    if check(p.returncode == 0, "export --from sample --format vtu"):
        check_vtu(one, "sample", position0, radius0, kn)
    # the checkpoint: its neighbour rows, in memory order, give the contacts
    one = os.path.join(work, "checkpoint.vtu")
    p = run([gavel, "export", path, "--format", "vtu", "--out", one, "--overwrite"])
    with h5py.File(path, "r") as f:
        slot = f["checkpoint"][f["checkpoint"].attrs["current"]]
        ids = slot["id"][()]
        order = np.argsort(ids)
        position = np.stack([slot["x"][()], slot["y"][()]], axis=1)[order]
        radius = slot["radius"][()][order]
    if check(p.returncode == 0, "export --format vtu (checkpoint)"):
        check_vtu(one, "checkpoint", position, radius, kn, checkpoint_contacts(path))


def checkpoint_contacts(path):
    """The checkpoint's touching pairs by global ID, from its neighbour rows, with F_t."""
    with h5py.File(path, "r") as f:
        slot = f["checkpoint"][f["checkpoint"].attrs["current"]]
        ids = slot["id"][()]
        x, y, r = slot["x"][()], slot["y"][()], slot["radius"][()]
        count = slot["neighbor_count"][()]
        partner = slot["neighbor_partner"][()].reshape(len(ids), -1)
        tangential = slot["tangential_force"][()].reshape(len(ids), -1)
    pairs, overlaps, forces = [], [], []
    for i in range(len(ids)):
        for s in range(count[i]):
            j = partner[i, s]
            if ids[i] >= ids[j]:
                continue
            overlap = r[i] + r[j] - math.sqrt((x[j] - x[i]) ** 2 + (y[j] - y[i]) ** 2)
            if overlap > 0:
                pairs.append((ids[i], ids[j]))
                overlaps.append(overlap)
                forces.append(tangential[i, s])
    return pairs, overlaps, forces


def main():
    gavel, work, case = sys.argv[1], sys.argv[2], sys.argv[3]
    lmp = sys.argv[sys.argv.index("--lmp") + 1] if "--lmp" in sys.argv else None
    os.makedirs(work, exist_ok=True)
    {"run": case_run, "schedule": case_schedule, "xyz_dump": case_xyz_dump,
     "vtu": case_vtu}[case](gavel, work, lmp)
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
