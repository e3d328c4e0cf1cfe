#!/usr/bin/env python3
"""`gavel run --replicas/--seeds`: an ensemble's run files are the single runs' files.

1. Bad input: each refused with a message that names the option, the value and what was
   expected, before any sample starts.
2. `gavel run ci --seeds 1-3 --jobs 2 --until-strain S1`: every dataset and attribute of each
   sample's file equals that of a single `gavel run ci --set run.seed=K` to S1, bit for bit,
   except the creation time.
3. `--resume DIR --until-strain S2` is stopped by SIGTERM: the running samples get it and
   checkpoint (exit 143, "stopped by signal 15"), the waiting one does not start, and a second
   process on DIR meanwhile is refused (ensemble.lock). It is resumed and its process killed
   (SIGKILL): its children checkpoint and stop on their own; a last `--resume DIR` finishes them.
   Their catalogs, time series, traces and snapshots equal those of single runs straight to S2.
4. `gavel analyze` on the three files reads every sample (the runs listed, the event counts)
   and pools them: one group of three runs holding every event.
5. A sample whose file is corrupt fails, with its seed named, and does not stop the other.
6. Grouped (`--group 3`: three samples in one process, their resident batches in one kernel
   launch; on the OpenMP backend, Serial with --quick): each file's catalog, time series,
   traces, snapshots and sample equal those of the single runs of 2 (separate launches,
   Serial), the group's log says that its launches held more than one batch on average, and
   a SIGTERM, a resume to S2 (equal to the single runs straight to S2 of 3b) and a corrupt
   sample behave as in 3 and 5.

Usage: ensemble_test.py GAVEL WORKDIR [--quick]
  --quick: only 1, a two-sample ensemble to eps_y 1e-4, its files against the single runs, and
  the grouped ensemble's files against them (for the instrumented build)
"""
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

# the loading from S1 to S2 takes some seconds per sample (ci: about 2.5 s per 1e-3 of strain on
# one core), so that the signals below reach samples that run
S1, S2 = "3e-4", "2e-3"


def run(cmd, check=True, **kw):
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=check, **kw)


def running(fragment):
    """Whether a process whose command line contains `fragment` runs (read from /proc: a fresh
    Debian image has no pgrep)."""
    for pid in os.listdir("/proc"):
        if not pid.isdigit() or int(pid) == os.getpid():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                command = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if fragment in command:
            return True
    return False


def samples_running(ens):
    """Waits until the samples of the ensemble in `ens` run (their `gavel run --resume` processes
    are there), then one second more, so that they are past their start."""
    for _ in range(300):
        if running(f"--resume {ens}/"):
            time.sleep(1.0)
            return
        time.sleep(0.05)
    raise RuntimeError(f"no sample of {ens} started within 15 s")


def walk_differences(a, b, name=""):
    """Every attribute and dataset of two HDF5 objects, compared as bytes."""
    out = []
    for k in sorted(set(a.attrs) | set(b.attrs)):
        if k not in a.attrs or k not in b.attrs:
            out.append(f"{name}:{k} missing in one")
        elif np.asarray(a.attrs[k]).tobytes() != np.asarray(b.attrs[k]).tobytes():
            out.append(f"{name}:{k} {a.attrs[k]!r} != {b.attrs[k]!r}")
    if isinstance(a, h5py.Dataset):
        if np.asarray(a[()]).tobytes() != np.asarray(b[()]).tobytes():
            out.append(f"{name} data differ")
        return out
    for k in sorted(set(a) | set(b)):
        if k not in a or k not in b:
            out.append(f"{name}/{k} missing in one")
        else:
            out += walk_differences(a[k], b[k], f"{name}/{k}")
    return out


def groups_differences(x, y):
    out = []
    with h5py.File(x, "r") as a, h5py.File(y, "r") as b:
        for g in ["catalog", "timeseries", "traces", "snapshots", "sample"]:
            out += walk_differences(a[g], b[g], "/" + g)
    return out


