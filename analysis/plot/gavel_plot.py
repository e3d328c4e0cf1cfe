#!/usr/bin/python3
"""Figures of `gavel plot` in the manner of the paper (Baró, Pouragha, Wan & Davidsen).

Run by `gavel plot` with Debian's /usr/bin/python3 (python3-h5py, python3-matplotlib):

    gavel_plot.py --analysis DIR/analysis.json --out DIR [--formats png,pdf,svg]

Each figure is written in every format of --formats (default png,pdf: a raster to look at, a
vector file for a paper). Every fitted line carries its exponent with its standard error in the
legend, as the report gives them.

The JSON is the report of `gavel analyze --details` (docs/analysis.md): every fitted number and
every binned curve comes from the C++ analysis. This script only reads raw series from the run
files (stress-strain curves, traces, scatter points) and draws; it fits nothing.

Figures, each made when the files hold what it needs:
  fig01_stress_strain      stress-strain with the catalog interval and the SMFT fit (paper Fig. 1)
  fig03_avalanche_closeup  E_K with the thresholds, energies, sigma_y, eps_y of traces (Fig. 3)
  fig04_energy_stress      <Delta U> and <D> against Delta sigma_y / sigma_x (Fig. 4)
  fig05_stage_distributions  P(K), P(Delta U) of stages A and B (Fig. 5)
  fig06_distributions      raw and rescaled P(Delta U), P(K) with the fitting windows (Fig. 6)
                           (in both, the runs of a pooled group are one curve of their pooled
                           events with the pooled fits: pooled_entries)
  fig07_conditional_averages  <K~|Delta U~>, <T|Delta U~> with the fits (Fig. 7)
  fig08_exponents          kappa, epsilon against sigma_x with the scaling relation (Fig. 8)
  fig09_interevent         interevent strains with Weibull curves, KS plot with bands (Fig. 9)
  figS3_interevent         the same for the other runs (Fig. S3)
  fig10_correlations       sigma(t-), sigma(t+), ACF fits, time-predictability scatter (Fig. 10)
  figS1_durations          P(T) (Fig. S1)
  figS6_first_quartile     first-quartile fraction against completeness and N (Fig. S6)
  figS7_energy_squared     <Delta(U^2)|K> (Fig. S7)
  figS_exponent_maps       Baró-Vives ML maps of kappa and epsilon
"""

import argparse
import json
import math
import os
import sys
import traceback

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["figure.constrained_layout.use"] = True
matplotlib.rcParams["svg.fonttype"] = "none"  # SVG text stays text (editable, searchable)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import h5py  # noqa: E402


class Skip(Exception):
    """A figure that the data cannot make (missing columns, no traces, ...)."""


def colors(n):
    cmap = plt.get_cmap("viridis" if n > 6 else "tab10")
    if n > 6:
        return [cmap(i / max(n - 1, 1)) for i in range(n)]
    return [cmap(i) for i in range(n)]


def nan_array(values):
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def finite_positive(x, y, *others):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    mask = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
    return (x[mask], y[mask]) + tuple(np.asarray(o, dtype=float)[mask] for o in others)


def shade(ax, t, mask, color="0.88"):
    """Grey bands over the stretches of t where mask holds (axvspan: leaves the y limits alone)."""
    mask = np.asarray(mask, dtype=bool)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(int), [0]))))
    for begin, end in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[begin], t[end - 1], color=color, lw=0, zorder=0)


class Columns:
    """The 1-D columns of a run-file group, named as the file names them (docs/format.md), read
    on demand (once each) to the group's common length; a name the file lacks gives None."""

    def __init__(self, path, group, names, length):
        self._path, self._group, self._length = path, group, length
        self._read = {}
        self.names = names

    def __getitem__(self, name):
        if name not in self.names:
            return None
        if name not in self._read:
            with h5py.File(self._path, "r") as f:
                self._read[name] = np.asarray(f[self._group][name][:self._length], dtype=float)
        return self._read[name]


def read_group(path, group):
    """The columns the file holds in `group` (None when it has no such group or no column)."""
    with h5py.File(path, "r") as f:
        if group not in f:
            return None
        g = f[group]
        names = [n for n in g if isinstance(g[n], h5py.Dataset) and g[n].ndim == 1]
        if not names:
            return None
        return Columns(path, group, names, min(g[n].shape[0] for n in names))


def traces_of(path):
    with h5py.File(path, "r") as f:
        if "traces" not in f:
            return []
        return sorted(f["traces"].keys(), key=lambda k: (len(k), k))


FORMATS = ["png", "pdf"]  # set from --formats


def save(fig, out, name, made):
    for extension in FORMATS:
        path = os.path.join(out, name + "." + extension)
        fig.savefig(path, dpi=130, bbox_inches="tight")
        made.append(path)
    plt.close(fig)


def with_error(symbol, fit, key="exponent", error_key="error"):
    """Legend text of a fitted exponent: 'symbol = value +- error' (error when the report has one)."""
    value = fit.get(key)
    error = fit.get(error_key)
    if value is None:
        return None
    if error is None or not math.isfinite(error):
        return r"%s = %.3f" % (symbol, value)
    return r"%s = %.3f $\pm$ %.3f" % (symbol, value, error)


