#!/usr/bin/env python3
"""gavel.analysis: the estimators of gavel analyze on numpy arrays, against independent
references.

- fit_truncated_power_law on seeded samples of known truncated power laws recovers the exponent
  within 3 sigma, and equals a scipy maximisation of the same likelihood (exponent, error from
  its curvature, log-likelihood);
- on a synthetic run file (gavel-synthetic-run), it gives bit for bit the exponent, error and
  event count that `gavel analyze --format json` reports for the same window;
- conditional_average, interevent and bi_test against numpy computations and known cases.

Usage: test_analysis.py --gavel GAVEL --synthetic GAVEL_SYNTHETIC_RUN --work DIR
(PYTHONPATH must hold <build>/python).
"""
import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np
from scipy import optimize

import gavel
import gavel.analysis as ga

failures = []


def check(condition, message):
    print(("ok   " if condition else "FAIL ") + message)
    if not condition:
        failures.append(message)


def sample_truncated_power_law(rng, alpha, a, b, n):
    """Inverse-CDF samples of p(x) ~ x^-alpha on [a, b]."""
    u = rng.random(n)
    e = 1.0 - alpha
    return (a ** e + u * (b ** e - a ** e)) ** (1.0 / e)


def reference_fit(x, a, b):
    """Independent MLE: the root of the score of ln L(alpha) = n ln((alpha-1)/(a^(1-alpha) -
    b^(1-alpha))) - alpha sum ln x (scipy's brentq); the error from a finite-difference
    curvature of ln L."""
    x = x[(x >= a) & (x <= b)]
    n, s = len(x), np.sum(np.log(x))

    def log_l(alpha):
        e = 1.0 - alpha
        return n * math.log((alpha - 1.0) / (a ** e - b ** e)) - alpha * s

    def score(alpha):  # d ln L / d alpha
        e = 1.0 - alpha
        return (n / (alpha - 1.0) - s -
                n * (b ** e * math.log(b) - a ** e * math.log(a)) / (a ** e - b ** e))

    alpha = optimize.brentq(score, 1.0001, 6.0, xtol=1e-14, rtol=1e-15)
    h = 1e-4
    curvature = -(log_l(alpha + h) - 2 * log_l(alpha) + log_l(alpha - h)) / h ** 2
    return alpha, 1.0 / math.sqrt(curvature), n, log_l(alpha)


def power_law_tests():
    rng = np.random.default_rng(20261217)
    for alpha, a, b, n in ((1.5, 1.0, 1e3, 4000), (2.2, 1e-12, 1e-9, 3000), (1.33, 0.5, 50.0, 2000)):
        x = sample_truncated_power_law(rng, alpha, a, b, n)
        # events outside the window are ignored: add some
        x = np.concatenate([x, np.full(25, a / 2), np.full(25, b * 2)])
        fit = ga.fit_truncated_power_law(x, a, b)
        check(fit["n"] == n, f"alpha {alpha}: {fit['n']} events in the window (expected {n})")
        check(abs(fit["exponent"] - alpha) < 3 * fit["error"],
              f"alpha {alpha}: recovered {fit['exponent']:.4f} +- {fit['error']:.4f}")
        ref_alpha, ref_error, ref_n, ref_log_l = reference_fit(x, a, b)
        check(abs(fit["exponent"] - ref_alpha) < 1e-10,
              f"alpha {alpha}: exponent {fit['exponent']:.10f} = scipy's {ref_alpha:.10f}")
        check(abs(fit["error"] / ref_error - 1) < 1e-4,
              f"alpha {alpha}: error {fit['error']:.6g} = the curvature's {ref_error:.6g}")
        check(abs(fit["log_likelihood"] - ref_log_l) < 1e-8 * abs(ref_log_l),
              f"alpha {alpha}: log-likelihood {fit['log_likelihood']:.6f} = {ref_log_l:.6f}")
    try:
        ga.fit_truncated_power_law([1.0, 2.0, 3.0], 1.0, 10.0)
        check(False, "three events: no error")
    except ValueError as error:  # gavel.Error
        check(isinstance(error, gavel.Error) and "holds 3" in str(error),
              f"three events: gavel.Error ({error})")
    untruncated = ga.fit_power_law(sample_truncated_power_law(rng, 2.5, 1.0, 1e12, 5000), 1.0)
    check(abs(untruncated["exponent"] - 2.5) < 3 * untruncated["error"],
          f"untruncated: {untruncated['exponent']:.4f} +- {untruncated['error']:.4f} (2.5)")


