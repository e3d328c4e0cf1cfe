#!/usr/bin/env python3
"""Peak and final stress ratio of run files (Fig. 1 of the paper: dense peaks, loose hardens).

For each run: porosity after preparation, the peak of sigma_y/sigma_x (smoothed over a window of
eps_y = 0.002) with its strain, the final ratio, and the softening (peak - final)/peak.
Usage: stress_peaks.py RUN.h5 [...]
"""
import sys

import h5py
import numpy as np

for path in sys.argv[1:]:
    with h5py.File(path, "r") as f:
        ts = f["timeseries"]
        eps = ts["strain_y"][()]
        ratio = ts["stress_y"][()] / ts["stress_x"][()]
        phi = f["sample"].attrs["porosity0"]
        mu = f["sample"].attrs["friction_compaction"]
    order = np.argsort(eps, kind="stable")
    eps, ratio = eps[order], ratio[order]
    grid = np.arange(0.0, eps[-1], 0.001)
    smooth = np.array([ratio[(eps >= g - 0.001) & (eps < g + 0.001)].mean() if np.any((eps >= g - 0.001) & (eps < g + 0.001)) else np.nan for g in grid])
    k = int(np.nanargmax(smooth))
    final = np.nanmean(smooth[-5:])
    print(f"{path}: porosity {float(phi):.4f} (mu_comp {float(mu):g}); peak sigma_y/sigma_x {smooth[k]:.3f} "
          f"at eps_y {grid[k]:.4f}; final {final:.3f} at eps_y {grid[-1]:.4f}; "
          f"softening (peak - final)/peak {(smooth[k] - final) / smooth[k]:.3f}")
