#!/usr/bin/env python3
"""Reproduce the paper's Tables I and II with gavel: run, reduce, report.

    reproduce.py run    --presets D2kFc5,D2kFc6 --seeds 1 [--budget S] [--chunk S] [--jobs J]
    reproduce.py reduce [--runs DIR] [--into docs/reproduction]
    reproduce.py pack   [--runs DIR] --into DIR   (no h5py needed; then reduce --packed DIR)
    reproduce.py report [--into docs/reproduction]
    reproduce.py all    (run, then reduce, then report)

`run` starts each (preset, seed) that has no run file and resumes each that is not finished,
every gavel invocation bounded by `--chunk` seconds of wall time (`gavel run --max-wall-time`,
which checkpoints and exits with status 75 before the time is up), until the run is finished or
`--budget` seconds have passed. Cut off at any point (a kill, the end of a batch job), it is
started again with the same arguments and goes on from the run files' checkpoints; a run file
cut off during its preparation (no checkpoint yet) is started again from scratch. SIGTERM,
SIGINT or SIGHUP to the driver is passed on to its gavel processes (which checkpoint and stop);
the driver waits for them, writes their ledger entries, starts nothing more and exits with
128 + the signal. Every invocation is appended to `<run>.ledger.jsonl` beside the run file
(start, wall time, exit status, steps, host, card, commit), which is where the wall times of
Table I come from.

`reduce` writes, for every run file, `gavel export --format catalog` (the reduced file that
`gavel analyze` reads like the run) and its analysis JSON into `--into`, and a manifest
(preset, seed, commit, card, steps, wall time, sha256 of the full run file and of the reduced
one). `report` reads only what `reduce` wrote, so anyone can redo the tables and figures from the
committed files: `tables.md` (Table I and II side by side with the paper), `exponents.txt`,
figures by `gavel plot`.

Run files stay outside the repository (default `~/gavel-runs`); the outputs of reduce/report are
what gets committed. Every output is written to a temporary name and renamed when complete.
"""
import argparse
import concurrent.futures
import datetime
import hashlib
import json
import math
import os
import platform
import re
import shutil
import socket
import signal
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXIT_OUT_OF_WALL_TIME = 75  # gavel run: stopped at --max-wall-time with a checkpoint

# The paper's Table I (N, sigma_x [N/m], strain rate [1e-9 /s], phi_0) and Table II (events,
# kappa, epsilon, gamma, each (value, error)); Baro, Pouragha, Wan, Davidsen, arXiv:2105.06375
# (2021). Rows of our own (not in the paper) have None.
PAPER = {
    "D20kSc5": ((19520, 1e5, 2.3, 0.156), (236, (1.49, 0.11), (1.36, 0.04), (1.69, 0.06))),
    "L20kSc5": ((19353, 1e5, 2.3, 0.190), (130, (1.77, 0.17), (1.45, 0.06), (1.85, 0.15))),
    "D5kSc5": ((6374, 1e5, 2.4, 0.159), (788, (1.71, 0.08), (1.33, 0.06), (1.83, 0.04))),
    "L5kSc5": ((5504, 1e5, 2.4, 0.192), (979, (1.60, 0.07), (1.34, 0.05), (1.85, 0.10))),
    "D2kSc5": ((1593, 1e5, 1.3, 0.165), (1684, (1.62, 0.10), (1.32, 0.10), (1.95, 0.05))),
    "D5kSc6": ((6374, 1e6, 2.4, 0.154), (396, (1.41, 0.08), (1.14, 0.11), (1.65, 0.08))),
    "D5kFc5": ((6374, 1e5, 7.0, 0.159), (1215, (1.46, 0.06), (1.36, 0.04), (1.71, 0.05))),
    "D5kFc6": ((6374, 1e6, 7.0, 0.154), (851, (1.32, 0.05), (1.14, 0.06), (1.71, 0.04))),
    "D5kFc7": ((6374, 1e7, 7.0, 0.120), (633, (1.08, 0.03), (1.02, 0.08), (1.48, 0.07))),
}
# The paper's first-quartile fraction of the rescaled interevent times, by size (its Fig. S6).
PAPER_FIRST_QUARTILE = {"~2k": 0.20, "~5k": 0.13, "~20k": 0.08}


def log(message):
    print(f"reproduce: {message}", flush=True)


def now_iso():
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


def sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def write_atomically(path, text):
    path = Path(path)
    tmp = path.with_name(path.name + ".partial")
    tmp.write_text(text)
    os.replace(tmp, path)


def card_name(backend):
    """The device a run used: the GPU's name for cuda, else the CPU model and thread count."""
    if backend == "cuda" and shutil.which("nvidia-smi"):
        out = subprocess.run(["nvidia-smi", "--query-gpu=name", "--format=csv,noheader"],
                             capture_output=True, text=True)
        if out.returncode == 0 and out.stdout.strip():
            return out.stdout.strip().splitlines()[0]
    model = platform.processor() or "cpu"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model} (CPU)"