MANY_ENTRIES = 10  # more legend entries than this (many runs) go below the axes, in columns


def legend(ax, **options):
    """A legend only when something carries a label (matplotlib warns otherwise). With more
    than MANY_ENTRIES entries, one per run of many, the legend goes below the axes in up to
    three columns and the figure grows by its height, so that the axes keep their size (inside
    them, a legend of 40 entries left the plot no room)."""
    handles = ax.get_legend_handles_labels()[0]
    if not handles:
        return
    if len(handles) <= MANY_ENTRIES:
        ax.legend(**options)
        return
    columns = min(3, math.ceil(len(handles) / MANY_ENTRIES))
    rows = math.ceil(len(handles) / columns)
    fig = ax.figure
    width, height = fig.get_size_inches()
    fig.set_size_inches(width, height + 0.1 * rows)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=columns, fontsize=5)


def run_label(run):
    return run["name"]


def dens(run, name):
    d = run.get("details", {}).get("densities", {}).get(name)
    if d is None:
        raise Skip("no density '%s'" % name)
    return d


def plot_density(ax, d, label, color, scale=1.0, marker="o", line="-"):
    x, y, e = finite_positive(d["centre"], d["density"], d["error"])
    if len(x) == 0:
        return
    # Poisson bars; on log axes the lower bar is clipped at 90 % of the value (a bin of one event
    # would otherwise reach zero).
    lower = np.minimum(e, 0.9 * y)
    ax.errorbar(x, y * scale, yerr=[lower * scale, e * scale], fmt=marker + line, ms=3, lw=1,
                color=color, label=label, capsize=0, alpha=0.9, elinewidth=0.6)


# ------------------------------------------------------------------------------------------------
def fig_stress_strain(report, runs, out, made):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    drawn = False
    for run, color in zip(runs, colors(len(runs))):
        ts = read_group(run["file"], "timeseries")
        if ts is None or ts["strain_y"] is None or ts["stress_y"] is None:
            continue
        sigma_x = run.get("confining_stress") or 1.0
        eps, sig = ts["strain_y"], ts["stress_y"] / sigma_x
        ax.plot(eps, sig, lw=0.6, color=color, alpha=0.5)
        lo, hi = run["strain_interval"]
        inside = (eps >= lo) & (eps <= hi)
        ax.plot(eps[inside], sig[inside], lw=2.2, color=color, label=run_label(run) + " (cat.)")
        drawn = True
        smft = run.get("smft")
        if smft and smft.get("critical_stress") is not None:
            grid = np.linspace(max(smft["strain_origin"], float(np.nanmin(eps))), float(np.nanmax(eps)), 300)
            curve = smft["critical_stress"] * (1 - np.exp(-(grid - smft["strain_origin"]) / smft["strain_scale"]))
            if report["options"]["smft_stress"] == "deviatoric":
                curve = curve + sigma_x
            ax.plot(grid, curve / sigma_x, "k:", lw=1.4)
        split = run.get("details", {}).get("stage_split")
        if split:
            ax.axvline(split, color=color, lw=0.6, ls="--", alpha=0.6)
    if not drawn:
        plt.close(fig)
        raise Skip("no /timeseries strain_y and stress_y")
    ax.plot([], [], "k:", label="SMFT fit (Eq. critSMFT)")
    ax.set_xlabel(r"$\epsilon_y$")
    ax.set_ylabel(r"$\sigma_y / \sigma_x$")
    ax.set_title("Stress-strain; thick: catalog interval; dashed: stage split A|B", fontsize=9)
    legend(ax, fontsize=7)
    save(fig, out, "fig01_stress_strain", made)