def same_as_gavel_analyze(gavel_exe, synthetic, work):
    path = os.path.join(work, "synthetic.h5")
    subprocess.run([synthetic, path, "--events", "600", "--seed", "7", "--kappa", "1.3",
                    "--confining-stress", "1e5"], check=True, stdout=subprocess.DEVNULL)
    with gavel.open(path) as run:
        energy = run.catalog["energy_drop"].to_numpy()
    logs = np.log10(energy[energy > 0])
    lo, hi = (round(v, 2) for v in np.quantile(logs, [0.1, 0.9]))
    report = os.path.join(work, "synthetic.json")
    subprocess.run([gavel_exe, "analyze", path, "--energy-scaling", "0,0", f"--energy-window={lo},{hi}",
                    f"--energy-window-high={lo},{hi}", "--format", "json", "--out", report,
                    "--overwrite"], check=True, stdout=subprocess.DEVNULL)
    cpp = json.load(open(report))["runs"][0]["energy_exponent"]
    fit = ga.fit_truncated_power_law(energy, 10.0 ** lo, 10.0 ** hi)
    check(fit["exponent"] == cpp["exponent"] and fit["error"] == cpp["error"] and
          fit["n"] == cpp["events_in_window"],
          f"gavel analyze on {path}, window [{lo}, {hi}]: kappa {cpp['exponent']!r} +- "
          f"{cpp['error']!r} ({cpp['events_in_window']} events); gavel.analysis {fit['exponent']!r}"
          f" +- {fit['error']!r} ({fit['n']} events)")


def conditional_average_tests():
    rng = np.random.default_rng(3)
    x = 10 ** rng.uniform(-2, 2, 3000)
    y = 2.0 * x ** 1.5 * rng.lognormal(0, 0.1, x.size)
    table = ga.conditional_average(x, y, bins_per_decade=4)
    ok = True
    for row in table.itertuples():
        inside = (x >= row.lower_edge) & (x < row.upper_edge)
        if row.Index == len(table) - 1:
            inside |= x == row.upper_edge
        ok &= row.count == inside.sum()
        if row.count > 1:
            ok &= abs(row.mean - y[inside].mean()) <= 1e-12 * abs(row.mean)
            ok &= abs(row.standard_deviation - y[inside].std(ddof=1)) <= 1e-10 * row.standard_deviation
    check(ok and table["count"].sum() == x.size,
          f"conditional_average: {len(table)} bins, counts, means and std = numpy's")
    slope = np.polyfit(np.log10(table["centre"]), np.log10(table["mean"]), 1)[0]
    check(abs(slope - 1.5) < 0.05, f"conditional_average: slope {slope:.3f} (1.5)")


def interevent_and_bi_tests():
    rng = np.random.default_rng(11)
    strain = np.cumsum(rng.exponential(1e-5, 2000))  # a Poisson process
    energy = rng.pareto(1.0, strain.size) + 1.0
    s = ga.interevent(strain, energy, fraction=0.5)
    kept = np.sort(strain[energy >= s["threshold"]])
    dx = np.diff(kept)
    check(s["events_kept"] == kept.size and np.array_equal(s["interval"], dx) and
          abs(s["mean_interval"] - dx.mean()) < 1e-15 * dx.mean(),
          f"interevent: {s['events_kept']} kept of {s['events_total']}, intervals = numpy's")
    f = np.mean(dx / dx.mean() < math.log(4 / 3))
    check(s["first_quartile_fraction"] == f and abs(s["first_quartile_ratio"] - 1) < 0.15,
          f"interevent: first-quartile ratio {s['first_quartile_ratio']:.3f} (Poisson: 1)")
    poisson = ga.bi_test(strain)
    check(poisson["p_value"] > 1e-3 and not poisson["critical_values"][1]["rejected"],
          f"bi_test Poisson: D = {poisson['statistic']:.4f}, p = {poisson['p_value']:.3g}")
    regular = ga.bi_test(np.arange(500) + rng.uniform(-0.1, 0.1, 500))
    check(regular["sign"] == "S" and regular["critical_values"][1]["rejected"],
          f"bi_test regular: sign {regular['sign']}, p = {regular['p_value']:.3g}, rejected")
    h = np.asarray(poisson["h"])
    check(poisson["n"] == h.size == strain.size - 4 and np.all((h >= 0) & (h <= 1)),
          f"bi_test strict: {h.size} h values in [0, 1] for {strain.size} events")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--gavel", required=True)
    parser.add_argument("--synthetic", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    power_law_tests()
    same_as_gavel_analyze(args.gavel, args.synthetic, args.work)
    conditional_average_tests()
    interevent_and_bi_tests()
    print(f"{len(failures)} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