def run_name(preset, seed):
    return f"{preset}-seed{seed:04d}"


GAVEL = None  # the gavel binary (--gavel): `gavel info` stands in where h5py is not installed


def have_h5py():
    try:
        import h5py  # noqa: F401
        return True
    except ImportError:
        return False


def info_attributes(path):
    """What the run phase needs of a run file (root attributes steps, finished, final_strain_y,
    preset, seed, backend; a resumable checkpoint; the event count), read from `gavel info` for
    a machine without h5py (the GPU machine's Python has none)."""
    rc = subprocess.run([GAVEL, "info", str(path)], capture_output=True, text=True)
    if rc.returncode != 0:
        raise OSError(f"gavel info {path}: {rc.stderr.strip()}")
    text = rc.stdout
    root = {}
    m = re.search(r"preset (\S+), seed (\d+), backend (\S+)", text)
    if m:
        root.update(preset=m.group(1), seed=int(m.group(2)), backend=m.group(3))
    m = re.search(r"summary: steps (\d+), final eps_y (\S+), finished (\d)", text)
    if m:
        root.update(steps=int(m.group(1)), final_strain_y=float(m.group(2)),
                    finished=int(m.group(3)))
    m = re.search(r"catalog: (\d+) avalanches", text)
    events = int(m.group(1)) if m else 0
    checkpoint = re.search(r"^  checkpoint: slot", text, re.M) is not None
    return root, {}, checkpoint, events


def h5_attributes(path):
    """Root and /sample attributes of a run file, and whether it holds a checkpoint."""
    if not have_h5py():
        return info_attributes(path)
    import h5py
    with h5py.File(path, "r") as f:
        root = {k: _plain(v) for k, v in f.attrs.items()}
        sample = {k: _plain(v) for k, v in f["sample"].attrs.items()} if "sample" in f else {}
        checkpoint = "checkpoint" in f and "current" in f["checkpoint"].attrs
        events = int(f["catalog/index"].shape[0]) if "catalog/index" in f else 0
    return root, sample, checkpoint, events


def _plain(value):
    if isinstance(value, bytes):
        return value.decode()
    if hasattr(value, "item"):
        return value.item()
    return value


def file_state(path):
    """'absent', 'unprepared' (no checkpoint: cut off in preparation), 'running' or 'finished'.
    A file with its backup beside it (`<file>.bak`, RunFile::backupPath in host/run/RunFile.hpp:
    its gavel was killed or failed after a checkpoint) is 'running' whether it reads or not:
    `gavel run --resume` restores it from the backup, where a new run would replace it."""
    if not path.exists():
        return "absent"
    if Path(str(path) + ".bak").is_file():
        return "running"
    try:
        root, _, checkpoint, _ = h5_attributes(path)
    except Exception:  # unreadable: a file cut off before its first flush
        return "unprepared"
    if not checkpoint:
        return "unprepared"
    return "finished" if int(root.get("finished", 0)) == 1 else "running"


def gavel_version(gavel):
    out = subprocess.run([gavel, "--version"], capture_output=True, text=True)
    return out.stdout.strip()


# The stop signal the driver received (0: none) and its live gavel processes, to which the
# signal is passed on (see stop_on_signals).
_stop = 0
_children = set()
_children_lock = threading.Lock()


def _pass_on(signum, frame):
    global _stop
    _stop = signum
    with _children_lock:
        children = list(_children)
    for child in children:
        if child.poll() is None:
            child.send_signal(signum)


def stop_on_signals():
    """SIGTERM, SIGINT, SIGHUP: passed on to every running gavel, and no new one is started."""
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, _pass_on)


def run_gavel(cmd, out):
    """cmd's exit status, or None when a stop signal came before it could start. The log's
    `== ` line of the invocation is written only once it starts, so that every such line has
    its ledger entry."""
    with _children_lock:
        if _stop:
            return None
        out.write(f"== {now_iso()} {' '.join(cmd)}\n")
        out.flush()
        child = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)
        _children.add(child)
    if _stop and child.poll() is None:  # the signal came between the check and the start
        child.send_signal(_stop)
    try:
        return child.wait()
    finally:
        with _children_lock:
            _children.discard(child)


