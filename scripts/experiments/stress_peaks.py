#!/usr/bin/env python3
"""Peak and final stress ratio of run files (Fig. 1 of the paper: dense peaks, loose hardens).

For each run: porosity after preparation, the peak of sigma_y/sigma_x with its strain, the final
ratio, and the softening (peak - final)/peak. The curve is the loading curve: the mean of the
samples taken while the platens move (`driving` = 1) in windows of eps_y = 0.005. Samples taken
while the driving is halted are left out: an avalanche is sampled at the rate of the time series
at a fixed strain, and its low stresses would weigh a window by how long it lasted.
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
        driving = ts["driving"][()] > 0
        phi = f["sample"].attrs["porosity0"]
        mu = f["sample"].attrs["friction_compaction"]
    eps, ratio = eps[driving], ratio[driving]
    order = np.argsort(eps, kind="stable")
    eps, ratio = eps[order], ratio[order]
    half = 0.0025
    grid = np.arange(half, eps[-1] - half + 1e-12, 2 * half)
    smooth = np.array([ratio[(eps >= g - half) & (eps < g + half)].mean()
                       if np.any((eps >= g - half) & (eps < g + half)) else np.nan for g in grid])
    k = int(np.nanargmax(smooth))
    final = smooth[-1]
    print(f"{path}: porosity {float(phi):.4f} (mu_comp {float(mu):g}); peak sigma_y/sigma_x {smooth[k]:.3f} "
          f"at eps_y {grid[k]:.4f}; final {final:.3f} at eps_y {grid[-1]:.4f}; "
          f"softening (peak - final)/peak {(smooth[k] - final) / smooth[k]:.3f}")
    print("  loading curve: " + " ".join(f"{g:.4f}:{v:.2f}" for g, v in zip(grid, smooth)))
