#!/usr/bin/python3
"""Compares gavel::analysis with scipy on the same data (tests/analysis/ReferenceDump.cpp).

    compare_with_scipy.py PATH/TO/gavel_analysis_reference

Exit status 0: every comparison within its tolerance; 1: a mismatch (printed); 77: scipy is not
installed (the test is skipped, as CTest's SKIP_RETURN_CODE).
Tolerances: KS statistics and OLS are the same arithmetic (1e-12 relative); p-values and
distribution values 1e-7 relative (or 1e-12 absolute below 1e-5) where both use the
Simard-L'Ecuyer algorithms (critical values: scipy's sf at ours gives alpha to 1e-8; scipy's
isf inverts its Pelz-Good CDF and agrees to 1e-5); curve fits 1e-5 relative in the parameters and 1e-3 in their
errors (two independent optimisers stopping at slightly different points).
"""

import json
import math
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np
    import scipy
    from scipy import optimize, special, stats
except ImportError as error:  # python3-scipy not installed: skip
    print("compare_with_scipy: skipped (%s)" % error)
    sys.exit(77)

failures = []
checks = 0


def close(name, ours, theirs, rtol, atol=0.0):
    global checks
    checks += 1
    ours, theirs = float(ours), float(theirs)
    if not (abs(ours - theirs) <= atol + rtol * abs(theirs)):
        failures.append("%s: gavel %.17g, scipy %.17g (rtol %g, atol %g)" % (name, ours, theirs, rtol, atol))