def main():
    gavel, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    ens = os.path.join(work, "ens")
    failures = []

    # 1. bad input
    bad = [
        (["run", "ci", "--replicas", "0"], "--replicas = 0"),
        (["run", "ci", "--seeds", "3-1"], "--seeds = '3-1' has the range 3-1 descending"),
        (["run", "ci", "--seeds", "1,2,1"], "lists seed 1 twice"),
        (["run", "ci", "--seeds", "1-x"], "--seeds = '1-x' is not a list of seeds"),
        (["run", "ci", "--replicas", "2", "--seeds", "1-3"], "lists 3 seeds"),
        (["run", "ci", "--seeds", "1-2", "--set", "run.seed=4"], "--seeds and --set run.seed"),
        (["run", "ci", "--jobs", "2"], "--jobs is for ensembles"),
        (["run", "ci", "--replicas", "2", "--stop-at-step", "10"], "--stop-at-step is for single"),
        (["run", "ci", "--replicas", "2", "--set", "loading.strain_rate=-1"], "loading.strain_rate"),
        (["run", "ci", "--replicas", "2", "--group", "0"],
         "--group = 0 is not a number of samples per process; expected 1 to 512"),
        (["run", "ci", "--group", "2"], "--group is for ensembles"),
    ]
    for args, expected in bad:
        r = run([gavel] + args + ["--out", os.path.join(work, "bad")], check=False,
                capture_output=True, text=True)
        message = r.stdout + r.stderr
        if r.returncode == 0 or expected not in message:
            failures.append(f"{args}: exit {r.returncode}, expected a message with {expected!r}, "
                            f"got {message.strip()!r}")
        if os.path.exists(os.path.join(work, "bad", "ci-seed0001.log")):
            failures.append(f"{args}: a sample was started")

    # 2. the ensemble's files are the single runs' files
    quick = "--quick" in sys.argv[3:]
    seeds = (1, 2) if quick else (1, 2, 3)
    first = "1e-4" if quick else S1
    run([gavel, "run", "ci", "--seeds", f"1-{len(seeds)}", "--jobs", "2", "--until-strain", first,
         "--out", ens, "--progress-interval", "2"])
    for seed in seeds:
        single = os.path.join(work, f"single{seed}.h5")
        run([gavel, "run", "ci", "--set", f"run.seed={seed}", "--until-strain", first, "--out",
             single, "--quiet"])
        with h5py.File(single, "r") as a, h5py.File(f"{ens}/ci-seed{seed:04d}.h5", "r") as b:
            d = [x for x in walk_differences(a, b) if not x.startswith(":created ")]
        if d:
            failures.append(f"seed {seed}: the ensemble's file differs from the single run: {d[:5]}")
        else:
            print(f"seed {seed}: identical to the single run (all but :created)")
    r = run([gavel, "run", "ci", "--seeds", "1-3", "--out", ens], check=False,
            capture_output=True, text=True)
    if r.returncode == 0 or "holds an ensemble already" not in r.stderr:
        failures.append(f"a second ensemble in {ens} was not refused: {r.stderr.strip()!r}")
    if quick:
        grouped(gavel, work, seeds, first, failures, quick)
        return finish(failures)

    # 3a. stopped by SIGTERM: the running samples get the signal and checkpoint, the waiting one
    # does not start; a second process on the same ensemble is refused while this one holds it
    p = subprocess.Popen([gavel, "run", "--resume", ens, "--until-strain", S2, "--jobs", "2"],
                         stderr=subprocess.PIPE, text=True)
    samples_running(ens)
    r = run([gavel, "run", "--resume", ens], check=False, capture_output=True, text=True)
    if r.returncode == 0 or "ensemble.lock is in use by another process" not in r.stderr:
        failures.append(f"a second process on a running ensemble: exit {r.returncode}, "
                        f"{r.stderr.strip()!r}")
    else:
        print("a second process on the running ensemble: refused (ensemble.lock is in use)")
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    print(err)
    stopped = [s for s in (1, 2) if f"seed {s}: stopped by signal 15" in err]
    if p.returncode != 128 + signal.SIGTERM or stopped != [1, 2] or \
            "0 done, 0 failed, 3 stopped of 3" not in err or "seed 3:" in err:
        failures.append(f"SIGTERM to the ensemble: exit {p.returncode}, samples stopped by the "
                        f"signal {stopped} (expected [1, 2], seed 3 not started): {err.strip()!r}")
    else:
        print("SIGTERM: exit 143, seeds 1 and 2 stopped by the signal, seed 3 not started")
    for seed in (1, 2):
        with h5py.File(f"{ens}/ci-seed{seed:04d}.h5", "r") as f:
            reached = float(f["timeseries/strain_y"][-1])
        if not float(S1) < reached < float(S2):
            failures.append(f"seed {seed}: after SIGTERM its file ends at eps_y {reached}, expected "
                            f"a checkpoint between {S1} and {S2}")

    # 3b. killed and resumed
    p = subprocess.Popen([gavel, "run", "--resume", ens, "--until-strain", S2, "--jobs", "2",
                          "--quiet"])
    samples_running(ens)
    p.send_signal(signal.SIGKILL)
    p.wait()
    # the children get SIGTERM when their parent dies: they checkpoint and stop
    for _ in range(100):
        if not any(f.endswith(".h5.partial") for f in os.listdir(ens)):
            if not running(f"--resume {ens}/"):
                break
        time.sleep(0.2)
    else:
        failures.append("the children still run 20 s after their parent was killed")
    short = []
    for seed in (1, 2, 3):
        with h5py.File(f"{ens}/ci-seed{seed:04d}.h5", "r") as f:
            if float(f["timeseries/strain_y"][-1]) < float(S2) - 1e-5:
                short.append(seed)
    if not short:
        failures.append("every sample had reached S2 when the ensemble was killed: the kill "
                        "tested nothing")
    r = run([gavel, "run", "--resume", ens, "--jobs", "2", "--progress-interval", "2"],
            capture_output=True, text=True)
    print(r.stderr)
    if "3 done, 0 failed, 0 stopped of 3" not in r.stderr:
        failures.append(f"the resumed ensemble did not report 3 done: {r.stderr.strip()!r}")
    events = {}
    for seed in (1, 3):
        single = os.path.join(work, f"straight{seed}.h5")
        run([gavel, "run", "ci", "--set", f"run.seed={seed}", "--until-strain", S2, "--out",
             single, "--quiet"])
        d = groups_differences(single, f"{ens}/ci-seed{seed:04d}.h5")
        if d:
            failures.append(f"seed {seed}: killed and resumed differs from straight: {d[:5]}")
        else:
            print(f"seed {seed}: killed, resumed and finished = straight to {S2}, bit for bit")
    for seed in (1, 2, 3):
        with h5py.File(f"{ens}/ci-seed{seed:04d}.h5", "r") as f:
            events[seed] = len(f["catalog/index"])
            if abs(float(f["timeseries/strain_y"][-1]) - float(S2)) > 1e-5:
                failures.append(f"seed {seed} ended at eps_y {f['timeseries/strain_y'][-1]}")

    # 4. the analysis reads every sample
    report = os.path.join(work, "analysis.json")
    # (exit status 1: with a few events per run most statistics cannot be computed; the report
    # is written all the same)
    run([gavel, "analyze"] + [f"{ens}/ci-seed{s:04d}.h5" for s in (1, 2, 3)] +
        ["--format", "json", "--out", report], check=False, capture_output=True)
    with open(report) as f:
        analysis = json.load(f)
    runs = analysis["runs"]
    counted = {int(r["file"][-7:-3]): r["catalog_rows"] for r in runs}
    if counted != events:
        failures.append(f"gavel analyze counted {counted}, the files hold {events}")
    else:
        print(f"gavel analyze: {len(runs)} runs, catalog rows {counted}, "
              f"{sum(counted.values())} events in all")
    # the three seeds of one configuration are one pooled group holding every event
    groups = analysis["pooled"]["groups"]
    if len(groups) != 1 or len(groups[0]["runs"]) != 3 or groups[0]["events"] != sum(events.values()):
        failures.append(f"pooled groups {[(g['runs'], g['events']) for g in groups]}, expected one "
                        f"group of the 3 seeds with {sum(events.values())} events")
    else:
        print(f"gavel analyze: pooled group '{groups[0]['label']}': {groups[0]['events']} events")

    # 5. one sample fails, the other goes on
    with open(f"{ens}/ci-seed0002.h5", "wb") as f:
        f.write(b"not a run file")
    r = run([gavel, "run", "--resume", ens, "--until-strain", "2.1e-3", "--jobs", "2"],
            check=False, capture_output=True, text=True)
    print(r.stderr)
    if r.returncode != 1 or "seed 2 (" not in r.stderr or "failed" not in r.stderr:
        failures.append(f"a corrupt sample: exit {r.returncode}, {r.stderr.strip()!r}")
    if "2 done, 1 failed, 0 stopped of 3; failed: seed 2" not in r.stderr:
        failures.append("the other samples did not finish beside the failed one")

    grouped(gavel, work, seeds, first, failures, quick)
    return finish(failures)


