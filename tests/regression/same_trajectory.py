#!/usr/bin/env python3
"""Two run files of one sample follow one trajectory over the steps they share.

For a run continued on another backend or card (`gavel run --resume FILE --set
run.backend=...`) against the same preset and seed run on one backend throughout: the prepared
sample's disks (/sample/position0 and radius) must be bitwise the same, and so must every
integer column of the catalog and the time series (steps, event indices, driving flags) over
the rows both runs have (events that ended by the shorter run's last time-series step, time-
series rows up to it): a trajectory that differed in one bit would, the dynamics being
chaotic, start and end its avalanches at other steps within some thousands of steps.
Floating-point columns are compared by their largest difference scaled by the column's largest
magnitude over the compared rows: the trajectory itself (positions, velocities) is bitwise the
same on Serial, OpenMP and Cuda, but the Cuda backend sums the energy tallies (and the
porosity, fabric and coordination sums) in another order, so those columns may differ in the
last bits. A column passes when its scaled difference is at most --rtol (default 1e-12; 0 asks
for bitwise equality). The energy residual is a small difference of large terms, so its scale
is that of its terms: the largest |work_x| + |work_y| in the time series, the largest
dissipation in the catalog (SCALE_BY).

Prints one line per group (rows compared, columns bitwise the same, the largest scaled
difference and its column); exits 1 when a check fails.

Usage: same_trajectory.py A.h5 B.h5 [--rtol 1e-12]
"""
import argparse
import sys

import h5py
import numpy as np


def datasets(group):
    return {name: group[name] for name in group if isinstance(group[name], h5py.Dataset)}


# columns whose scale is that of other columns: the largest sum of their magnitudes over a row
SCALE_BY = {("timeseries", "energy_residual"): ("work_x", "work_y"),
            ("catalog", "energy_residual"): ("dissipation",)}


def scaled_difference(a, b, scale=None):
    """Largest |a - b| over the elements, divided by `scale`, by default the largest |a| or |b|
    of the column (0 for a column of zeros; NaN in both at one element counts as equal, NaN in
    one as inf)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.size == 0:
        return 0.0
    both_nan = np.isnan(a) & np.isnan(b)
    if np.any(np.isnan(a) != np.isnan(b)):
        return float("inf")
    diff = np.where(both_nan, 0.0, np.abs(a - b))
    if scale is None:
        scale = max(float(np.nanmax(np.abs(a), initial=0.0)),
                    float(np.nanmax(np.abs(b), initial=0.0)))
    worst = float(np.max(diff))
    return worst / scale if scale > 0 else worst


def compare(name, ca, cb, rows, rtol, failures):
    """Compares the first `rows` rows of the columns of two groups; one line printed."""
    if sorted(ca) != sorted(cb):
        failures.append(f"/{name} columns differ: {sorted(set(ca) ^ set(cb))}")
        return
    bitwise, worst, worst_column = 0, 0.0, "-"
    for column in sorted(ca):
        va, vb = ca[column][:rows], cb[column][:rows]
        if va.shape != vb.shape:
            failures.append(f"/{name}/{column}: shapes {va.shape} and {vb.shape}")
            continue
        if va.tobytes() == vb.tobytes():
            bitwise += 1
            continue
        if not np.issubdtype(va.dtype, np.floating):
            first = int(np.argmax(va != vb))
            failures.append(f"/{name}/{column} (integer) differs first at row {first}: "
                            f"{va[first]} vs {vb[first]}")
            continue
        scale = None
        if (name, column) in SCALE_BY:
            scale = float(np.max(sum(np.abs(ca[c][:rows]) for c in SCALE_BY[(name, column)]),
                                 initial=0.0))
        rel = scaled_difference(va, vb, scale)
        if rel > worst:
            worst, worst_column = rel, column
        if rel > rtol:
            failures.append(f"/{name}/{column}: scaled difference {rel:.3g} > {rtol:g}")
    print(f"/{name}: {rows} rows, {bitwise} of {len(ca)} columns bitwise the same, largest "
          f"scaled difference {worst:.3g} ({worst_column})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--rtol", type=float, default=1e-12)
    args = parser.parse_args()
    failures = []
    with h5py.File(args.a, "r") as a, h5py.File(args.b, "r") as b:
        for key in ("preset", "seed"):
            if a.attrs.get(key) != b.attrs.get(key):
                failures.append(f"root attribute {key}: {a.attrs.get(key)} vs {b.attrs.get(key)}")
        sa, sb = datasets(a["sample"]), datasets(b["sample"])
        disks = ("position0", "radius")
        for column in disks:
            if column not in sa or column not in sb or sa[column][()].tobytes() != sb[column][()].tobytes():
                failures.append(f"/sample/{column} is not bitwise the same")
        print(f"/sample: disks (position0, radius) {'bitwise the same' if not failures else 'DIFFERENT'}")
        # the steps both runs have: up to the last time-series step of the shorter one
        last = min(int(a["timeseries/step"][-1]), int(b["timeseries/step"][-1]))
        ts_rows = min(int(np.searchsorted(a["timeseries/step"][()], last, side="right")),
                      int(np.searchsorted(b["timeseries/step"][()], last, side="right")))
        compare("timeseries", datasets(a["timeseries"]), datasets(b["timeseries"]), ts_rows,
                args.rtol, failures)
        # an event is in both when it ended (its resume step) by that step
        ends_a, ends_b = a["catalog/step_resume"][()], b["catalog/step_resume"][()]
        ev_rows = min(int(np.sum(ends_a <= last)), int(np.sum(ends_b <= last)))
        if ev_rows == 0:
            failures.append(f"no event ended in both runs by step {last}")
        compare("catalog", datasets(a["catalog"]), datasets(b["catalog"]), ev_rows, args.rtol,
                failures)
        print(f"common steps: up to {last} (A has {int(a.attrs['steps'])}, B {int(b.attrs['steps'])}); "
              f"backends {a.attrs.get('backend')} and {b.attrs.get('backend')}")
    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print("same trajectory: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