def fig_closeup(report, runs, out, made):
    for run in runs:
        names = traces_of(run["file"])
        if names:
            break
    else:
        raise Skip("no /traces in any run file")
    names = names[:2]
    catalog = read_group(run["file"], "catalog")
    fig, axes = plt.subplots(4, len(names), figsize=(5.2 * len(names), 8.4), squeeze=False,
                             sharex="col")
    for column, name in enumerate(names):
        tr = read_group(run["file"], "traces/" + name)
        if tr is None or tr["time"] is None:
            continue
        ax = axes[:, column]
        # Time from the avalanche onset t0 (catalog time0 of avalanche k), in the run file's unit
        # (s; strain rates are per scaled second, so an avalanche lasts hundreds of seconds).
        k = int(name) if name.isdigit() else None
        kd, t0 = None, tr["time"][0]
        if catalog is not None and k is not None:
            index = catalog["index"] if catalog["index"] is not None else np.arange(len(catalog["time0"]))
            rows = np.nonzero(index == k)[0]
            if len(rows):
                if catalog["time0"] is not None:
                    t0 = catalog["time0"][rows[0]]
                if catalog["kinetic_reference"] is not None:
                    kd = catalog["kinetic_reference"][rows[0]]
        t = tr["time"] - t0
        halted = (tr["driving"] == 0) if tr["driving"] is not None else np.zeros_like(t, bool)
        for a in ax:
            shade(a, t, halted)
        ax[0].semilogy(t, tr["kinetic_energy"], "b-", lw=1)
        if kd is not None:
            for factor, style in ((3.0, "--"), (1.0, ":"), (0.15, "--")):
                ax[0].axhline(factor * kd, color="k", ls=style, lw=0.8)
        zero = lambda a: a - a[0]  # noqa: E731
        if tr["work_y"] is not None:
            ax[1].plot(t, zero(tr["work_y"]), "g-", lw=1, label=r"$W_y$")
        if tr["work_x"] is not None:
            ax[1].fill_between(t, 0, zero(tr["work_x"]), color="g", alpha=0.3, label=r"$W_x$")
        if tr["friction_dissipation"] is not None and tr["damping_dissipation"] is not None:
            df, dd = zero(tr["friction_dissipation"]), zero(tr["damping_dissipation"])
            ax[1].fill_between(t, 0, dd, color="r", alpha=0.4, label=r"$D_d$")
            ax[1].fill_between(t, dd, dd + df, color="0.5", alpha=0.5, label=r"$D_f$")
        if tr["elastic_energy"] is not None:
            ax[1].plot(t, -zero(tr["elastic_energy"]), "b-", lw=1, label=r"$-\Delta U$")
        if tr["stress_y"] is not None:
            ax[2].plot(t, tr["stress_y"], "k-", lw=1)
        if tr["strain_y"] is not None:
            ax[3].plot(t, tr["strain_y"], "k-", lw=1)
            ax[3].ticklabel_format(axis="y", useOffset=True, style="sci", scilimits=(-3, 3))
        ax[0].set_title("%s, avalanche %s" % (run_label(run), name), fontsize=9)
        ax[3].set_xlabel(r"$t - t_0$ (s)")
        if column == 0:
            ax[0].set_ylabel(r"$E_K$ (J)")
            ax[1].set_ylabel("energy since trace start (J)")
            ax[2].set_ylabel(r"$\sigma_y$ (N/m)")
            ax[3].set_ylabel(r"$\epsilon_y$")
            legend(ax[1], fontsize=7, ncol=2)
    fig.suptitle("dashed: $K_h = 3K_D$ and $K_r = 0.15K_D$; dotted: $K_D$; grey: driving halted", fontsize=9)
    save(fig, out, "fig03_avalanche_closeup", made)