def main():
    np.seterr(all="ignore")  # curve_fit may try negative scales on its way
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "reference.json")
        subprocess.run([sys.argv[1], path], check=True)
        with open(path) as f:
            data = json.load(f)
    print("scipy %s, numpy %s" % (scipy.__version__, np.__version__))

    for case in data["ks"]:
        h = np.array(case["h"])
        result = stats.kstest(h, "uniform", method="exact")
        close("ks %s statistic" % case["name"], case["statistic"], result.statistic, 1e-12)
        close("ks %s p-value" % case["name"], case["p_value"], result.pvalue, 1e-7, 1e-12)
        plus = stats.kstest(h, "uniform", alternative="greater", method="exact").statistic
        minus = stats.kstest(h, "uniform", alternative="less", method="exact").statistic
        close("ks %s D+" % case["name"], case["d_plus"], plus, 1e-12)
        close("ks %s D-" % case["name"], case["d_minus"], minus, 1e-12)
        if hasattr(result, "statistic_sign"):  # scipy >= 1.10: +1 when D+ is the larger
            close("ks %s sign" % case["name"], math.copysign(1.0, case["signed_deviation"]),
                  result.statistic_sign, 0.0)
            close("ks %s location" % case["name"], case["deviation_location"],
                  result.statistic_location, 1e-12)

    for case in data["kolmogorov"]:
        n, d = case["n"], case["d"]
        close("kstwo.cdf(%.6g, %d)" % (d, n), case["cdf"], stats.kstwo.cdf(d, n), 1e-7, 1e-12)
        close("kstwo.sf(%.6g, %d)" % (d, n), case["sf"], stats.kstwo.sf(d, n), 1e-7, 1e-12)
    for case in data["critical_values"]:
        # Our critical value solves sf(d) = alpha with scipy's own exact sf; scipy's isf instead
        # inverts its CDF, which is the Pelz-Good series there, so it differs by ~1e-6.
        close("kstwo.sf(critical value(%g, %d))" % (case["alpha"], case["n"]),
              stats.kstwo.sf(case["d"], case["n"]), case["alpha"], 1e-8)
        close("kstwo.isf(%g, %d)" % (case["alpha"], case["n"]), case["d"],
              stats.kstwo.isf(case["alpha"], case["n"]), 1e-5)

    for i, case in enumerate(data["pearson"]):
        result = stats.pearsonr(case["x"], case["y"])
        close("pearson %d r" % i, case["r"], result.statistic, 1e-12)
        close("pearson %d p" % i, case["p_value"], result.pvalue, 1e-9, 1e-15)
        if len(case["x"]) > 3:
            interval = result.confidence_interval(0.95)
            close("pearson %d lower" % i, case["lower"], interval.low, 1e-9)
            close("pearson %d upper" % i, case["upper"], interval.high, 1e-9)

    def literal(j, amplitude, exponent):
        return amplitude * np.exp(-j ** exponent)

    def scaled(j, amplitude, scale, exponent):
        return amplitude * np.exp(-(j / scale) ** exponent)

    for case in data["stretched"]:
        acf = np.array(case["acf"])
        j = np.arange(1, len(acf), dtype=float)
        y = acf[1:]
        p, covariance = optimize.curve_fit(literal, j, y, p0=[1.0, 0.5], maxfev=20000,
                                           xtol=1e-14, ftol=1e-14)
        errors = np.sqrt(np.diag(covariance))
        ours = case["literal"]
        close("%s literal A" % case["name"], ours["amplitude"], p[0], 1e-5)
        close("%s literal xi" % case["name"], ours["exponent"], p[1], 1e-5)
        close("%s literal A error" % case["name"], ours["amplitude_error"], errors[0], 1e-3)
        close("%s literal xi error" % case["name"], ours["exponent_error"], errors[1], 1e-3)
        p, covariance = optimize.curve_fit(scaled, j, y, p0=[1.0, 5.0, 0.5], maxfev=20000,
                                           xtol=1e-14, ftol=1e-14)
        errors = np.sqrt(np.diag(covariance))
        ours = case["scaled"]
        close("%s scaled A" % case["name"], ours["amplitude"], p[0], 1e-5)
        close("%s scaled tau" % case["name"], ours["scale"], p[1], 1e-5)
        close("%s scaled xi" % case["name"], ours["exponent"], p[2], 1e-5)
        close("%s scaled tau error" % case["name"], ours["scale_error"], errors[1], 1e-3)
        close("%s scaled xi error" % case["name"], ours["exponent_error"], errors[2], 1e-3)

    for case in data["smft"]:
        strain, stress = np.array(case["strain"]), np.array(case["stress"])
        if case["free_origin"]:
            model = lambda e, s, e0, o: s * (1 - np.exp(-(e - o) / e0))  # noqa: E731
            p0 = [stress.max(), 0.02, strain.min()]
        else:
            model = lambda e, s, e0: s * (1 - np.exp(-(e - 0.01) / e0))  # noqa: E731
            p0 = [stress.max(), 0.02]
        p, covariance = optimize.curve_fit(model, strain, stress, p0=p0, maxfev=20000,
                                           xtol=1e-14, ftol=1e-14)
        errors = np.sqrt(np.diag(covariance))
        tag = "smft %s" % ("free" if case["free_origin"] else "fixed")
        close(tag + " sigma_c", case["critical_stress"], p[0], 1e-5)
        close(tag + " eps0", case["strain_scale"], p[1], 1e-5)
        close(tag + " sigma_c error", case["critical_stress_error"], errors[0], 1e-3)
        close(tag + " eps0 error", case["strain_scale_error"], errors[1], 1e-3)
        if case["free_origin"]:
            close(tag + " origin", case["strain_origin"], p[2], 1e-5)
            close(tag + " origin error", case["strain_origin_error"], errors[2], 1e-3)

    for case in data["ols"]:
        x, y = np.log10(case["centre"]), np.log10(case["mean"])
        result = stats.linregress(x, y)
        close("ols slope", case["exponent"], result.slope, 1e-12)
        close("ols slope error", case["error"], result.stderr, 1e-10)
        close("ols intercept", case["intercept"], result.intercept, 1e-12)
        close("ols intercept error", case["intercept_error"], result.intercept_stderr, 1e-10)

    for i, case in enumerate(data["powerlaw"]):
        x = np.array(case["x"])
        a, b = case["x_min"], case["x_max"]
        inside = x[(x >= a) & (x <= b)]
        n, s = len(inside), np.sum(np.log(inside))

        def negative_log_likelihood(alpha):
            # Written out independently of the C++: ln L = n ln(norm) - alpha sum ln x, with the
            # normaliser (alpha - 1)/(a^(1-alpha) - b^(1-alpha)), or 1/ln(b/a) at alpha = 1.
            if abs(alpha - 1.0) < 1e-12:
                log_norm = -math.log(math.log(b / a))
            else:
                log_norm = math.log((alpha - 1.0) / (a ** (1.0 - alpha) - b ** (1.0 - alpha)))
            return -(n * log_norm - alpha * s)

        found = optimize.minimize_scalar(negative_log_likelihood, bounds=(0.0, 4.0), method="bounded",
                                         options={"xatol": 1e-12})
        close("power law %d exponent" % i, case["exponent"], found.x, 1e-7)
        close("power law %d log L" % i, case["log_likelihood"], -found.fun, 1e-10)
        h = 1e-4
        curvature = (negative_log_likelihood(found.x + h) - 2 * negative_log_likelihood(found.x)
                     + negative_log_likelihood(found.x - h)) / (h * h)
        close("power law %d error" % i, case["error"], 1.0 / math.sqrt(curvature), 1e-4)

    for case in data["student"]:
        close("t p-value t=%g dof=%g" % (case["t"], case["dof"]), case["p_value"],
              2.0 * stats.t.sf(case["t"], case["dof"]), 1e-10, 1e-300)
    for case in data["normal_quantile"]:
        close("norm.ppf(%g)" % case["p"], case["z"], stats.norm.ppf(case["p"]), 1e-12)
    for case in data["incomplete_beta"]:
        close("betainc(%g, %g, %g)" % (case["a"], case["b"], case["x"]), case["value"],
              special.betainc(case["a"], case["b"], case["x"]), 1e-11, 1e-300)

    print("compare_with_scipy: %d comparisons, %d mismatches" % (checks, len(failures)))
    for failure in failures:
        print("  MISMATCH " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
