"""The estimators of `gavel analyze` (the C++ analysis library, analysis/) on numpy arrays.

Every function takes 1-D sequences of numbers (numpy arrays, lists, pandas Series; converted to
float64) and returns plain dicts of floats, ints and numpy arrays (conditional_average: a
DataFrame). Errors of the estimators (too few events in a window, mismatched lengths, ...) are
raised as gavel.Error, a ValueError, with the C++ message.
"""
import pandas as pd

from . import _gavel


def fit_truncated_power_law(x, xmin, xmax, minimum_events=10):
    """Maximum-likelihood exponent of the truncated power law p(x) ~ x^-alpha on [xmin, xmax],
    the estimator of gavel analyze's exponents (analysis/PowerLawFit): values outside the
    window are ignored. Returns {"exponent": alpha, "error": sigma_alpha (from the curvature of
    the likelihood), "n": events in the window, "xmin", "xmax", "log_likelihood": ln L at alpha,
    "method": "truncated"}."""
    return _gavel.fit_truncated_power_law(x, float(xmin), float(xmax), int(minimum_events))


def fit_power_law(x, xmin, unbiased=False, minimum_events=10):
    """The untruncated estimator alpha = 1 + n / sum ln(x/xmin) on x >= xmin (Clauset et al.;
    unbiased: (n - 1) instead of n). The same keys as fit_truncated_power_law (xmax = inf)."""
    return _gavel.fit_untruncated_power_law(x, float(xmin), bool(unbiased), int(minimum_events))


def truncated_power_law_cdf(x, alpha, xmin, xmax):
    """F(x) of the truncated power law on [xmin, xmax]."""
    return _gavel.truncated_power_law_cdf(float(x), float(alpha), float(xmin), float(xmax))


def truncated_power_law_density(x, alpha, xmin, xmax):
    """p(x | alpha) of the truncated power law on [xmin, xmax] (0 outside)."""
    return _gavel.truncated_power_law_density(float(x), float(alpha), float(xmin), float(xmax))


def conditional_average(x, y, bins_per_decade=10.0, anchor=1.0, lowest=None, highest=None):
    """<y | x> in logarithmic bins of x (edges anchor 10^(k/bins_per_decade); gavel analyze
    uses 10 per decade): the bins covering [lowest, highest], or all positive x when those are
    not given. Returns a DataFrame with one row per bin: lower_edge, upper_edge, centre
    (geometric), count, mean, standard_deviation (n - 1; NaN for one event), standard_error."""
    d = _gavel.conditional_average(x, y, float(bins_per_decade), float(anchor),
                                   None if lowest is None else float(lowest),
                                   None if highest is None else float(highest))
    return pd.DataFrame(d, columns=["lower_edge", "upper_edge", "centre", "count", "mean",
                                    "standard_deviation", "standard_error"])


def thresholds_for_fractions(energy, fractions):
    """The energy thresholds K_th that keep (at least) each fraction of the events."""
    return list(_gavel.thresholds_for_fractions(energy, [float(f) for f in fractions]))


def interevent(onset_strain, energy, threshold=None, fraction=None, minimum_events=10):
    """Interevent strains of the events with energy >= threshold (or of the largest `fraction`
    of them): onset strains sorted, intervals Delta eps, rescaled x = Delta eps / <Delta eps>,
    and the first-quartile fraction f = #{x < ln 4/3}/n with its ratio f/(1/4) (1 for a
    Poisson process). Returns a dict (keys threshold, events_total, events_kept, fraction_kept,
    onset_strain, interval, mean_interval, rescaled, first_quartile_fraction,
    first_quartile_ratio)."""
    if (threshold is None) == (fraction is None):
        raise ValueError("gavel.analysis.interevent: give threshold or fraction (not both)")
    if threshold is None:
        threshold = thresholds_for_fractions(energy, [fraction])[0]
    return _gavel.interevent(onset_strain, energy, float(threshold), int(minimum_events))


def bi_test(times, range="strict", confidences=(0.95, 0.9995), minimum_events=10):
    """The Bi test of the event times against a Poisson process: h values, their KS statistic
    against Uniform(0, 1) with the exact finite-n p-value, the sign ('S' regular, 'Z'
    clustered) and, per confidence, the critical value and whether Poisson is rejected.
    range: "strict" (i = 2 ... N-3) or "available"."""
    return _gavel.bi_test(times, str(range), [float(c) for c in confidences], int(minimum_events))