def fig_energy_stress(report, runs, out, made):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    drawn = False
    for run, color in zip(runs, colors(len(runs))):
        cond = run.get("details", {}).get("conditional_averages", {})
        stress = run.get("energy_stress")
        for ax, key, coefficient in ((axes[0], "energy_given_stress_drop", "energy_coefficient"),
                                     (axes[1], "dissipation_given_stress_drop", "dissipation_coefficient")):
            c = cond.get(key)
            if c is None:
                continue
            x, m, s = finite_positive(c["centre"], c["mean"], nan_array(c["standard_deviation"]))
            if len(x) == 0:
                continue
            # <E>/(Delta sigma_y/sigma_x): horizontal where E ~ N sigma_x^1.85 Delta sigma_y/sigma_x.
            ax.errorbar(x, m / x, yerr=np.nan_to_num(s) / x, fmt="o-", ms=3, lw=1, color=color,
                        label=run_label(run), capsize=0)
            if stress and run.get("particles") and run.get("confining_stress"):
                level = stress[coefficient] * run["particles"] * run["confining_stress"] ** 1.85
                ax.axhline(level, color=color, ls="--", lw=0.8)
            drawn = True
    if not drawn:
        plt.close(fig)
        raise Skip("no stress-drop conditional averages")
    for ax, name in zip(axes, (r"$\langle \Delta U\rangle / (\Delta\sigma_y/\sigma_x)$ (J)",
                               r"$\langle D\rangle / (\Delta\sigma_y/\sigma_x)$ (J)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"$\Delta\sigma_y / \sigma_x$")
        ax.set_ylabel(name)
    axes[0].set_title(r"bars: std. dev.; dashed: $c\,N\sigma_x^{1.85}$ (large avalanches)", fontsize=9)
    legend(axes[0], fontsize=7)
    save(fig, out, "fig04_energy_stress", made)


def fig_stages(report, runs, out, made):
    # The paper compares L5kSc5 and D5kSc5; take those when present, else the first two runs.
    usable = [r for r in runs if "energy_drop_stage_A" in r.get("details", {}).get("densities", {})]
    preferred = [r for r in usable if any(k in (r["preset"] + r["name"]) for k in ("L5kSc5", "D5kSc5"))]
    shown = (preferred or usable)[:2]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    drawn = False
    styles = {"stage_A": ("s", "", "A"), "stage_B": ("^", "", "B"), "": ("", "-", "all")}
    for run, color in zip(shown, colors(len(shown))):
        for ax, column in ((axes[0], "kinetic_peak"), (axes[1], "energy_drop")):
            for suffix, (marker, line, label) in styles.items():
                name = column + ("_" + suffix if suffix else "")
                d = run.get("details", {}).get("densities", {}).get(name)
                if d is None:
                    continue
                plot_density(ax, d, "%s %s" % (run_label(run), label), color, marker=marker, line=line)
                drawn = True
    if not drawn:
        plt.close(fig)
        raise Skip("no stage densities")
    for ax, exponent, name in ((axes[0], 4.0 / 3.0, "K (J)"), (axes[1], 1.5, r"$\Delta U$ (J)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        lo, hi = ax.get_xlim()
        ylo, yhi = ax.get_ylim()
        x = np.geomspace(lo * 3, hi / 3, 10)
        ax.plot(x, math.sqrt(ylo * yhi) * (x / math.sqrt(lo * hi)) ** (-exponent), "k-", lw=1.2,
                label="SMFT slope -%.3g" % exponent)
        ax.set_xlabel(name)
        ax.set_ylabel("P (1/J)")
        legend(ax, fontsize=6)
    axes[0].set_title("stages A (before the split strain) and B (after)", fontsize=9)
    save(fig, out, "fig05_stage_distributions", made)


def window_bounds(run, key):
    e = run.get(key)
    if not e:
        return None
    return e["window_log10"], e["high_pressure_window"], e


def fig_distributions(report, runs, out, made):
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    drawn = False
    options = report["options"]
    for run, color in zip(runs, colors(len(runs))):
        for row, (raw, rescaled, key) in enumerate((("energy_drop", "energy_drop_rescaled", "energy_exponent"),
                                                    ("kinetic_peak", "kinetic_peak_rescaled", "kinetic_exponent"))):
            d = run.get("details", {}).get("densities", {})
            if raw in d:
                plot_density(axes[row][0], d[raw], run_label(run), color)
                drawn = True
            if rescaled in d:
                exponent = run.get(key)
                # Normalise each curve to the fraction of its events inside the window (collapse).
                scale = 1.0
                if exponent and exponent["events_in_window"]:
                    scale = d[rescaled]["normalisation_count"] / exponent["events_in_window"]
                plot_density(axes[row][1], d[rescaled], run_label(run), color, scale=scale)
                if exponent and exponent.get("exponent") is not None:
                    lo, hi = exponent["window_log10"]
                    a, b, alpha = 10 ** lo, 10 ** hi, exponent["exponent"]
                    x = np.geomspace(a, b, 50)
                    beta = alpha - 1.0
                    norm = (1.0 / math.log(b / a)) if abs(beta) < 1e-9 else beta / (a ** -beta - b ** -beta)
                    symbol = r"$\hat\kappa$" if row == 0 else r"$\hat\varepsilon$"
                    axes[row][1].plot(x, norm * x ** -alpha, "--", color=color, lw=0.9,
                                      label="%s fit: %s" % (run_label(run), with_error(symbol, exponent)))
    if not drawn:
        plt.close(fig)
        raise Skip("no densities")
    for row, (name, window, window_high) in enumerate(((r"\Delta U", "energy_window", "energy_window_high_pressure"),
                                                       ("K", "kinetic_window", "kinetic_window_high_pressure"))):
        for column in range(2):
            ax = axes[row][column]
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_ylabel("P")
        axes[row][0].set_xlabel(r"$%s$ (J)" % name)
        axes[row][1].set_xlabel(r"$\widetilde{%s}$" % name)
        lo, hi = options[window]
        for v in (lo, hi):
            axes[row][1].axvline(10 ** v, color="k", ls="--", lw=0.8)
        axes[row][1].axvline(10 ** options[window_high][0], color="k", ls=":", lw=0.8)
    legend(axes[0][0], fontsize=7)
    legend(axes[0][1], fontsize=6)
    legend(axes[1][1], fontsize=6)
    axes[0][1].set_title("rescaled; dashed: windows (dotted: $\\sigma_x \\geq 10^6$), fitted power laws",
                         fontsize=8)
    save(fig, out, "fig06_distributions", made)


def fig_conditional(report, runs, out, made):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    drawn = False
    for run, color in zip(runs, colors(len(runs))):
        cond = run.get("details", {}).get("conditional_averages", {})
        for ax, key, fit_key in ((axes[0], "kinetic_rescaled_given_energy_rescaled", "gamma_fit"),
                                 (axes[1], "duration_given_energy_rescaled", "duration_exponent")):
            c = cond.get(key)
            if c is None:
                continue
            x, m, s = finite_positive(c["centre"], c["mean"], nan_array(c["standard_deviation"]))
            ax.errorbar(x, m, yerr=np.nan_to_num(s), fmt="o-", ms=3, lw=1, color=color,
                        label=run_label(run), capsize=0, alpha=0.85)
            fit = run.get(fit_key)
            if fit:
                lo, hi = fit["x_range"]
                grid = np.geomspace(lo, hi, 20)
                symbol = r"$\hat\gamma$" if fit_key == "gamma_fit" else "slope"
                ax.plot(grid, 10 ** fit["intercept_log10"] * grid ** fit["exponent"], "--",
                        color=color, lw=1.2, label="fit: " + with_error(symbol, fit))
            drawn = True
    if not drawn:
        plt.close(fig)
        raise Skip("no conditional averages on Delta U~")
    axes[0].set_ylabel(r"$\langle \widetilde{K} | \widetilde{\Delta U}\rangle$")
    axes[1].set_ylabel(r"$\langle T | \widetilde{\Delta U}\rangle$ (s)")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"$\widetilde{\Delta U}$")
    axes[0].set_title(r"bars: std. dev.; dashed: least-squares fits in the $\widetilde{\Delta U}$ window",
                      fontsize=8)
    legend(axes[0], fontsize=7)
    legend(axes[1], fontsize=7)
    save(fig, out, "fig07_conditional_averages", made)


def fig_exponents(report, runs, out, made):
    """kappa (blue) and epsilon (red) of every run against sigma_x, one marker shape per N (the
    runs of one N and sigma_x side by side, in the order of the report)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    drawn = False
    seen = {}
    sizes = sorted({int(r["particles"]) for r in runs if r.get("particles") and r.get("confining_stress")})
    shapes = dict(zip(sizes, "osDv^P*X"))
    for run in sorted(runs, key=lambda r: int(r.get("particles") or 0)):
        sigma = run.get("confining_stress")
        if not sigma:
            continue
        shape = shapes.get(int(run.get("particles") or 0), "o")
        jitter = 1.0 + 0.04 * seen.get(round(math.log10(sigma), 2), 0)
        seen[round(math.log10(sigma), 2)] = seen.get(round(math.log10(sigma), 2), 0) + 1
        if run.get("kappa") is not None:
            ax.errorbar(sigma * jitter, run["kappa"], yerr=run["kappa_error"], fmt="b" + shape, ms=6, capsize=2)
            drawn = True
        if run.get("epsilon") is not None:
            ax.errorbar(sigma * jitter, run["epsilon"], yerr=run["epsilon_error"], fmt="r" + shape, ms=6, capsize=2)
            drawn = True
        scaling = run.get("scaling_relation")
        if scaling:
            ax.errorbar(sigma * jitter * 1.015, scaling["kappa_from_scaling"],
                        yerr=scaling["kappa_from_scaling_error"], fmt="b" + shape, ms=3, alpha=0.5, capsize=0)
            ax.errorbar(sigma * jitter * 1.015, scaling["epsilon_from_scaling"],
                        yerr=scaling["epsilon_from_scaling_error"], fmt="r" + shape, ms=3, alpha=0.5, capsize=0)
    if not drawn:
        plt.close(fig)
        raise Skip("no exponents")
    ax.axhline(1.5, color="b", ls="--", lw=0.8)
    ax.axhline(4.0 / 3.0, color="r", ls="--", lw=0.8)
    ax.plot([], [], "bs", ms=8, label=r"$\kappa$")
    ax.plot([], [], "rs", ms=8, label=r"$\varepsilon$")
    for n in sizes:
        ax.plot([], [], "k" + shapes[n], mfc="none", ls="none", label="N = %d" % n)
    ax.plot([], [], "ko", ms=3, alpha=0.5, label="from the scaling relation and $\\hat\\gamma$")
    ax.set_xscale("log")
    ax.set_ylim(0.6, 2.4)
    ax.set_xlabel(r"$\sigma_x$ (N/m)")
    ax.set_ylabel("exponent")
    ax.set_title("ML exponents (bars: curvature of the likelihood); dashed: SMFT", fontsize=9)
    legend(ax, fontsize=7)
    save(fig, out, "fig08_exponents", made)


def fig_interevent(report, runs, out, made):
    """Fig. 9 for three runs (L5kSc5, D5kSc5, D2kSc5 when present) and Fig. S3 for the others."""
    usable = [r for r in runs if r.get("details", {}).get("interevent")]
    if not usable:
        raise Skip("no interevent curves")
    keys = ("L5kSc5", "D5kSc5", "D2kSc5")
    preferred = [r for k in keys for r in usable if k in (r["preset"] + r["name"])]
    main = (preferred + [r for r in usable if r not in preferred])[:3]
    interevent_rows(report, main, out, made, "fig09_interevent")
    rest = [r for r in usable if r not in main]
    if rest:
        interevent_rows(report, rest, out, made, "figS3_interevent")


def interevent_rows(report, shown, out, made, name):
    curves = report.get("curves")
    fig, axes = plt.subplots(len(shown), 3, figsize=(13, 3.8 * len(shown)), squeeze=False)
    for row, run in enumerate(shown):
        details = run["details"]["interevent"]
        summary = [s for s in run["interevent"] if s.get("threshold") is not None]
        palette = colors(len(details))
        for i, (curve, color) in enumerate(zip(details, palette)):
            info = summary[i] if i < len(summary) else {}
            label = "%.0f %% (n = %s)" % (100 * info.get("fraction_kept", float("nan")), info.get("events_kept", "?"))
            x, y, e = finite_positive(curve["log_density"]["centre"], curve["log_density"]["density"],
                                      curve["log_density"]["error"])
            axes[row][0].errorbar(x, y, yerr=e, fmt="o-", ms=3, lw=1, color=color, label=label, capsize=0)
            lin = curve["linear_density"]
            xl, yl, el = finite_positive(lin["centre"], lin["density"], lin["error"])
            axes[row][1].errorbar(xl, yl, yerr=el, fmt="o-", ms=3, lw=1, color=color, label=label, capsize=0)
            if curve.get("ecdf_h"):
                h = np.array(curve["ecdf_h"])
                axes[row][2].plot(h, np.array(curve["ecdf_value"]) - h, "-", color=color, lw=1.2, label=label)
        if curves:
            xw = np.array(curves["x"])
            for theta, density, style in zip(curves["theta"], curves["weibull_paper"], ("-", "--", ":")):
                for ax in axes[row][:2]:
                    ax.plot(xw, density, "k" + style, lw=0.9, label=r"Weibull $\theta = %g$" % theta)
        # KS bands of the first threshold (all events): +- D_crit(n) at each confidence.
        first = summary[0].get("bi_test") if summary else None
        if first:
            levels = sorted(first["critical_values"], key=lambda level: -level["critical_value"])
            for level, shade in zip(levels, ("0.9", "0.75", "0.6")):
                d = level["critical_value"]
                axes[row][2].fill_between([0, 1], [-d, -d], [d, d], color=shade, zorder=0,
                                          label="%.4g %% band (n = %d)" % (100 * level["confidence"], first["n"]))
        axes[row][0].set_xscale("log")
        axes[row][0].set_yscale("log")
        axes[row][0].set_xlim(1e-3, 20)
        axes[row][0].set_ylim(1e-4, 10)
        axes[row][1].set_yscale("log")
        axes[row][1].set_xlim(0, 8)
        axes[row][1].set_ylim(1e-4, 3)
        axes[row][2].set_xlim(0, 1)
        axes[row][2].axhline(0, color="k", lw=0.6)
        for ax in axes[row][:2]:
            ax.set_xlabel(r"$\Delta\epsilon_y / \langle\Delta\epsilon_y\rangle(K)$")
            ax.set_ylabel("P")
        axes[row][2].set_xlabel("H")
        axes[row][2].set_ylabel(r"$F_n(H) - H$")
        sign = first["sign"] if first else "?"
        axes[row][0].set_title("%s: interevent strains" % run_label(run), fontsize=9)
        axes[row][2].set_title("Bi test: %s profile (below: regular S, above: clustered Z)" % sign, fontsize=9)
        legend(axes[row][0], fontsize=6)
        legend(axes[row][2], fontsize=6, loc="lower right")
    save(fig, out, name, made)


def fig_correlations(report, runs, out, made):
    usable = [r for r in runs if r.get("autocorrelation")]
    if not usable:
        raise Skip("no autocorrelations")
    run = next((r for k in ("L5kSc5", "D5kSc5") for r in usable if k in (r["preset"] + r["name"])), usable[0])
    cat = read_group(run["file"], "catalog")
    if cat is None or cat["strain_y0"] is None or len(cat["strain_y0"]) == 0:
        raise Skip("no avalanches in %s" % run["file"])
    fig, axes = plt.subplots(2, 2, figsize=(10, 8))
    ts = read_group(run["file"], "timeseries")
    if cat is not None and cat["strain_y0"] is not None and cat["stress_y_minus"] is not None:
        n = len(cat["strain_y0"])
        a, b = n // 2, min(n, n // 2 + 25)
        lo, hi = cat["strain_y0"][a], cat["strain_y0"][b - 1]
        if ts is not None and ts["strain_y"] is not None:
            inside = (ts["strain_y"] >= lo) & (ts["strain_y"] <= hi)
            axes[0][0].plot(ts["strain_y"][inside], ts["stress_y"][inside], "b-", lw=1, label=r"$\sigma_y(\epsilon_y)$")
        axes[0][0].plot(cat["strain_y0"][a:b], cat["stress_y_minus"][a:b], "k--", lw=0.8, label=r"$\sigma_y(t^-)$")
        if cat["stress_y_plus"] is not None:
            axes[0][0].plot(cat["strain_y0"][a:b], cat["stress_y_plus"][a:b], "k:", lw=0.8, label=r"$\sigma_y(t^+)$")
        axes[0][0].set_xlabel(r"$\epsilon_y$")
        axes[0][0].set_ylabel(r"$\sigma_y$ (N/m)")
        legend(axes[0][0], fontsize=7)
        axes[0][0].set_title("%s: 25 avalanches" % run_label(run), fontsize=9)
    acf = run.get("details", {}).get("autocorrelation", {})
    summary = run["autocorrelation"]
    for series, color, label in (("stress_y_minus", "b", r"$\sigma_y(t^-)$"), ("stress_y_plus", "r", r"$\sigma_y(t^+)$")):
        values = acf.get(series)
        if not values:
            continue
        j = np.arange(len(values))
        axes[0][1].plot(j[1:], values[1:], "o", color=color, ms=3, label=label)
        fits = summary.get(series, {})
        grid = np.linspace(1, len(values) - 1, 200)
        if fits.get("literal"):
            f = fits["literal"]
            axes[0][1].plot(grid, f["amplitude"] * np.exp(-grid ** f["exponent"]), "-", color=color, lw=1,
                            label=r"$A e^{-j^\xi}$, " + with_error(r"$\xi$", f, error_key="exponent_error"))
        if fits.get("scaled"):
            f = fits["scaled"]
            axes[0][1].plot(grid, f["amplitude"] * np.exp(-(grid / f["scale"]) ** f["exponent"]), "--", color=color,
                            lw=1, label=r"$A e^{-(j/\tau)^\xi}$, " + with_error(r"$\xi$", f, error_key="exponent_error"))
    axes[0][1].set_xlabel("j")
    axes[0][1].set_ylabel("C(j) (%s)" % summary.get("estimator", ""))
    legend(axes[0][1], fontsize=6)
    cond = run.get("details", {}).get("conditional_averages", {})
    for ax, key, which, fit_key in ((axes[1][0], "interval_given_previous_drop", "previous", "previous_exponent"),
                                    (axes[1][1], "interval_given_next_drop", "next", "next_exponent")):
        if cat is not None and cat["stress_drop"] is not None:
            eps = cat["strain_y0"]
            drop = cat["stress_drop"]
            interval = np.diff(eps)
            x = drop[:-1] if which == "previous" else drop[1:]
            keep = (x > 0) & (interval > 0)
            ax.plot(x[keep], interval[keep], ".", color="0.6", ms=2)
        c = cond.get(key)
        tp = run.get("time_predictability") or {}
        fit = tp.get(fit_key)
        if c:
            xc, m = finite_positive(c["centre"], c["mean"])
            ax.plot(xc, m, "o-", color="C1", ms=3, lw=1.2, label="conditional average")
            if fit and len(xc):
                # The fit covers all bins with enough events: draw it over the averaged range.
                grid = np.geomspace(xc.min(), xc.max(), 20)
                ax.plot(grid, 10 ** fit["intercept_log10"] * grid ** fit["exponent"], "k-", lw=1,
                        label="fit: " + with_error("exponent", fit))
        pearson = tp.get(which + "_log_pearson")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"$\Delta\sigma_y$ (N/m) of the %s avalanche" % which)
        ax.set_ylabel(r"$\Delta\epsilon_y$")
        if pearson:
            ax.set_title("r(log, log) = %.3f, p = %.2g" % (pearson["r"], pearson["p_value"]), fontsize=9)
        legend(ax, fontsize=7)
    save(fig, out, "fig10_correlations", made)


def fig_durations(report, runs, out, made):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    drawn = False
    for run, color in zip(runs, colors(len(runs))):
        d = run.get("details", {}).get("densities", {}).get("duration")
        if d:
            plot_density(ax, d, run_label(run), color)
            drawn = True
    if not drawn:
        plt.close(fig)
        raise Skip("no durations")
    ax.set_xscale("log")
    ax.set_yscale("log")
    lo, hi = ax.get_xlim()
    ylo, yhi = ax.get_ylim()
    x = np.geomspace(lo * 3, hi / 3, 10)
    ax.plot(x, math.sqrt(ylo * yhi) * (x / math.sqrt(lo * hi)) ** -2.0, "k-", lw=1, label="slope -2 (guide)")
    ax.set_xlabel("T (s)")
    ax.set_ylabel("P(T) (1/s)")
    legend(ax, fontsize=7)
    save(fig, out, "figS1_durations", made)


def fig_first_quartile(report, runs, out, made):
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    drawn = False
    for run, color in zip(runs, colors(len(runs))):
        c = run.get("details", {}).get("completeness")
        if c and c["fraction_kept"]:
            axes[0].plot(c["fraction_kept"], c["first_quartile_ratio"], "o-", color=color, ms=3, label=run_label(run))
            drawn = True
        if run.get("first_quartile_ratio_mean") is not None and run.get("particles"):
            axes[1].plot(run["particles"], run["first_quartile_ratio_mean"], "o", color=color, ms=6)
    if not drawn:
        plt.close(fig)
        raise Skip("no completeness curves")
    axes[0].axhline(1.0, color="k", ls="--", lw=0.8)
    axes[1].axhline(1.0, color="k", ls="--", lw=0.8)
    axes[0].set_xlabel("catalog completeness (fraction of events kept by the K threshold)")
    axes[0].set_ylabel(r"$\#\{x < \ln(4/3)\}/n \;/\; (1/4)$")
    axes[1].set_xscale("log")
    axes[1].set_xlabel("N")
    axes[1].set_ylabel("mean over the thresholds")
    legend(axes[0], fontsize=7)
    save(fig, out, "figS6_first_quartile", made)


def fig_energy_squared(report, runs, out, made):
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    drawn = False
    for i, (run, color) in enumerate(zip(runs, colors(len(runs)))):
        c = run.get("details", {}).get("conditional_averages", {}).get("energy_squared_given_kinetic")
        if not c:
            continue
        if not drawn:
            cat = read_group(run["file"], "catalog")
            if cat is not None and cat["energy_drop_squared"] is not None:
                ax.plot(cat["kinetic_peak"], cat["energy_drop_squared"], ".", color="gold", ms=2,
                        label=run_label(run) + " events", zorder=0)
        x, m, s = finite_positive(c["centre"], c["mean"], nan_array(c["standard_deviation"]))
        ax.errorbar(x, m, yerr=np.nan_to_num(s), fmt="o-", ms=3, color=color, lw=1, label=run_label(run))
        drawn = True
    if not drawn:
        plt.close(fig)
        raise Skip("no Delta(U^2) averages")
    ax.set_xscale("log")
    ax.set_yscale("log")
    lo, hi = ax.get_xlim()
    ylo, yhi = ax.get_ylim()
    x = np.geomspace(lo, hi, 10)
    ax.plot(x, math.sqrt(ylo * yhi) * x / math.sqrt(lo * hi), color="0.5", ls="--", lw=1, label="proportionality (guide)")
    ax.set_xlabel("K (J)")
    ax.set_ylabel(r"$\Delta(U^2) = \int (dU/dt)^2 dt$ (J$^2$/s)")
    legend(ax, fontsize=7)
    save(fig, out, "figS7_energy_squared", made)


def fig_maps(report, runs, out, made):
    shown = [r for r in runs if r.get("details", {}).get("energy_map") or r.get("details", {}).get("kinetic_map")]
    if not shown:
        raise Skip("no exponent maps")
    shown = shown[:4]
    fig, axes = plt.subplots(len(shown), 2, figsize=(10, 4.2 * len(shown)), squeeze=False)
    for row, run in enumerate(shown):
        for column, (key, window_key, name) in enumerate((("energy_map", "energy_exponent", r"\kappa"),
                                                          ("kinetic_map", "kinetic_exponent", r"\varepsilon"))):
            ax = axes[row][column]
            m = run["details"].get(key)
            if not m:
                ax.set_visible(False)
                continue
            z = np.array([nan_array(r) for r in m["exponent"]])
            xmin, xmax = np.log10(m["x_min"]), np.log10(m["x_max"])
            mesh = ax.pcolormesh(xmax, xmin, np.ma.masked_invalid(z), cmap="viridis", vmin=0.8, vmax=2.2, shading="nearest")
            fig.colorbar(mesh, ax=ax, label=r"$\hat{%s}$" % name)
            e = run.get(window_key)
            if e:
                lo, hi = e["window_log10"]
                ax.plot([hi], [lo], "r*", ms=12, label="fitting window")
                legend(ax, fontsize=7)
            ax.set_xlabel(r"$\log_{10} x_{max}$")
            ax.set_ylabel(r"$\log_{10} x_{min}$")
            ax.set_title("%s: ML map of $%s$" % (run_label(run), name), fontsize=9)
    save(fig, out, "figS_exponent_maps", made)


FIGURES = [fig_stress_strain, fig_closeup, fig_energy_stress, fig_stages, fig_distributions,
           fig_conditional, fig_exponents, fig_interevent, fig_correlations, fig_durations,
           fig_first_quartile, fig_energy_squared, fig_maps]


def pooled_entries(report, runs):
    """The runs of Figs. 5 and 6 with each pooled group of two or more runs in place of its runs.

    A group (report["pooled"]["groups"], runs of one preset, N, sigma_x and strain rate) carries
    the densities of its pooled events and its pooled fits under the keys of a run, so it is
    drawn as one curve with its pooled power laws; runs in no such group are drawn on their own.
    """
    groups = [g for g in report.get("pooled", {}).get("groups", []) if g.get("fitted") and g.get("details")]
    members = {f for g in groups for f in g["files"]}
    entries = []
    for g in groups:
        entries.append({
            "name": "pooled %s N %g sigma_x %g (%d runs, %d events)" % (
                g["preset"], g["particles"], g["confining_stress"], len(g["runs"]), g["events"]),
            "preset": g["preset"],
            "details": g["details"],
            "energy_exponent": g.get("energy_exponent"),
            "kinetic_exponent": g.get("kinetic_exponent"),
        })
    return entries + [r for r in runs if r["file"] not in members]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--analysis", required=True, help="JSON of gavel analyze --details")
    parser.add_argument("--out", required=True, help="folder for the figures")
    parser.add_argument("--formats", default="png,pdf",
                        help="comma-separated figure formats: png, pdf, svg (default png,pdf)")
    args = parser.parse_args(argv)
    formats = [f.strip().lower() for f in args.formats.split(",") if f.strip()]
    unknown = [f for f in formats if f not in ("png", "pdf", "svg")]
    if not formats or unknown:
        print("gavel_plot.py: --formats takes png, pdf and svg, got %r" % args.formats, file=sys.stderr)
        return 2
    FORMATS[:] = formats
    with open(args.analysis) as f:
        report = json.load(f)
    runs = [r for r in report["runs"] if not any(e["statistic"] == "file" for e in r["errors"])]
    os.makedirs(args.out, exist_ok=True)
    made, failed = [], 0
    pooled = pooled_entries(report, runs)
    for figure in FIGURES:
        try:
            figure(report, pooled if figure in (fig_stages, fig_distributions) else runs, args.out, made)
        except Skip as reason:
            print("gavel plot: %s skipped: %s" % (figure.__name__[4:], reason), file=sys.stderr)
        except Exception:  # a bug or unexpected data: report it and go on with the others
            failed += 1
            print("gavel plot: %s failed:" % figure.__name__[4:], file=sys.stderr)
            traceback.print_exc()
            plt.close("all")
    for path in made:
        print(path)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