def run_one(args, preset, seed, deadline):
    """Runs or resumes one (preset, seed) until it is finished, fails, or the deadline comes."""
    runs = Path(args.runs)
    path = runs / f"{run_name(preset, seed)}.h5"
    ledger = runs / f"{run_name(preset, seed)}.ledger.jsonl"
    card = card_name(args.backend)
    prepare_chunk = args.chunk
    while True:
        if _stop:
            log(f"{path.name}: stopped by signal {_stop}")
            return "stopped"
        state = file_state(path)
        if state == "finished":
            log(f"{path.name}: finished")
            return "finished"
        left = deadline - time.time()
        if left < args.min_chunk:
            log(f"{path.name}: budget spent ({state})")
            return state
        chunk = min(args.chunk, left)
        if state in ("absent", "unprepared"):
            chunk = min(max(chunk, prepare_chunk), left)
            cmd = [args.gavel, "run", preset, "--out", str(path), "--overwrite",
                   "--set", f"run.seed={seed}", "--set", f"run.backend={args.backend}"]
            if args.until_strain:  # the end of the run (--until-strain would be a stop)
                cmd += ["--set", f"loading.until_strain={args.until_strain}"]
            for s in args.set:
                cmd += ["--set", s]
        else:
            cmd = [args.gavel, "run", "--resume", str(path)]
            if args.backend != "default":  # a run carried from another machine moves with it
                cmd += ["--set", f"run.backend={args.backend}"]
            if args.until_strain:
                cmd += ["--set", f"loading.until_strain={args.until_strain}"]
        if args.step_kernel:  # may change on resume: the bits are the same either way
            cmd += ["--set", f"run.step_kernel={args.step_kernel}"]
        cmd += ["--max-wall-time", f"{chunk:.0f}"]
        start = time.time()
        before = _steps(path) if state == "running" else 0
        log(f"{path.name}: {' '.join(cmd[1:])}")
        logfile = runs / f"{run_name(preset, seed)}.log"
        with open(logfile, "a") as out:
            rc = run_gavel(cmd, out)
        if rc is None:
            continue  # not started: the stop is logged at the top of the loop
        wall = time.time() - start
        entry = {"start": datetime.datetime.fromtimestamp(start, datetime.timezone.utc)
                 .strftime("%Y-%m-%dT%H:%M:%SZ"), "wall_s": round(wall, 1), "exit": rc,
                 "command": cmd[1:3], "steps_before": before, "steps_after": _steps(path),
                 "host": socket.gethostname(), "card": card, "gavel": gavel_version(args.gavel)}
        with open(ledger, "a") as f:
            f.write(json.dumps(entry) + "\n")
        if _stop:
            continue
        if rc not in (0, EXIT_OUT_OF_WALL_TIME):
            # a preparation is not checkpointed: one that did not fit in the chunk is started
            # again with twice the time, as long as the budget allows
            text = logfile.read_text()[-2000:]
            if state in ("absent", "unprepared") and "--max-wall-time ran out during" in text \
                    and chunk < deadline - time.time():
                log(f"{path.name}: the preparation needs more than {chunk:.0f} s; again with "
                    f"{2 * chunk:.0f} s")
                prepare_chunk = 2 * chunk
                continue
            log(f"{path.name}: gavel exited {rc} (see {logfile}); not retried")
            return "failed"


def _steps(path):
    try:
        root, _, _, _ = h5_attributes(path)
        return int(root.get("steps", 0))
    except Exception:
        return 0


def command_run(args):
    stop_on_signals()
    Path(args.runs).mkdir(parents=True, exist_ok=True)
    deadline = time.time() + args.budget
    jobs = [(p, s) for p in args.presets for s in args.seeds]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_one, args, p, s, deadline): (p, s) for p, s in jobs}
        states = {futures[f]: f.result() for f in concurrent.futures.as_completed(futures)}
    for (p, s), state in sorted(states.items()):
        log(f"{run_name(p, s)}: {state}")
    if any(v == "failed" for v in states.values()):
        return 1
    return 128 + _stop if _stop else 0


def ledger_totals(ledger):
    wall, cards, hosts, invocations = 0.0, [], [], 0
    if ledger.exists():
        for line in ledger.read_text().splitlines():
            e = json.loads(line)
            wall += e["wall_s"]
            invocations += 1
            if e["card"] not in cards:
                cards.append(e["card"])
            if e.get("gavel") and e["gavel"] not in hosts:
                hosts.append(e["gavel"])
    return wall, cards, hosts, invocations


