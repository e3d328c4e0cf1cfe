#!/usr/bin/env python3
"""Two run files of one configuration on one backend hold bitwise the same catalog and time series.

Runs that differ only in how their steps are launched (run.step_kernel = launches or resident)
must give the same bits: every dataset under /catalog and /timeseries is compared by its dtype,
shape and raw bytes. Prints one line per group; exits 1 at the first difference.

Usage: same_catalog.py A.h5 B.h5
"""
import sys

import h5py


def columns(f, group):
    return {name: f[group][name] for name in f[group] if isinstance(f[group][name], h5py.Dataset)}


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    with h5py.File(sys.argv[1], "r") as a, h5py.File(sys.argv[2], "r") as b:
        for group in ("catalog", "timeseries"):
            ca, cb = columns(a, group), columns(b, group)
            if sorted(ca) != sorted(cb):
                print(f"FAIL: /{group} columns differ: {sorted(ca)} vs {sorted(cb)}")
                return 1
            rows = None
            for name in sorted(ca):
                va, vb = ca[name][()], cb[name][()]
                if va.dtype != vb.dtype or va.shape != vb.shape or va.tobytes() != vb.tobytes():
                    print(f"FAIL: /{group}/{name} differs ({va.dtype}{va.shape} vs "
                          f"{vb.dtype}{vb.shape})")
                    return 1
                rows = len(va)
            if rows is None or rows == 0:
                print(f"FAIL: /{group} is empty")
                return 1
            print(f"/{group}: {len(ca)} columns, {rows} rows, bitwise the same")
    return 0


if __name__ == "__main__":
    sys.exit(main())