def grouped(gavel, work, seeds, first, failures, quick):
    """6. The samples of one process, their batches in one launch (see the module's text)."""
    gens = os.path.join(work, "grouped")
    backend = "serial" if quick else "openmp"
    r = run([gavel, "run", "ci", "--seeds", f"1-{len(seeds)}", "--group", str(len(seeds)),
             "--set", f"run.backend={backend}", "--until-strain", first, "--out", gens],
            check=False, capture_output=True, text=True)
    print(r.stderr)
    if r.returncode != 0 or f"{len(seeds)} to a process (one launch per batch)" not in r.stderr:
        failures.append(f"grouped ensemble: exit {r.returncode}, {r.stderr.strip()!r}")
    for seed in seeds:
        d = groups_differences(os.path.join(work, f"single{seed}.h5"), f"{gens}/ci-seed{seed:04d}.h5")
        if d:
            failures.append(f"grouped seed {seed} ({backend}) differs from the single run: {d[:5]}")
        else:
            print(f"grouped seed {seed} ({backend}): identical to the single run (Serial, "
                  "launches)")
    shared = launches_shared(f"{gens}/ci-seed0001.log")
    if not shared or shared[-1] <= 1.5:
        failures.append(f"the group's launches held {shared} batches each: expected more than 1.5")
    else:
        print(f"grouped: {shared[-1]} batches per launch")
    failures.extend(group_times_differences(f"{gens}/ci-seed0001.log"))
    if quick:
        return
    # SIGTERM reaches every sample of the group, which checkpoint
    p = subprocess.Popen([gavel, "run", "--resume", gens, "--until-strain", S2],
                         stderr=subprocess.PIPE, text=True)
    samples_running(gens)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    print(err)
    stopped = [s for s in seeds if f"seed {s}: stopped by signal 15" in err]
    if p.returncode != 128 + signal.SIGTERM or stopped != list(seeds):
        failures.append(f"SIGTERM to the grouped ensemble: exit {p.returncode}, stopped "
                        f"{stopped}: {err.strip()!r}")
    else:
        print("grouped, SIGTERM: exit 143, every sample stopped by the signal")
    r = run([gavel, "run", "--resume", gens, "--progress-interval", "2"], capture_output=True,
            text=True)
    if "3 done, 0 failed, 0 stopped of 3" not in r.stderr:
        failures.append(f"the resumed grouped ensemble did not report 3 done: {r.stderr.strip()!r}")
    for seed in (1, 3):
        d = groups_differences(os.path.join(work, f"straight{seed}.h5"),
                               f"{gens}/ci-seed{seed:04d}.h5")
        if d:
            failures.append(f"grouped seed {seed}: stopped and resumed differs from straight: {d[:5]}")
        else:
            print(f"grouped seed {seed}: stopped, resumed and finished = straight to {S2}")
    # a corrupt sample fails; the others of its group go on
    with open(f"{gens}/ci-seed0002.h5", "wb") as f:
        f.write(b"not a run file")
    r = run([gavel, "run", "--resume", gens, "--until-strain", "2.1e-3"], check=False,
            capture_output=True, text=True)
    print(r.stderr)
    if r.returncode != 1 or "2 done, 1 failed, 0 stopped of 3; failed: seed 2" not in r.stderr:
        failures.append(f"a corrupt sample in a group: exit {r.returncode}, {r.stderr.strip()!r}")