def command_reduce(args):
    runs, into = Path(args.runs), Path(args.into)
    into.mkdir(parents=True, exist_ok=True)
    manifest_path = into / "manifest.json"
    manifest = json.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    packed = Path(args.packed) if args.packed else None
    for path in sorted((packed or runs).glob("*-seed[0-9][0-9][0-9][0-9].h5")):
        name = path.stem
        reduced = into / f"{name}.h5"
        tmp = into / f"{name}.h5.tmp"
        if packed:  # made by `pack` on another machine: the reduced file and its source's facts
            source = json.loads((packed / f"{name}.source.json").read_text())
            shutil.copyfile(path, tmp)
            ledger = packed / f"{name}.ledger.jsonl"
        else:
            if file_state(path) in ("absent", "unprepared"):
                log(f"{path.name}: not prepared yet, skipped")
                continue
            subprocess.run([args.gavel, "export", str(path), "--format", "catalog", "--out",
                            str(tmp), "--overwrite", "--timeseries-rows",
                            str(args.timeseries_rows)], check=True, stdout=subprocess.DEVNULL)
            source = {"run_file": path.name, "run_file_bytes": path.stat().st_size,
                      "run_file_sha256": sha256(path)}
            ledger = path.with_suffix(".ledger.jsonl")
        os.replace(tmp, reduced)
        analyse(args.gavel, reduced, into / f"{name}.json", [])
        windows = data_windows(reduced)
        if windows:
            (e_lo, e_hi), (k_lo, k_hi) = windows
            analyse(args.gavel, reduced, into / f"{name}.datawindows.json",
                    [f"--energy-window={e_lo:.2f},{e_hi:.2f}",
                     f"--energy-window-high={e_lo:.2f},{e_hi:.2f}",
                     f"--kinetic-window={k_lo:.2f},{k_hi:.2f}",
                     f"--kinetic-window-high={k_lo:.2f},{k_hi:.2f}"])
        root, sample, _, events = h5_attributes(reduced)
        wall, cards, versions, invocations = ledger_totals(ledger)
        manifest[name] = {
            "preset": root.get("preset"), "seed": root.get("seed"),
            "backend": root.get("backend"), "git_commit": root.get("git_commit"),
            "gavel_version": root.get("gavel_version"), "cards": cards,
            "gavel_builds": versions, "invocations": invocations,
            "wall_time_s": round(wall, 1), "steps": root.get("steps"),
            "final_strain_y": root.get("final_strain_y"), "finished": root.get("finished"),
            "events": events, "porosity0": sample.get("porosity0"),
            "target_porosity": _target_porosity(reduced),
            "run_file": source["run_file"], "run_file_bytes": source["run_file_bytes"],
            "run_file_sha256": source["run_file_sha256"],
            "reduced_file": reduced.name, "reduced_sha256": sha256(reduced),
        }
        log(f"{name}: reduced ({events} events, eps_y {root.get('final_strain_y')})")
    write_atomically(manifest_path, json.dumps(manifest, indent=1, sort_keys=True) + "\n")
    return 0


def command_pack(args):
    """For a machine without h5py (the GPU machine): every prepared run file's reduced file
    (`gavel export --format catalog`), its ledger and log, and NAME.source.json (the full run
    file's size and sha256, `gavel info`'s text) into --into; `reduce --packed DIR` on a machine
    with h5py makes the manifest and analysis from them as from the run files themselves."""
    runs, into = Path(args.runs), Path(args.into)
    into.mkdir(parents=True, exist_ok=True)
    for path in sorted(runs.glob("*-seed[0-9][0-9][0-9][0-9].h5")):
        if file_state(path) in ("absent", "unprepared"):
            log(f"{path.name}: not prepared yet, skipped")
            continue
        name = path.stem
        tmp = into / f"{name}.h5.tmp"
        subprocess.run([args.gavel, "export", str(path), "--format", "catalog", "--out", str(tmp),
                        "--overwrite", "--timeseries-rows", str(args.timeseries_rows)],
                       check=True, stdout=subprocess.DEVNULL)
        os.replace(tmp, into / f"{name}.h5")
        for suffix in (".ledger.jsonl", ".log"):
            if path.with_suffix(suffix).exists():
                shutil.copyfile(path.with_suffix(suffix), into / f"{name}{suffix}")
        info = subprocess.run([args.gavel, "info", str(path)], capture_output=True, text=True)
        write_atomically(into / f"{name}.source.json", json.dumps(
            {"run_file": path.name, "run_file_bytes": path.stat().st_size,
             "run_file_sha256": sha256(path), "info": info.stdout}, indent=1) + "\n")
        log(f"{name}: packed")
    return 0


# The paper's window widths in decades (Delta U~: [-13.05, -12.05]; K~: [-11.3, -9.8]) and its
# rescaling exponents (Delta U~ = Delta U / (N^0.5 sigma_x^1.85), K~ = K / sigma_x^1.5).
PAPER_WIDTH = {"energy_drop": 1.0, "kinetic_peak": 1.5}
PAPER_SCALING = {"energy_drop": (0.5, 1.85), "kinetic_peak": (0.0, 1.5)}


