#!/usr/bin/env python3
"""What `gavel run` writes besides the physics: progress lines in a log, the time series'
sampling while relaxing, and the storage of the run file's columns.

Usage: output_test.py GAVEL WORKDIR progress|sampling

  progress  `gavel run ci --until-strain 0.0008` with stderr a pipe (not a terminal) and
            --progress-interval 0.2: every status line has the stage, the step, the stage's
            fields, the steps per second and the time left, and they parse; each [loading]
            line's rate is positive and no more than its steps since the previous line over the
            interval allow; the steps, strain and avalanche count never decrease. A
            --progress-interval of 0 is refused with the option and its value named. The run
            file (default sampling) is kept for `sampling`.
  sampling  the same run with output.timeseries_relaxation_interval = 10 (every n_s, as
            before) against the default (100): catalog and traces bit for bit the same, the time
            series the same rows while driving, while halted the rows of each interval plus
            onsets and resumes, the coarser one a subset of the finer one with the same values;
            every column deflate-compressed with shuffle, in chunks of the sizes docs/runs.md
            gives.
"""
import os
import re
import subprocess
import sys

import h5py
import numpy as np

UNTIL = "0.0008"
INTERVAL = 0.2  # --progress-interval [s]
DEFAULT_RELAXATION_ROWS = 100  # output.timeseries_relaxation_interval's default [steps]
CHUNK_ROWS = {"timeseries": 2048, "catalog": 256, "traces": 1024}  # docs/runs.md
DEFLATE_LEVEL = 1
failures = []

CLOCK = r"(?:\d+h\d\dm|\d+m\d\ds|\d+s)"
STATUS = re.compile(r"^\[([^\]]+)\] step (\d+) \| (.+) \| (\d+) steps/s \| left (unknown|" + CLOCK +
                    r")$")
