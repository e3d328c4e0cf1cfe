#!/usr/bin/env python3
"""Catalog statistics of two runs of the same configuration on different backends agree.

Chaos separates a host and a device trajectory after some thousands of steps, so catalogs are
compared by their statistics, not bit for bit:
  - event count: |n_a - n_b| <= z sqrt(n_a + n_b) (Poisson counts),
  - mean energy drop: |<dU>_a - <dU>_b| <= z sqrt(se_a^2 + se_b^2), se = sample sd / sqrt(n),
  - mean log10 energy drop, the same way (the mean is dominated by the largest events).
z = 3 by default. Prints the figures; exits 1 when a check fails.

Usage: compare_catalogs.py A.h5 B.h5 [--z 3] [--min-events 10]
"""
import sys

import h5py
import numpy as np


def catalog(path):
    with h5py.File(path, "r") as f:
        drop = np.asarray(f["catalog/energy_drop"][()], dtype=float)
        backend = f.attrs.get("backend", b"?")
        if isinstance(backend, bytes):
            backend = backend.decode()
    return drop, str(backend)


def mean_and_error(x):
    if len(x) < 2:
        return float(np.mean(x)) if len(x) else float("nan"), float("inf")
    return float(np.mean(x)), float(np.std(x, ddof=1) / np.sqrt(len(x)))


def main():
    args = sys.argv[1:]
    z, min_events = 3.0, 10
    if "--z" in args:
        i = args.index("--z"); z = float(args[i + 1]); del args[i:i + 2]
    if "--min-events" in args:
        i = args.index("--min-events"); min_events = int(args[i + 1]); del args[i:i + 2]
    if len(args) != 2:
        print(__doc__)
        return 2
    (a, name_a), (b, name_b) = catalog(args[0]), catalog(args[1])
    failed = False
    na, nb = len(a), len(b)
    count_bound = z * np.sqrt(na + nb)
    print(f"events: {name_a} {na}, {name_b} {nb}; |difference| {abs(na - nb)} <= {count_bound:.1f}")
    if min(na, nb) < min_events:
        print(f"FAIL: fewer than {min_events} events in a catalog")
        return 1
    failed |= abs(na - nb) > count_bound
    positive_a, positive_b = a[a > 0], b[b > 0]
    for label, xa, xb in [("mean energy drop [J]", a, b),
                          ("mean log10 energy drop", np.log10(positive_a), np.log10(positive_b))]:
        ma, ea = mean_and_error(xa)
        mb, eb = mean_and_error(xb)
        bound = z * np.hypot(ea, eb)
        ok = abs(ma - mb) <= bound
        failed |= not ok
        print(f"{label}: {name_a} {ma:.4g} +- {ea:.2g}, {name_b} {mb:.4g} +- {eb:.2g}; "
              f"|difference| {abs(ma - mb):.3g} {'<=' if ok else '>'} {bound:.3g}")
    print("FAIL" if failed else "the catalogs agree within their sampling errors")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