def data_windows(reduced):
    """Windows the data support, for runs too short for the paper's: the paper's width in
    decades, starting at the lower edge of the fullest 0.1-decade bin of the rescaled values (the
    completeness point, below which the threshold K_h thins the catalog) and cut at the largest
    value. None when a column has fewer than 10 usable events."""
    import h5py
    import numpy as np
    with h5py.File(reduced, "r") as f:
        n = float(f["sample"].attrs["N"])
        sigma = float(f["sample"].attrs["confining_stress"])
        keep = np.ones(f["catalog/index"].shape[0], dtype=bool)
        if "restart_artefact" in f["catalog"]:
            keep &= f["catalog/restart_artefact"][()] == 0
        columns = {c: f[f"catalog/{c}"][()][keep] for c in PAPER_WIDTH}
    windows = []
    for column, values in columns.items():
        gn, gs = PAPER_SCALING[column]
        values = values[np.isfinite(values) & (values > 0)] / (n ** gn * sigma ** gs)
        if values.size < 10:
            return None
        logs = np.log10(values)
        edges = np.arange(np.floor(logs.min() * 10) / 10, logs.max() + 0.1, 0.1)
        counts, edges = np.histogram(logs, bins=edges)
        lo = edges[int(np.argmax(counts))]
        hi = min(lo + PAPER_WIDTH[column], logs.max() + 0.01)
        windows.append((lo, hi))
    return windows


def _target_porosity(path):
    import h5py
    with h5py.File(path, "r") as f:
        toml = f["config/toml"][()]
    toml = toml.decode() if isinstance(toml, bytes) else str(toml)
    return tomllib.loads(toml).get("sample", {}).get("porosity")


def analyse(gavel, reduced, out, options):
    """gavel analyze on a reduced file or a list of them (JSON); exit 1 (some statistic not
    computed) is expected."""
    tmp = out.with_name(out.name + ".partial")
    files = [str(r) for r in reduced] if isinstance(reduced, list) else [str(reduced)]
    rc = subprocess.run([gavel, "analyze", *files, "--format", "json", "--out", str(tmp),
                         "--overwrite", "--store", "none", *options], capture_output=True,
                        text=True)
    if rc.returncode not in (0, 1):
        raise SystemExit(f"reproduce: gavel analyze {reduced} failed: {rc.stderr.strip()}")
    os.replace(tmp, out)
    return json.loads(out.read_text())


def fmt(value, error=None, digits=2):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "—"
    if error is None or not math.isfinite(error):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f}({round(error * 10 ** digits):d})"


