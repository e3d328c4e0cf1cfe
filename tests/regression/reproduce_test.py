#!/usr/bin/env python3
"""scripts/reproduce/reproduce.py end to end on the ci preset, cut off and started again.

1. `reproduce.py run` for two seeds, each gavel invocation limited to a few seconds
   (--chunk), is stopped with SIGTERM to the driver alone once both runs load (it must pass the
   signal on, wait for its gavel processes to checkpoint, give every invocation its ledger entry
   and exit 143), then killed (SIGKILL of the driver and its gavel processes) part way, and
   started again with the same arguments until both runs are finished; each run's catalog must
   equal, bit for bit, an uninterrupted `gavel run` of that seed.
2. `reduce` writes the reduced files (`gavel export --format catalog`): `gavel analyze` gives
   the same exponents, event counts and interevent statistics on a reduced file as on its run
   file, and the manifest's checksums are those of the files.
3. `report` writes Table I and II with one row per run.

Usage: reproduce_test.py GAVEL WORKDIR
"""
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py

from resume_test import compare

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts/reproduce/reproduce.py"
UNTIL = "0.00175"


def sha256(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def main():
    gavel, work = sys.argv[1], Path(sys.argv[2])
    shutil.rmtree(work, ignore_errors=True)
    runs, into = work / "runs", work / "docs"
    failures = []
    driver = [sys.executable, str(SCRIPT), "run", "--gavel", gavel, "--runs", str(runs),
              "--into", str(into), "--presets", "ci", "--seeds", "1-2", "--jobs", "2",
              "--until-strain", UNTIL, "--chunk", "6", "--min-chunk", "1", "--budget", "600"]

    # 1a. SIGTERM to the driver alone while both runs load
    names = [f"ci-seed{seed:04d}" for seed in (1, 2)]
    process = subprocess.Popen(driver, start_new_session=True)
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline and process.poll() is None and \
            not all((runs / f"{n}.h5").exists() for n in names):
        time.sleep(0.05)
    if process.poll() is not None:
        failures.append("the driver ended before both runs were loading: SIGTERM not tested")
    else:
        process.send_signal(signal.SIGTERM)
        try:
            rc = process.wait(timeout=120)
        except subprocess.TimeoutExpired:
            rc = None
            failures.append("the driver did not exit within 120 s of SIGTERM")
        try:
            os.killpg(process.pid, 0)  # a process of its group is still there
            failures.append("a gavel process outlived the driver's SIGTERM")
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        if rc != 143:
            failures.append(f"the driver exited {rc} after SIGTERM, expected 143")
        stopped = 0
        for n in names:
            started = (runs / f"{n}.log").read_text().count("\n== ")
            started += (runs / f"{n}.log").read_text().startswith("== ")
            ledger = runs / f"{n}.ledger.jsonl"
            entries = [json.loads(line) for line in
                       (ledger.read_text().splitlines() if ledger.exists() else [])]
            print(f"{n}: after SIGTERM {started} invocations started, {len(entries)} in the "
                  f"ledger, the last exited {entries[-1]['exit'] if entries else None}")
            if len(entries) != started:
                failures.append(f"{n}: {started} invocations but {len(entries)} ledger entries")
            stopped += bool(entries) and entries[-1]["exit"] == 143
        if stopped == 0:
            failures.append("no gavel invocation was stopped by the passed-on SIGTERM")

    # 1b. killed part way, 1 s (then 2 s) after the restarted driver's first gavel invocation
    # began (a new "== " line in a run's log: timed from the driver's own progress, not from
    # the wall clock, so that a fast machine does not finish the runs first), then started
    # again until done
    def invocations():
        total = 0
        for n in names:
            log = runs / f"{n}.log"
            text = log.read_text() if log.exists() else ""
            total += text.count("\n== ") + text.startswith("== ")
        return total

    kills = 0
    for attempt in range(2):
        before = invocations()
        process = subprocess.Popen(driver, start_new_session=True)
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline and process.poll() is None and invocations() == before:
            time.sleep(0.05)
        time.sleep(1.0 + attempt)
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            kills += 1
    print(f"driver killed {kills} times", flush=True)
    done = subprocess.run(driver)
    if done.returncode != 0:
        failures.append(f"reproduce.py run exited {done.returncode} after the kills")
    for seed in (1, 2):
        name = f"ci-seed{seed:04d}"
        reference = work / f"straight-{seed}.h5"
        subprocess.run([gavel, "run", "ci", "--out", str(reference), "--overwrite", "-q",
                        "--set", f"loading.until_strain={UNTIL}", "--set", f"run.seed={seed}"],
                       check=True)
        path = runs / f"{name}.h5"
        with h5py.File(path, "r") as f:
            finished = int(f.attrs.get("finished", 0))
        ledger = (runs / f"{name}.ledger.jsonl").read_text().splitlines()
        print(f"{name}: {len(ledger)} gavel invocations, finished = {finished}")
        if finished != 1:
            failures.append(f"{name} is not finished")
        differences, events, _ = compare(reference, path)
        failures += [f"{name}: {d}" for d in differences if d.startswith("/catalog")]
        if events < 2:
            failures.append(f"{name}: {events} events, the test needs at least 2")
    if kills == 0:
        failures.append("the driver finished before it could be killed: the test did not "
                        "exercise a restart")

    # 2. reduce: analysis of the reduced files equals that of the run files
    subprocess.run([sys.executable, str(SCRIPT), "reduce", "--gavel", gavel, "--runs", str(runs),
                    "--into", str(into)], check=True)
    manifest = json.loads((into / "manifest.json").read_text())
    for name, entry in sorted(manifest.items()):
        full, reduced = runs / entry["run_file"], into / entry["reduced_file"]
        if entry["run_file_sha256"] != sha256(full) or entry["reduced_sha256"] != sha256(reduced):
            failures.append(f"{name}: manifest checksums do not match the files")
        with h5py.File(reduced, "r") as f:
            if "checkpoint" in f or "traces" in f or f.attrs["format"] != "gavel-run":
                failures.append(f"{name}: the reduced file holds a checkpoint or traces, or is "
                                "not format gavel-run")
        reports = []
        for source in (full, reduced):
            out = work / f"{source.stem}.analysis.json"
            subprocess.run([gavel, "analyze", str(source), "--format", "json", "--store", "none",
                            "--out", str(out)], capture_output=True)
            reports.append(json.loads(out.read_text())["runs"][0])
        keys = ["events", "kappa", "kappa_error", "epsilon", "gamma", "ks_statistic", "p_value",
                "bi_sign", "first_quartile_ratio_mean", "interevent"]
        differing = [k for k in keys if reports[0].get(k) != reports[1].get(k)]
        print(f"{name}: analysis of run file and reduced file differ in {differing}")
        if differing:
            failures.append(f"{name}: the reduced file's analysis differs in {differing}")

    # 3. report
    subprocess.run([sys.executable, str(SCRIPT), "report", "--gavel", gavel, "--into", str(into),
                    "--no-figures"],
                   check=True)
    sections = (into / "tables.md").read_text().split("\n## ")[1:]
    for name in manifest:
        counts = [section.count(f"| {name} |") for section in sections]
        if counts[:2] != [1, 1]:
            failures.append(f"tables.md does not have {name} once in Table I and once in Table II "
                            f"(counts per section: {counts})")

    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("the driver resumes after kills; reduced files analyse like their run files")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
