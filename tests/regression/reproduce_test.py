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
3. `report` writes Table I and II with one row per run,
4. and Table II pooled over seeds, whose cells are the runs' pooled fit and the mean of the
   runs' own fits; the comparison figure's numbers hold the paper's samples and the pooled group.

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

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts/reproduce"))
import reproduce as repro  # noqa: E402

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
            plain = [f"{group}/{column}" for group in ("catalog", "timeseries")
                     for column, d in f[group].items()
                     if d.size > 0 and not (d.compression == "gzip" and d.shuffle)]
            if plain:
                failures.append(f"{name}: columns not shuffled and deflated: {plain[:3]}")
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

    # 4. the pooled Table II: one row per preset with two or more runs, its event count the
    # runs' sum, its "seeds" cells the mean(standard error) of the runs' own fits
    pooled = sections[3] if len(sections) > 3 else ""
    rows = [line.split(" | ") for line in pooled.splitlines() if line.startswith("| ci |")]
    per_run = [json.loads((into / f"{name}.json").read_text())["runs"][0] for name in manifest]
    if len(rows) != 1:
        failures.append(f"the pooled Table II has {len(rows)} rows for ci, expected 1")
    else:
        row = rows[0]
        if row[1] != "2" or row[2] != str(sum(m["events"] for m in manifest.values())):
            failures.append(f"pooled ci row: runs {row[1]}, events {row[2]}; expected 2 and "
                            "the runs' sum")
        for key, cell in (("kappa", row[5]), ("epsilon", row[9]), ("gamma", row[13])):
            values = [r[key] for r in per_run if r.get(key) is not None]
            if len(values) < 2:
                expected = "—"
            else:
                mean = sum(values) / len(values)
                sd = (sum((v - mean) ** 2 for v in values) / (len(values) - 1)) ** 0.5
                expected = repro.fmt(mean, sd / len(values) ** 0.5)
            print(f"pooled ci {key}: seeds {cell} (from the per-run reports: {expected})")
            if cell != expected:
                failures.append(f"pooled ci {key}: seeds cell {cell}, expected {expected}")
    # the sample a run is compared with: its own, else the paper's at its sigma_x and rate
    peers = {("D5kFc6", 1e6, 7e-9): "D5kFc6", ("D2kFc6", 1e6, 7e-9): "D5kFc6",
             ("D2kFc7", 1e7, 7e-9): "D5kFc7", ("X", 1e5, 2.4e-9): "D5kSc5", ("ci", 1e5, 8e-9): None}
    for (preset, sigma, rate), expected in peers.items():
        if repro.paper_peer(preset, sigma, rate) != expected:
            failures.append(f"paper_peer({preset}, {sigma}, {rate}) = "
                            f"{repro.paper_peer(preset, sigma, rate)}, expected {expected}")
    # the comparison figure's numbers: the paper's nine samples and the pooled ci group
    report = json.loads((into / "pooled.json").read_text())
    made = repro.exponents_figure(report["pooled"]["groups"], report["runs"], work / "versus")
    numbers = [line.split() for line in made.with_suffix(".txt").read_text().splitlines()
               if not line.startswith("#")]
    if sorted(n[1] for n in numbers if n[0] == "paper") != sorted(repro.PAPER) or \
            [n[1] for n in numbers if n[0] == "gavel_pooled"] != ["ci"] or not made.exists():
        failures.append(f"exponents_vs_paper numbers: {[n[:2] for n in numbers]}")

    for f in failures:
        print("FAIL:", f)
    if not failures:
        print("the driver resumes after kills; reduced files analyse like their run files")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