def launches_shared(log):
    """The batches per group launch of each `gavel run-group` line in a log."""
    out = []
    with open(log) as f:
        for line in f:
            if line.startswith("gavel run-group:") and "per launch)" in line:
                out.append(float(line.rsplit("(", 1)[1].split()[0]))
    return out


def group_times_differences(log):
    """The group process's timing lines (app/Group.cpp) are there and consistent: the seconds
    inside the launches within the span from the first launch to the end of the last, that
    within the group's wall time, and the host work between batches (seven named phases, all
    run under the host lock, as the launches are, so never at the same time) adding up, with
    the launches, to at most the wall time. bench/ensemble/ensemble-gpu.sh reads the span with
    the same pattern."""
    times = phases = None
    with open(log) as f:
        for line in f:
            m = re.search(r"; ([0-9.e+-]+) s of ([0-9.e+-]+) s in the launches, [0-9.e+-]+ ms each, "
                          r"([0-9.e+-]+) s from the first launch to the end of the last$", line.strip())
            if line.startswith("gavel run-group:") and m:
                times = [float(x) for x in m.groups()]
            if line.startswith("gavel run-group: host work between batches [s]: "):
                parts = line.strip().split(": ", 2)[2].split(", ")
                phases = {p.rsplit(" ", 1)[0]: float(p.rsplit(" ", 1)[1]) for p in parts}
    if times is None or phases is None:
        return [f"{log}: no timing lines of the group process (launches {times}, phases {phases})"]
    launches, wall, span = times
    names = ["control up", "control down", "history sync", "records copy", "records processing",
             "observables", "neighbour rebuild"]
    out = []
    if sorted(phases) != sorted(names) or min(phases.values()) < 0:
        out.append(f"{log}: host work phases {phases}, expected the seven of {names}")
    if not (0 < launches <= span * 1.001 and span <= wall * 1.001):
        out.append(f"{log}: launches {launches} s, span {span} s, wall {wall} s: expected "
                   "0 < launches <= span <= wall")
    # (the lines print 4 significant digits: a margin of their rounding)
    if launches + sum(phases.values()) > wall * 1.002 + 1e-3:
        out.append(f"{log}: launches {launches} s + host phases {sum(phases.values())} s exceed the "
                   f"wall time {wall} s (they run one at a time)")
    if not out:
        print(f"grouped: {launches:.3g} s in the launches of a {span:.3g} s span ({wall:.3g} s wall); "
              f"host work {sum(phases.values()):.3g} s")
    return out


def finish(failures):
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("ensemble: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