LOADING = re.compile(r"^eps_y (\d+\.\d+) / (\d+\.\d+) \| avalanches (\d+)( \(relaxing\))?$")
SUMMARY = re.compile(r"\((\d+) steps, ([0-9.e+]+) steps/s\)")


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def ci(gavel, out, *extra):
    # --until-strain: a stop before the preset's end (0.005), which the lines must count to
    cmd = [gavel, "run", "ci", "--until-strain", UNTIL, "--out", out, "--overwrite", *extra]
    print("+", " ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        print(p.stdout + p.stderr)
    return p


def case_progress(gavel, work):
    p = subprocess.run([gavel, "run", "ci", "--progress-interval", "0", "--out",
                        os.path.join(work, "never.h5")], capture_output=True, text=True)
    check(p.returncode != 0 and "--progress-interval = 0" in p.stderr and "positive" in p.stderr,
          f"--progress-interval 0 is refused naming the option and value ({p.stderr.strip()!r})")

    p = ci(gavel, os.path.join(work, "default.h5"), "--progress-interval", str(INTERVAL))
    if not check(p.returncode == 0, "the piped run finishes"):
        return
    lines = [line for line in p.stderr.splitlines() if line.startswith("[")]
    bad = [line for line in lines if not STATUS.match(line)]
    check(not bad, f"every status line has step, fields, steps/s and time left ({len(lines)} "
                   f"lines; not parsed: {bad[:3]})")
    loading, unparsed = [], []
    for line in lines:
        m = STATUS.match(line)
        if m and m.group(1) == "loading":
            f = LOADING.match(m.group(3))
            if not f:
                unparsed.append(m.group(3))
            else:
                loading.append((int(m.group(2)), float(f.group(1)), float(f.group(2)),
                                int(f.group(3)), int(m.group(4)), m.group(5)))
    check(not unparsed, f"every [loading] line gives strain and avalanches ({unparsed[:3]})")
    for line in lines[:3] + lines[-2:]:
        print("   ", line)
    if not check(len(loading) >= 3, f"at least 3 [loading] lines at {INTERVAL} s intervals "
                                    f"(got {len(loading)})"):
        return
    steps = [x[0] for x in loading]
    check(all(b > a for a, b in zip(steps, steps[1:])), "the step grows from line to line")
    check(all(b[1] >= a[1] for a, b in zip(loading, loading[1:])), "eps_y never decreases")
    check(all(b[3] >= a[3] for a, b in zip(loading, loading[1:])), "avalanches never decrease")
    check(all(0 <= x[1] <= x[2] == float(UNTIL) for x in loading),
          f"eps_y within [0, {UNTIL}] and the --until-strain stop {UNTIL} as the end on every line")
    check(all(x[4] > 0 for x in loading), "steps/s > 0 on every [loading] line")
    # a line comes at least INTERVAL after the previous one, and its rate is the steps between
    # the two over the time between them: rate <= steps / INTERVAL (the rate is rounded)
    over = [(a[0], b[0], b[4]) for a, b in zip(loading, loading[1:])
            if b[4] > (b[0] - a[0]) / INTERVAL + 0.5]
    check(not over, f"no rate above its steps since the previous line / {INTERVAL} s ({over[:3]})")
    check(any(x[5] != "unknown" for x in loading), "the time left is estimated")
    summary = SUMMARY.search(p.stderr)
    if check(summary is not None, "the run's summary gives its steps and steps/s"):
        total, rate = int(summary.group(1)), float(summary.group(2))
        check(steps[-1] <= total, f"the last line's step {steps[-1]} <= the run's {total}")
        median = float(np.median([x[4] for x in loading]))
        check(rate / 20 < median < rate * 20,
              f"the lines' median rate {median:.0f} steps/s is that of the run ({rate:.0f}) "
              f"within a factor 20")
    with h5py.File(os.path.join(work, "default.h5"), "r") as f:
        check(max(x[3] for x in loading) <= len(f["catalog/index"]),
              "no line counts more avalanches than the catalog holds")


def halted_steps(f):
    ts = f["timeseries"]
    driving = ts["driving"][()]
    return ts["step"][()][driving == 0]


def check_schedule(f, interval, label):
    """While halted, a row at every multiple of `interval` and at onsets and resumes only."""
    catalog = f["catalog"]
    onsets, resumes = catalog["step0"][()], catalog["step_resume"][()]
    halted = set(int(s) for s in halted_steps(f))
    allowed = set(int(s) for s in onsets) | set(int(s) for s in resumes)
    stray = [s for s in halted if s % interval != 0 and s not in allowed]
    check(not stray, f"{label}: halted rows only at multiples of {interval} and at transitions "
                     f"({len(stray)} others, e.g. {stray[:3]})")
    missing = []
    for t0, tr in zip(onsets, resumes):
        first = (int(t0) // interval + 1) * interval
        missing += [s for s in range(first, int(tr), interval) if s not in halted]
    check(not missing, f"{label}: every multiple of {interval} inside each relaxation has its row "
                       f"({len(missing)} missing)")


def check_storage(f, label):
    wrong = []
    for group, rows in CHUNK_ROWS.items():
        def visit(name, d):
            if isinstance(d, h5py.Dataset):
                if (d.compression != "gzip" or d.compression_opts != DEFLATE_LEVEL or
                        not d.shuffle or d.chunks != (rows,)):
                    wrong.append(f"/{group}/{name}: {d.compression} {d.compression_opts} "
                                 f"shuffle {d.shuffle} chunks {d.chunks}")
        f[group].visititems(visit)
    check(not wrong, f"{label}: every column shuffled and deflated at level {DEFLATE_LEVEL}, in "
                     f"chunks of {CHUNK_ROWS} rows ({wrong[:3]})")


def same_datasets(a, b, group):
    differences = []

    def visit(name, x):
        if isinstance(x, h5py.Dataset):
            y = b[group].get(name)
            if y is None or x[()].tobytes() != y[()].tobytes() or x.shape != y.shape:
                differences.append(f"/{group}/{name}")
    a[group].visititems(visit)
    return differences


def case_sampling(gavel, work):
    coarse_file = os.path.join(work, "default.h5")
    if not check(os.path.exists(coarse_file), "run.progress_piped left its run file"):
        return
    fine_file = os.path.join(work, "fine.h5")
    p = ci(gavel, fine_file, "-q", "--set", "output.timeseries_relaxation_interval=10")
    if not check(p.returncode == 0, "the run with output.timeseries_relaxation_interval = 10"):
        return
    with h5py.File(coarse_file, "r") as coarse, h5py.File(fine_file, "r") as fine:
        events = len(coarse["catalog/index"])
        check(events >= 2, f"the runs have avalanches to compare ({events})")
        for group in ["catalog", "traces"]:
            d = same_datasets(coarse, fine, group) + same_datasets(fine, coarse, group)
            check(not d, f"/{group} bit for bit the same under both samplings ({d[:3]})")
        check_schedule(coarse, DEFAULT_RELAXATION_ROWS, "default")
        check_schedule(fine, 10, "every 10 steps")
        cs, fs = coarse["timeseries/step"][()], fine["timeseries/step"][()]
        cd, fd = coarse["timeseries/driving"][()], fine["timeseries/driving"][()]
        check(np.array_equal(cs[cd == 1], fs[fd == 1]), "the same rows while driving")
        common = np.isin(fs, cs)
        check(int(common.sum()) == len(cs), "the coarse rows are a subset of the fine ones")
        d = [name for name in coarse["timeseries"]
             if coarse["timeseries"][name][()].tobytes() !=
             fine["timeseries"][name][()][common].tobytes()]
        check(not d, f"with the same values bit for bit ({d[:3]})")
        print(f"    time-series rows: {len(fs)} (every 10 steps while halted), {len(cs)} "
              f"(every {DEFAULT_RELAXATION_ROWS}); halted {int((fd == 0).sum())} and "
              f"{int((cd == 0).sum())}")
        check(len(cs) < len(fs), "the coarser sampling writes fewer rows")
        check_storage(coarse, "default")


def main():
    gavel, work, case = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    {"progress": case_progress, "sampling": case_sampling}[case](gavel, work)
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")


if __name__ == "__main__":
    main()
