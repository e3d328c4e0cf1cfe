#!/usr/bin/env python3
"""Where the bytes of gavel run files go: for each file its size on disk, then per top-level
group the bytes its datasets take in the file (after compression; h5py's storage size) and the
rows of /timeseries (all, and while the driving is halted) and /catalog.

Usage: scripts/run-file-sizes.py RUN.h5 [RUN.h5 ...]   (docs/runs.md, "File sizes")
"""
import os
import sys

import h5py


def stored_bytes(group):
    total = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset):
            top = name.split("/")[0]
            total[top] = total.get(top, 0) + obj.id.get_storage_size()
    group.visititems(visit)
    return total


def main():
    for path in sys.argv[1:]:
        with h5py.File(path, "r") as f:
            groups = stored_bytes(f)
            rows = len(f["timeseries/step"])
            halted = int((f["timeseries/driving"][()] == 0).sum())
            events = len(f["catalog/index"])
            print(f"{path}: {os.path.getsize(path)} bytes; time series {rows} rows ({halted} "
                  f"halted), catalog {events} rows, {len(f['traces'])} traces")
            for name in sorted(groups):
                print(f"  /{name}: {groups[name]} bytes")


if __name__ == "__main__":
    main()