def command_report(args):
    into = Path(args.into)
    manifest = json.loads((into / "manifest.json").read_text())
    lines = ["<!-- written by scripts/reproduce/reproduce.py report; do not edit -->", ""]
    lines += ["## Table I: the samples", "",
              "| run | in paper | N | sigma_x [N/m] | rate [1e-9/s] | phi_0 target | phi_0 paper"
              " | phi_0 reached | steps | eps_y reached | finished | wall time [s] | card | events |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows2 = []
    for name, m in sorted(manifest.items(), key=lambda kv: _order(kv[1]["preset"], kv[0])):
        preset = m["preset"]
        paper = PAPER.get(preset)
        reduced = into / m["reduced_file"]
        root, sample, _, _ = h5_attributes(reduced)
        lines.append(
            f"| {name} | {'yes' if paper else 'no (ours)'} | {sample.get('N', '—')} | "
            f"{sample.get('confining_stress', float('nan')):.0e} | "
            f"{sample.get('strain_rate', float('nan')) * 1e9:.1f} | {m['target_porosity']} | "
            f"{paper[0][3] if paper else '—'} | {fmt(m['porosity0'], digits=4)} | {m['steps']} | "
            f"{fmt(m['final_strain_y'], digits=4)} | {'yes' if m['finished'] else 'no'} | "
            f"{m['wall_time_s']:.0f} | {'; '.join(m['cards'])} | {m['events']} |")
        rows2.append((name, m, paper, json.loads((into / f"{name}.json").read_text())))
    lines += ["", "## Table II: the exponents (the paper's windows and rescaling)", "",
              "Differences are in units of the combined error, (gavel - paper) / sqrt(e_g^2 + e_p^2).",
              "",
              "| run | events | events in kappa window | kappa | paper | diff | epsilon | paper | diff"
              " | gamma | paper | diff | first-quartile fraction | Bi test |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    exponents = ["# run events kappa kappa_err epsilon epsilon_err gamma gamma_err "
                 "paper_kappa paper_kappa_err paper_epsilon paper_epsilon_err paper_gamma "
                 "paper_gamma_err sigma_x"]
    for name, m, paper, report in rows2:
        run = report["runs"][0] if "runs" in report else report
        values = {key: _exponent(run, key) for key in ("kappa", "epsilon", "gamma")}
        cells = [name, str(m["events"]), str(_window_events(run, "kappa"))]
        for i, key in enumerate(("kappa", "epsilon", "gamma")):
            value, error = values[key]
            cells.append(fmt(value, error))
            if paper:
                pv, pe = paper[1][1 + i]
                cells.append(fmt(pv, pe))
                cells.append(_diff(value, error, pv, pe))
            else:
                cells += ["—", "—"]
        cells.append(_first_quartile(run))
        cells.append(_bi(run))
        lines.append("| " + " | ".join(cells) + " |")
        p = [x for i in range(3) for x in (paper[1][1 + i] if paper else (math.nan, math.nan))]
        exponents.append(" ".join(
            [name, str(m["events"])] +
            [f"{x:.6g}" for key in ("kappa", "epsilon", "gamma") for x in values[key]] +
            [f"{x:.6g}" for x in p] + [f"{run_sigma(into / m['reduced_file']):.6g}"]))
    lines += ["", "## Table II over the windows the data support (not the paper's windows)", "",
              "Each run's own windows: the paper's width in decades (1.0 for Delta U~, 1.5 for K~), "
              "from the fullest 0.1-decade bin of its rescaled values on "
              "(`reproduce.py`, `data_windows`). Not comparable one to one with the paper's "
              "values; shown because the paper's windows hold too few events of these runs.", "",
              "| run | Delta U~ window | K~ window | events in kappa window | kappa | epsilon | gamma |",
              "|---|---|---|---|---|---|---|"]
    for name, m, paper, _ in rows2:
        path = into / f"{name}.datawindows.json"
        if not path.exists():
            lines.append(f"| {name} | — | — | — | fewer than 10 events | — | — |")
            continue
        report = json.loads(path.read_text())
        run = report["runs"][0] if "runs" in report else report
        windows = data_windows(into / m["reduced_file"])
        cells = [name, f"[{windows[0][0]:.2f}, {windows[0][1]:.2f}]",
                 f"[{windows[1][0]:.2f}, {windows[1][1]:.2f}]", str(_window_events(run, "kappa"))]
        cells += [fmt(*_exponent(run, key)) for key in ("kappa", "epsilon", "gamma")]
        lines.append("| " + " | ".join(cells) + " |")
    files = [str(into / m["reduced_file"]) for _, m, _, _ in rows2]
    groups, runs = pooled_groups(args.gavel, files, into / "pooled.json")
    lines += pooled_table(groups)
    write_atomically(into / "tables.md", "\n".join(lines) + "\n")
    write_atomically(into / "exponents.txt", "\n".join(exponents) + "\n")
    log(f"wrote {into / 'tables.md'}, {into / 'exponents.txt'} and {into / 'pooled.json'}")
    if args.figures:
        # gavel plot on every reduced file together: the paper's figures for the whole set
        figures = into / "figures"
        done = subprocess.run([args.gavel, "plot", *files, "--out", str(figures)],
                              capture_output=True, text=True)
        write_atomically(into / "figures.log", done.stdout + done.stderr)
        log(f"gavel plot exited {done.returncode}; figures in {figures} (messages in "
            f"{into / 'figures.log'})")
        made = exponents_figure(groups, runs, figures / "exponents_vs_paper")
        log(f"wrote {made} and its numbers, {made.with_suffix('.txt')}")
    return 0


def paper_peer(preset, sigma_x, rate):
    """The paper's sample that a run is compared with: its own preset if the paper has it, else
    the paper's sample at the same sigma_x [N/m] and strain rate [1/s] (None if there is none)."""
    if preset in PAPER:
        return preset
    for name, (table1, _) in PAPER.items():
        if math.isclose(table1[1], sigma_x, rel_tol=1e-6) and \
                math.isclose(table1[2] * 1e-9, rate, rel_tol=1e-6):
            return name
    return None


def pooled_groups(gavel, files, out):
    """`gavel analyze` on all the reduced files together: its pooled groups (the runs of one
    preset, N, sigma_x and strain rate as one catalog, with the spread of the per-run fits),
    and its per-run entries; the report also kept as `out`."""
    report = analyse(gavel, files, out, [])
    return report.get("pooled", {}).get("groups", []), report.get("runs", [])


def pooled_table(groups):
    """Table II pooled over seeds: each group of two or more runs, its pooled fits, the mean and
    standard error of its per-run fits, and the paper's sample at the same sigma_x and rate."""
    lines = ["", "## Table II pooled over seeds (each preset's runs as one catalog)", "",
             "gavel analyze on all the reduced files together (`pooled.json`). pooled: the fit to "
             "the runs' events together (paper's windows and rescaling); seeds: the mean(standard "
             "error) of the runs' own fits. diff: (pooled - paper) / sqrt(e_pooled^2 + "
             "e_paper^2). Presets with one run are in Table II above.", "",
             "| preset | runs | events | compared with | kappa pooled | seeds | paper | diff "
             "| epsilon pooled | seeds | paper | diff | gamma pooled | seeds | paper | diff |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for g in sorted(groups, key=lambda g: _order(g["preset"], g["label"])):
        if len(g["runs"]) < 2:
            continue
        peer = paper_peer(g["preset"], g["confining_stress"], g["strain_rate"])
        cells = [g["preset"], str(len(g["runs"])), str(g["events"]),
                 "—" if peer is None else (peer if peer == g["preset"] else
                                           f"{peer} (N {PAPER[peer][0][0]})")]
        for i, key in enumerate(("kappa", "epsilon", "gamma")):
            value, error = _exponent(g, key)
            spread = (g.get("spread") or {}).get(key)
            cells.append(fmt(value, error))
            cells.append(fmt(spread["mean"], spread["standard_error"]) if spread else "—")
            if peer is None:
                cells += ["—", "—"]
            else:
                pv, pe = PAPER[peer][1][1 + i]
                cells += [fmt(pv, pe), _diff(value, error, pv, pe)]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def exponents_figure(groups, runs, out):
    """kappa, epsilon and gamma against sigma_x: the paper's Table II (its fast series joined by
    a line, its slow samples open), gavel's pooled groups (circles, one colour per N; open for
    loose samples) and single runs (diamonds); the plotted numbers in `<out>.txt` beside `<out>.png`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = ("kappa", "epsilon", "gamma")
    sizes = sorted({int(r["particles"]) for r in runs if r.get("particles")})
    palette = dict(zip(sizes, ("tab:blue", "tab:orange", "tab:green", "tab:purple", "tab:brown")))
    text = ["# what exponents_vs_paper.png shows; value, error per exponent (nan: none)",
            "# source label N sigma_x[N/m] rate[1/s] kappa kappa_err epsilon epsilon_err "
            "gamma gamma_err"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2), sharex=True)

    def put(source, label, n, sigma, rate, values):
        text.append(" ".join([source, label.replace(" ", "_"), str(n), f"{sigma:.6g}",
                              f"{rate:.6g}"] + [f"{x:.6g}" for v in values for x in v]))

    fast = sorted((t1[1], t2) for name, (t1, t2) in PAPER.items() if t1[2] == 7.0)
    for name, (t1, t2) in PAPER.items():
        put("paper", name, t1[0], t1[1], t1[2] * 1e-9, t2[1:])
        if t1[2] != 7.0:
            for ax, (v, e) in zip(axes, t2[1:]):
                ax.errorbar(t1[1] * 0.93, v, yerr=e, fmt="s", mfc="none", color="0.45", ms=5,
                            capsize=2)
    for ax, i in zip(axes, range(3)):
        ax.errorbar([s for s, _ in fast], [t[1 + i][0] for _, t in fast],
                    yerr=[t[1 + i][1] for _, t in fast], fmt="ks-", ms=6, capsize=2, lw=1)
    pooled_files, shown = set(), set()
    for g in groups:
        if len(g["runs"]) < 2 or not g.get("fitted"):
            continue
        pooled_files.update(g["files"])
        values = [_exponent(g, k) for k in keys]
        put("gavel_pooled", g["preset"], g["particles"], g["confining_stress"], g["strain_rate"],
            values)
        shift = 1.07 if g["preset"].startswith("L") else 1.0
        shown.add((int(g["particles"]), "pooled"))
        for ax, (v, e) in zip(axes, values):
            if math.isfinite(v):
                ax.errorbar(g["confining_stress"] * 1.08 * shift, v, yerr=e, fmt="o", ms=7,
                            color=palette.get(int(g["particles"]), "k"), capsize=2,
                            mfc="white" if g["preset"].startswith("L") else None)
    for r in runs:
        if r["file"] in pooled_files or not r.get("confining_stress"):
            continue
        values = [_exponent(r, k) for k in keys]
        put("gavel_run", r["name"], r.get("particles", 0), r["confining_stress"], math.nan, values)
        shown.add((int(r.get("particles", 0)), "run"))
        for ax, (v, e) in zip(axes, values):
            if math.isfinite(v):
                ax.errorbar(r["confining_stress"] * 1.16, v, yerr=e, fmt="D", ms=5,
                            color=palette.get(int(r.get("particles", 0)), "k"), capsize=2)
    handles = [plt.Line2D([], [], color="k", marker="s", label="paper, fast rate (N 6374)"),
               plt.Line2D([], [], color="0.45", marker="s", mfc="none", ls="none",
                          label="paper, slow rate (N 1593 to 19520)")]
    for n in sizes:
        if (n, "pooled") in shown:
            handles.append(plt.Line2D([], [], color=palette[n], marker="o", ls="none",
                                      label=f"gavel N {n}, seeds pooled (open: loose)"))
        if (n, "run") in shown:
            handles.append(plt.Line2D([], [], color=palette[n], marker="D", ls="none", ms=5,
                                      label=f"gavel N {n}, one run"))
    for ax, name in zip(axes, (r"$\kappa$", r"$\varepsilon$", r"$\gamma$")):
        ax.set_xscale("log")
        ax.set_xlabel(r"$\sigma_x$ (N/m)")
        ax.set_ylabel(name)
    axes[0].legend(handles=handles, fontsize=7)
    axes[1].set_title("paper's windows and rescaling; bars: fit errors", fontsize=9)
    fig.tight_layout()
    tmp = out.with_name(out.name + ".partial.png")
    fig.savefig(tmp, dpi=130)
    plt.close(fig)
    os.replace(tmp, out.with_suffix(".png"))
    write_atomically(out.with_suffix(".txt"), "\n".join(text) + "\n")
    return out.with_suffix(".png")


def run_sigma(path):
    _, sample, _, _ = h5_attributes(path)
    return float(sample.get("confining_stress", math.nan))


def _order(preset, name):
    names = list(PAPER) + ["D2kFc5", "D2kFc6", "D2kFc7", "L2kFc5"]
    return (names.index(preset) if preset in names else len(names), name)


def _exponent(run, key):
    value = run.get(key)
    error = run.get(key + "_error")
    if isinstance(value, dict):
        error = value.get("error", error)
        value = value.get("exponent")
    return (float(value) if value is not None else math.nan,
            float(error) if error is not None else math.nan)


def _window_events(run, key):
    """Events inside the fit window of kappa (energy_exponent) or epsilon (kinetic_exponent)."""
    fit = run.get({"kappa": "energy_exponent", "epsilon": "kinetic_exponent"}[key])
    if isinstance(fit, dict) and fit.get("events_in_window") is not None:
        return fit["events_in_window"]
    for error in run.get("errors", []):  # "... holds 2 events; at least 10 are needed"
        message = error.get("message", "") if isinstance(error, dict) else str(error)
        if error.get("statistic") == key and " holds " in message:
            return message.split(" holds ")[1].split(" ")[0]
    return "—"


def _diff(value, error, pv, pe):
    if not (math.isfinite(value) and math.isfinite(error)):
        return "—"
    return f"{(value - pv) / math.hypot(error, pe):+.1f}"


def _first_quartile(run):
    value = run.get("first_quartile_ratio_mean")
    if value is None or not math.isfinite(float(value)):
        return "—"
    return f"{0.25 * float(value):.3f}"


def _bi(run):
    """The Bi test against Poisson: its p-value and whether it rejects at 99.95 %."""
    p = run.get("p_value")
    if p is None or not math.isfinite(float(p)):
        return "—"
    return f"p = {float(p):.2g} ({'rejects' if float(p) < 5e-4 else 'does not reject'})"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("command", choices=["run", "pack", "reduce", "report", "all"])
    parser.add_argument("--gavel", default=str(ROOT / "build/app/gavel"))
    parser.add_argument("--runs", default=str(Path.home() / "gavel-runs"),
                        help="folder of the full run files (outside the repository)")
    parser.add_argument("--into", default=str(ROOT / "docs/reproduction"),
                        help="folder of the reduced files, analysis JSON, manifest, tables")
    parser.add_argument("--presets", default="D2kFc5,D2kFc6,D2kFc7",
                        type=lambda s: [p for p in s.split(",") if p])
    parser.add_argument("--seeds", default="1", type=_seeds)
    parser.add_argument("--backend", default="default")
    parser.add_argument("--until-strain", type=float, default=None,
                        help="stop the runs at this eps_y (default: the preset's, 0.1)")
    parser.add_argument("--set", action="append", default=[],
                        help="extra configuration keys for new runs (key=value)")
    parser.add_argument("--step-kernel", default=None,
                        choices=["auto", "launches", "resident"],
                        help="run.step_kernel for every invocation, new or resumed (the bits do "
                             "not depend on it; the speed does)")
    parser.add_argument("--budget", type=float, default=3600.0,
                        help="seconds of wall time for all runs of this invocation")
    parser.add_argument("--chunk", type=float, default=3600.0,
                        help="seconds of wall time per gavel invocation (--max-wall-time)")
    parser.add_argument("--min-chunk", type=float, default=60.0,
                        help="no invocation is started with less time than this left")
    parser.add_argument("--jobs", type=int, default=1, help="runs side by side")
    parser.add_argument("--no-figures", dest="figures", action="store_false",
                        help="report: no gavel plot")
    parser.add_argument("--timeseries-rows", type=int, default=2000,
                        help="reduce: /timeseries rows kept in a reduced file (every k-th)")
    parser.add_argument("--packed", default=None,
                        help="reduce: a folder made by `pack` (on a machine without h5py) "
                             "instead of --runs")
    args = parser.parse_args()
    global GAVEL
    GAVEL = args.gavel
    if args.command == "pack":
        return command_pack(args)
    if args.command in ("run", "all"):
        rc = command_run(args)
        if args.command == "run" or _stop:
            return rc
    if args.command in ("reduce", "all"):
        command_reduce(args)
        if args.command == "reduce":
            return 0
    return command_report(args)


def _seeds(text):
    seeds = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = part.split("-")
            seeds += list(range(int(lo), int(hi) + 1))
        elif part:
            seeds.append(int(part))
    if not seeds or min(seeds) < 0:
        raise argparse.ArgumentTypeError(f"--seeds {text!r}: expected e.g. 1 or 1-4 or 1,3")
    return seeds


if __name__ == "__main__":
    sys.exit(main())
