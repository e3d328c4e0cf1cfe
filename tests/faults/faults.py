#!/usr/bin/env python3
"""Fault injection on `gavel`: nothing lost, nothing silently wrong.

Every case runs the real program on the small `ci` preset (Serial) and checks what a careful
user would: the exit status, a message naming the problem, which files changed, and that a
resumed run gives the uninterrupted run's catalog, time series, traces and snapshots bit for
bit.

Usage: faults.py GAVEL WORKDIR CASE
  reference   the uninterrupted run the other cases compare with (a CTest fixture)
  outputs     export/analyze never overwrite their input or an existing file; --out a folder;
              export of a state with NaN coordinates; gavel plot on a file with 0 avalanches
  locking     a second writer, --overwrite, --resume, info, export, analyze on a running file
  kills       SIGKILL at 20 seeded times over preparation and loading (8 of them timed from the
              start of loading), each followed by resume; SIGTERM, SIGINT and SIGHUP exit statuses
  disk        a file that cannot grow (RLIMIT_FSIZE, and a small tmpfs where it can be mounted)
              while running and while resuming; then resume with room
  corrupt     damaged checkpoints: garbage, NaN, a broken current slot with a good older one,
              physics keys edited in /config/toml; resume must check before it writes
  backup      the backup beside a running file (<file>.bak): a kill, then the file damaged as a
              kill inside HDF5's metadata writes leaves it, then resume restores it from the
              backup and finishes bitwise; a clean end leaves no backup; a second --resume on a
              running file is refused before it touches anything; gavel info says the file was
              not closed, or names the backup in its error; reproduce.py run (without h5py)
              resumes such a file rather than starting it again
  inputs      --until-strain nan/-1/-0.5; --until-strain as a stop that resume continues;
              an energy residual beyond its bound (contact.friction = 3); SIGTERM while a large
              configuration is parsed; loading.strain_rate = 1e300 with --overwrite
"""
import hashlib
import json
import os
import random
import resource
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

# the run-file comparison of the resume test, one owner for "bitwise the same run"
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "regression"))
from resume_test import groups_equal, snapshot_attributes_equal  # noqa: E402

UNTIL = "0.0008"  # strain of the reference run: about 7 s of loading on ci, 4 avalanches
CHECKPOINT = "0.25"  # output.checkpoint_interval [s]: kills during loading find a checkpoint
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


def gavel_cmd(gavel, *args):
    return [gavel, *args]


def run(cmd, expect=None, **kw):
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    out = (p.stdout + p.stderr).strip()
    print("+", " ".join(str(c) for c in cmd), "->", p.returncode, flush=True)
    if expect is not None and p.returncode != expect:
        print(out)
    return p.returncode, out


def base(gavel, out, *extra):
    return [gavel, "run", "ci", "--set", f"loading.until_strain={UNTIL}", "--set",
            f"output.checkpoint_interval={CHECKPOINT}", "--out", out, "-q", *extra]


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def same_as_reference(work, other, label):
    """The catalog, time series, traces and snapshots of `other` equal the reference run's, bit
    for bit."""
    reference = os.path.join(work, "reference.h5")
    try:
        with h5py.File(reference, "r") as a, h5py.File(other, "r") as b:
            differences = []
            for g in ["catalog", "timeseries", "traces", "snapshots"]:
                differences += groups_equal(a, b, g)
            differences += snapshot_attributes_equal(a, b)
            finished = int(b.attrs.get("finished", 0))
    except OSError as e:
        return check(False, f"{label}: {other} readable ({e})")
    for d in differences[:5]:
        print("   DIFF", d)
    return check(not differences and finished == 1,
                 f"{label}: bitwise the uninterrupted run ({len(differences)} differing datasets, "
                 f"finished {finished})")


def reference_seconds(work):
    with open(os.path.join(work, "reference.seconds")) as f:
        return float(f.read())


# --------------------------------------------------------------------------------------------
def case_reference(gavel, work):
    out = os.path.join(work, "reference.h5")
    for stale in (out, out + ".partial", out + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)
    start = time.monotonic()
    rc, text = run(base(gavel, out), expect=0)
    seconds = time.monotonic() - start
    check(rc == 0, "the reference run finishes")
    with open(os.path.join(work, "reference.seconds"), "w") as f:
        f.write(f"{seconds}\n")
    with h5py.File(out, "r") as f:
        check(len(f["catalog/index"]) >= 2, "the reference run has at least 2 avalanches")
    check(not os.path.exists(out + ".partial"), "no .partial file is left behind")


# --------------------------------------------------------------------------------------------
def case_outputs(gavel, work):
    ref = os.path.join(work, "reference.h5")
    g = os.path.join(work, "outputs.h5")
    shutil.copyfile(ref, g)
    before = digest(g)
    rc, text = run([gavel, "export", g, "--out", g])
    check(rc != 0 and "is the run file" in text and digest(g) == before,
          "export --out <its input> is refused, the run file unchanged")
    rc, text = run([gavel, "analyze", g, "--out", g, "--store", "none"])
    check(rc != 0 and "is one of the run files" in text and digest(g) == before,
          "analyze --out <its input> is refused, the run file unchanged")
    notes = os.path.join(work, "notes.txt")
    with open(notes, "w") as f:
        f.write("precious\n")
    rc, text = run([gavel, "export", g, "--out", notes])
    check(rc != 0 and "--overwrite" in text and open(notes).read() == "precious\n",
          "export over an existing file is refused without --overwrite")
    rc, text = run([gavel, "analyze", g, "--out", notes, "--store", "none"])
    check(rc != 0 and "--overwrite" in text and open(notes).read() == "precious\n",
          "analyze over an existing file is refused without --overwrite")
    rc, text = run([gavel, "export", g, "--out", notes, "--overwrite"])
    check(rc == 0 and open(notes).read().startswith("LAMMPS data file"),
          "export --overwrite replaces it")
    rc, text = run([gavel, "analyze", g, "--out", notes, "--store", "none", "--overwrite"])
    check(rc in (0, 1) and not open(notes).read().startswith("LAMMPS"),
          "analyze --overwrite replaces it")
    # --out a folder: named, and --overwrite is not suggested
    folder = os.path.join(work, "a-folder")
    os.makedirs(folder, exist_ok=True)
    rc, text = run([gavel, "run", "ci", "--out", folder])
    check(rc != 0 and "is a folder" in text and "--overwrite" not in text,
          "run --out <folder> names the folder")
    rc, text = run([gavel, "run", "ci", "--out", folder, "--overwrite"])
    check(rc != 0 and "is a folder" in text and "HDF5" not in text,
          "run --out <folder> --overwrite names the folder, no HDF5 error")
    rc, text = run([gavel, "export", g, "--out", folder])
    check(rc != 0 and "is a folder" in text, "export --out <folder> names the folder")
    # NaN coordinates in the checkpoint: export refuses and writes nothing
    bad = os.path.join(work, "nan.h5")
    shutil.copyfile(ref, bad)
    with h5py.File(bad, "r+") as f:
        for slot in ("slot0", "slot1"):  # both: no older slot to fall back on
            x = f[f"checkpoint/{slot}/x"]
            values = x[()]
            values[3] = np.nan
            x[...] = values
    target = os.path.join(work, "nan.data")
    if os.path.exists(target):
        os.remove(target)
    rc, text = run([gavel, "export", bad, "--out", target])
    check(rc != 0 and ("non-finite" in text or "must be finite" in text) and
          not os.path.exists(target), "export of NaN coordinates is refused, nothing written")
    rc, text = run([gavel, "info", bad])
    check(rc == 0 and "resume with" not in text and "not resumable" in text,
          "info does not offer resume for a checkpoint resume rejects")
    # gavel plot on a valid file with 0 avalanches
    empty = os.path.join(work, "empty.h5")
    shutil.copyfile(ref, empty)
    with h5py.File(empty, "r+") as f:
        for name in f["catalog"]:
            f["catalog"][name].resize((0,))
        f["catalog"].attrs["rows"] = 0
        for name in list(f["traces"]):
            del f["traces"][name]
    figures = os.path.join(work, "empty-figures")
    rc, text = run([gavel, "plot", empty, "--out", figures])
    check(rc != 3 and "Traceback" not in text and "IndexError" not in text and
          "correlations skipped" in text, "plot with 0 avalanches skips the figures that need them")


# --------------------------------------------------------------------------------------------
def wait_for(path, process, seconds=120):
    end = time.monotonic() + seconds
    while time.monotonic() < end and process.poll() is None:
        if os.path.exists(path):
            return True
        time.sleep(0.05)
    return os.path.exists(path)


def case_locking(gavel, work):
    x = os.path.join(work, "locked.h5")
    for stale in (x, x + ".partial", x + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)
    first = subprocess.Popen(base(gavel, x), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    # while it prepares: only the temporary file exists, and it is locked
    check(wait_for(x + ".partial", first), "the run writes under a temporary name first")
    rc, text = run(base(gavel, x, "--overwrite"))
    check(rc != 0 and "in use" in text, "a second run on the same file while preparing is refused")
    rc, text = run([gavel, "run", "--resume", x])
    check(rc != 0 and "being prepared" in text, "--resume while preparing says so")
    # once loading has checkpointed, the file has its name and the run still holds it
    check(wait_for(x, first), "the run file appears at its first checkpoint")
    if first.poll() is None:
        for args, what in [(["run", "--resume", x], "--resume"),
                           (["run", "ci", "--out", x, "--overwrite", "-q"], "--overwrite"),
                           (["analyze", x, "--store", "none"], "analyze"),
                           (["analyze", x, "--store", "run"], "analyze --store run"),
                           (["info", x], "info"),
                           (["export", x, "--out", os.path.join(work, "locked.data")], "export")]:
            rc, text = run([gavel, *args])
            check(rc != 0 and ("in use" in text or "being written" in text),
                  f"{what} on a running file is refused ({text.splitlines()[-1] if text else ''})")
        try:
            with h5py.File(x, "r"):
                opened = True
        except OSError:
            opened = False
        check(not opened, "h5py (HDF5 file locking) cannot open the running file either")
    else:
        check(False, "the first run was still running when the second writers came")
    out, err = first.communicate()
    check(first.returncode == 0, f"the first run finishes (status {first.returncode})")
    same_as_reference(work, x, "the first run after the refused writers")
    rc, text = run([gavel, "info", x])
    check(rc == 0 and "resume with" in text, "info reads the file once the run has ended")
    # a reader holding the file (h5py, HDF5's own shared lock) keeps a writer out
    with h5py.File(x, "r"):
        rc, text = run([gavel, "run", "--resume", x, "-q"])
    check(rc != 0 and "in use" in text, "--resume while h5py has the file open is refused")


# --------------------------------------------------------------------------------------------
def case_kills(gavel, work):
    total = reference_seconds(work)
    rng = random.Random(14)
    # 20 seeded kills. The first 12 at times over the whole run, from the reference run's wall
    # time: preparation (about its first half) and loading. The other 8 once the run file has
    # appeared (loading has begun), after a seeded fraction of what the reference had left then,
    # so that they land in loading even when this machine runs slower or faster than it did for
    # the reference run.
    times = sorted(rng.uniform(0.05, 0.97) * total for _ in range(12))
    fractions = [rng.uniform(0.0, 0.8) for _ in range(8)]
    kills_in_loading = 0
    restarted = False
    for seed in range(len(times) + len(fractions)):
        x = os.path.join(work, f"kill{seed}.h5")
        for stale in (x, x + ".partial", x + ".bak"):
            if os.path.exists(stale):
                os.remove(stale)
        start = time.monotonic()
        p = subprocess.Popen(base(gavel, x), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if seed < len(times):
            delay = times[seed]
        else:
            wait_for(x, p)
            loading_began = time.monotonic() - start
            delay = loading_began + fractions[seed - len(times)] * max(0.0, total - loading_began)
        time.sleep(max(0.0, delay - (time.monotonic() - start)))
        if p.poll() is not None:
            check(p.returncode == 0, f"kill {seed}: ran to its end before {delay:.2f} s")
            same_as_reference(work, x, f"kill {seed}")
            continue
        p.send_signal(signal.SIGKILL)
        p.wait()
        if not os.path.exists(x):
            # stopped during preparation (no checkpoint yet): nothing to resume, said so
            rc, text = run([gavel, "run", "--resume", x])
            check(rc != 0 and "before its first checkpoint" in text,
                  f"kill {seed} at {delay:.2f} s (preparation): resume says there is nothing "
                  "to resume")
            if not restarted:
                # the same command again, over what the killed process left (its .partial):
                # the uninterrupted run, bit for bit
                restarted = True
                rc, text = run(base(gavel, x), expect=0)
                check(rc == 0, f"kill {seed} (preparation): the same command again finishes")
                same_as_reference(work, x, f"kill {seed} (preparation), run again")
            continue
        kills_in_loading += 1
        rc, text = run([gavel, "run", "--resume", x, "-q"], expect=0)
        check(rc == 0, f"kill {seed} at {delay:.2f} s (loading): resume finishes")
        same_as_reference(work, x, f"kill {seed} at {delay:.2f} s")
    check(kills_in_loading >= 5, f"{kills_in_loading} of 20 kills landed in loading")
    # SIGTERM, SIGINT, SIGHUP while loading: a checkpoint, the shell's status, then resume
    for sig, status in [(signal.SIGTERM, 143), (signal.SIGINT, 130), (signal.SIGHUP, 129)]:
        x = os.path.join(work, f"signal{int(sig)}.h5")
        for stale in (x, x + ".partial", x + ".bak"):
            if os.path.exists(stale):
                os.remove(stale)
        p = subprocess.Popen(base(gavel, x), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_for(x, p)
        p.send_signal(sig)
        p.wait()
        check(p.returncode == status or p.returncode == 0,
              f"{sig.name} while loading exits with {status} (got {p.returncode})")
        if p.returncode == status:
            rc, text = run([gavel, "run", "--resume", x, "-q"], expect=0)
        same_as_reference(work, x, f"{sig.name} and resume")


# --------------------------------------------------------------------------------------------
def damage_timeseries(path):
    """Zeros the object header of /timeseries, as a kill inside HDF5's metadata writes can leave
    it (docs/runs.md, "A known failure": the header written, the block it points to not)."""
    with h5py.File(path, "r") as f:
        address = f.id.links.get_info(b"timeseries").u
    with open(path, "r+b") as f:
        f.seek(address)
        f.write(b"\0" * 64)
    try:
        with h5py.File(path, "r") as f:
            f["timeseries"].attrs["rows"]
    except Exception:  # noqa: BLE001 - any failure to read it is the damage wanted
        return
    raise SystemExit(f"faults.py: {path}: /timeseries still readable after the damage")


def case_backup(gavel, work):
    x = os.path.join(work, "backup.h5")
    bak = x + ".bak"
    for stale in (x, x + ".partial", bak):
        if os.path.exists(stale):
            os.remove(stale)
    total = reference_seconds(work)
    p = subprocess.Popen(base(gavel, x), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    check(wait_for(x, p), "the run file appears with the first checkpoint")
    # the backup is written right after the file takes its name
    end = time.monotonic() + 30
    while not os.path.exists(bak) and p.poll() is None and time.monotonic() < end:
        time.sleep(0.02)
    check(os.path.exists(bak), "a running file has its backup beside it")
    rc, text = run([gavel, "run", "--resume", x, "-q"])
    check(rc == 1 and "in use by another process" in text and os.path.exists(bak),
          f"--resume on a running file is refused, the backup left (got {rc})")
    rc, text = run([gavel, "info", x])
    check(rc == 1 and "being written by another process" in text and "did not close" not in text,
          f"gavel info on a running file is refused as without a backup (got {rc}: {text})")
    time.sleep(min(1.0, 0.3 * total))
    running = p.poll() is None
    p.send_signal(signal.SIGKILL)
    p.wait()
    check(running, "the run was still loading when killed")
    check(os.path.exists(bak), "a killed run leaves its backup")
    rc, text = run([gavel, "info", x])
    check(rc == 0 and "did not close it" in text and bak in text and "--resume" in text,
          f"gavel info on the killed run's file says that it was not closed (got {rc}: {text})")
    damage_timeseries(x)
    rc, text = run([gavel, "info", x])
    check(rc == 1 and bak in text and "restores it from there" in text,
          f"gavel info on the damaged file fails and names the backup (got {rc}: {text})")
    with open(bak + ".partial", "wb") as f:  # as a kill during a copy leaves it
        f.write(b"part of a copy")
    rc, text = run([gavel, "run", "--resume", x], expect=0)
    check(rc == 0, f"resume of the damaged file finishes (got {rc})")
    check("restored from" in text and ".bak" in text, "resume says it restored the backup")
    check(not os.path.exists(bak) and not os.path.exists(bak + ".partial"),
          "the finished run leaves no backup")
    same_as_reference(work, x, "damaged file restored from its backup")
    # a clean stop (SIGTERM) leaves no backup either, and --resume then uses the file itself
    for stale in (x, x + ".partial", bak):
        if os.path.exists(stale):
            os.remove(stale)
    p = subprocess.Popen(base(gavel, x), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_for(x, p)
    time.sleep(0.2)
    p.send_signal(signal.SIGTERM)
    p.wait()
    check(p.returncode == 143, f"SIGTERM: status 143 (got {p.returncode})")
    check(os.path.exists(x) and not os.path.exists(bak), "a clean stop leaves no backup")
    rc, text = run([gavel, "run", "--resume", x, "-q"], expect=0)
    check(rc == 0 and "restored" not in text, "its resume uses the file itself")
    rc, text = run([gavel, "info", x])
    check(rc == 0 and "did not close" not in text, "gavel info on a closed file has no warning")
    same_as_reference(work, x, "resumed after SIGTERM")
    check(not os.path.exists(os.path.join(work, "reference.h5.bak")),
          "the uninterrupted reference run left no backup")
    # the reproduction driver (scripts/reproduce/reproduce.py run) on such a file resumes it
    # from the backup: it must not take the unreadable file for one cut off in preparation and
    # start the run again (which would replace the file and remove the backup)
    runs = os.path.join(work, "driver")
    shutil.rmtree(runs, ignore_errors=True)
    os.makedirs(runs)
    y = os.path.join(runs, "ci-seed0001.h5")
    p = subprocess.Popen(base(gavel, y), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_for(y, p)
    end = time.monotonic() + 30
    while not os.path.exists(y + ".bak") and p.poll() is None and time.monotonic() < end:
        time.sleep(0.02)
    running = p.poll() is None
    p.send_signal(signal.SIGKILL)
    p.wait()
    check(running and os.path.exists(y + ".bak"), "the driver's run killed while loading")
    damage_timeseries(y)
    driver = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                          "reproduce", "reproduce.py")
    # without h5py, as on the GPU machine: the driver reads the file with gavel info, which
    # fails on the damaged /timeseries (h5py would read the attributes it needs around it)
    hidden = os.path.join(work, "no-h5py")
    os.makedirs(hidden, exist_ok=True)
    with open(os.path.join(hidden, "h5py.py"), "w") as f:
        f.write('raise ImportError("h5py hidden by faults.py")\n')
    rc, text = run([sys.executable, driver, "run", "--gavel", gavel, "--runs", runs, "--presets",
                    "ci", "--seeds", "1", "--until-strain", UNTIL, "--budget", "600",
                    "--chunk", "600", "--min-chunk", "1"], expect=0,
                   env={**os.environ, "PYTHONPATH": hidden})
    with open(os.path.join(runs, "ci-seed0001.ledger.jsonl")) as f:
        commands = [json.loads(line)["command"] for line in f]
    with open(os.path.join(runs, "ci-seed0001.log")) as f:
        log = f.read()
    check(rc == 0 and commands[:1] == [["run", "--resume"]] and "restored from" in log,
          f"the driver resumes the damaged file from its backup (exit {rc}, invocations "
          f"{commands})")
    same_as_reference(work, y, "the driver's run restored from its backup")


# --------------------------------------------------------------------------------------------
def limited(limit_bytes):
    """A child whose files cannot grow past limit_bytes: write() fails with EFBIG."""
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))
    return apply


# hdf5::File::reserve keeps this much room beyond every write burst (core/Hdf5.cpp,
# kReserveMargin): a file limit below it stops a run at its first write
RESERVE_MARGIN = 1 << 20


def case_disk(gavel, work):
    size = os.path.getsize(os.path.join(work, "reference.h5"))
    # the limits lie the reserve margin plus 0, 50 and 90 % of the reference file beyond the
    # start: the first fails before any checkpoint, the others with one (the compressed file is
    # smaller than the margin, so fractions of its size alone would all fail at the first write)
    for fraction in (0.0, 0.5, 0.9):
        x = os.path.join(work, f"full{int(fraction * 100)}.h5")
        for stale in (x, x + ".partial", x + ".bak"):
            if os.path.exists(stale):
                os.remove(stale)
        limit = RESERVE_MARGIN + int(size * fraction)
        p = subprocess.run(base(gavel, x), capture_output=True, text=True,
                           preexec_fn=limited(limit))
        text = p.stdout + p.stderr
        print(text.strip().splitlines()[-1] if text.strip() else "")
        check(p.returncode == 1, f"a file that cannot grow past {limit} bytes: status 1 "
                                 f"(got {p.returncode}, 139 is the old segfault)")
        check("File too large" in text or "write failed" in text or "cannot" in text,
              "the message names the write failure")
        if os.path.exists(x):
            check("keeps its checkpoint" in text, "the message says the file keeps a checkpoint")
            # resuming with still too little room fails cleanly too
            p = subprocess.run([gavel, "run", "--resume", x, "-q"], capture_output=True,
                               text=True, preexec_fn=limited(os.path.getsize(x) + 4096))
            check(p.returncode in (0, 1), f"resume on a nearly full disk: status 0 or 1 "
                                          f"(got {p.returncode})")
            rc, text = run([gavel, "run", "--resume", x, "-q"], expect=0)
            check(rc == 0, "resume with room finishes")
            same_as_reference(work, x, f"full disk at {fraction} of the file")
        else:
            check("nothing was kept" in text and not os.path.exists(x + ".partial"),
                  "before its first checkpoint: nothing is kept, no temporary file is left")
    # a real full disk where a tmpfs can be mounted (root with CAP_SYS_ADMIN)
    mount = os.path.join(work, "tmpfs")
    os.makedirs(mount, exist_ok=True)
    tmpfs_size = RESERVE_MARGIN + size // 2
    if subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={tmpfs_size}", "tmpfs", mount],
                      capture_output=True).returncode != 0:
        print("note: no tmpfs could be mounted here; the RLIMIT_FSIZE cases above stand for it")
        return
    try:
        x = os.path.join(mount, "full.h5")
        rc, text = run(base(gavel, x))
        check(rc == 1 and "No space left" in text, f"a full tmpfs: status 1 (got {rc}), "
                                                   "'No space left' named")
        if os.path.exists(x):
            keep = os.path.join(work, "from-tmpfs.h5")
            shutil.copyfile(x, keep)
            rc, text = run([gavel, "run", "--resume", keep, "-q"], expect=0)
            same_as_reference(work, keep, "the file of a full tmpfs, resumed elsewhere")
    finally:
        subprocess.run(["umount", mount])


# --------------------------------------------------------------------------------------------
def two_slot_file(gavel, work, name):
    """A run file with two complete checkpoints (slot0 older, slot1 current)."""
    x = os.path.join(work, name)
    for stale in (x, x + ".partial", x + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)
    run(base(gavel, x, "--stop-at-step", "100000"), expect=0)
    # the resume writes one checkpoint, at its stop: a timed one (every 0.25 s) could land on its
    # last chunk and leave both slots at step 150000
    run([gavel, "run", "--resume", x, "-q", "--stop-at-step", "150000", "--set",
         "output.checkpoint_interval=600"], expect=0)
    return x


def slot_names(f):
    current = f["checkpoint"].attrs["current"]
    current = current.decode() if isinstance(current, bytes) else current
    return current, ("slot1" if current == "slot0" else "slot0")


def case_corrupt(gavel, work):
    template = two_slot_file(gavel, work, "two-slots.h5")
    with h5py.File(template, "r") as f:
        current, other = slot_names(f)
        check(f[f"checkpoint/{current}"].attrs["step"] > f[f"checkpoint/{other}"].attrs["step"],
              "the file has two complete checkpoints")

    def damaged(name, damage):
        x = os.path.join(work, name)
        shutil.copyfile(template, x)
        with h5py.File(x, "r+") as f:
            damage(f)
        return x

    def garbage_driver(slot):
        def damage(f):
            d = f[f"checkpoint/{slot}/driver"]
            d[...] = np.random.default_rng(5).integers(-2**62, 2**62, d.shape)
        return damage

    def nan_in(slot, name):
        def damage(f):
            d = f[f"checkpoint/{slot}/{name}"]
            v = d[()]
            v[len(v) // 2] = np.nan
            d[...] = v
        return damage

    # both slots damaged: refused, and nothing was written (the file's bytes are unchanged)
    def both(f):
        garbage_driver(current)(f)
        nan_in(other, "vx")(f)
    x = damaged("both-damaged.h5", both)
    before = digest(x)
    rc, text = run([gavel, "run", "--resume", x])
    check(rc != 0 and "no usable checkpoint" in text and digest(x) == before,
          "garbage in the driver of one slot and NaN in the other: refused, file unchanged")
    with h5py.File(x, "r") as f:
        check(len(f["timeseries/step"][()]) > 0, "/timeseries stays readable")
    rc, text = run([gavel, "info", x])
    check(rc == 0 and "resume with" not in text, "info does not offer to resume it")
    # the current slot damaged, the older one good: resume from it, bit for bit
    for label, damage in [("garbage driver", garbage_driver(current)),
                          ("NaN positions", nan_in(current, "x")),
                          ("incomplete", lambda f: f[f"checkpoint/{current}"].attrs.modify(
                              "complete", 0)),
                          ("missing dataset", lambda f: f[f"checkpoint/{current}"].__delitem__(
                              "tangential_force"))]:
        x = damaged(f"current-{label.replace(' ', '-')}.h5", damage)
        rc, text = run([gavel, "run", "--resume", x], expect=0)
        check(rc == 0 and f"resuming from /checkpoint/{other}" in text,
              f"current slot {label}: resumes from the older complete slot, with a warning")
        same_as_reference(work, x, f"current slot {label}")
    # physics keys edited inside /config/toml: refused, file unchanged
    def edit_friction(f):
        text = f["config/toml"][()].decode()
        lines = [("friction = 3" if line.startswith("friction =") else line)
                 for line in text.splitlines()]
        del f["config/toml"]
        f["config/toml"] = "\n".join(lines) + "\n"
    x = damaged("edited-config.h5", edit_friction)
    before = digest(x)
    rc, text = run([gavel, "run", "--resume", x])
    check(rc != 0 and "contact.friction" in text and digest(x) == before,
          "contact.friction edited in /config/toml: refused, file unchanged")


# --------------------------------------------------------------------------------------------
def case_inputs(gavel, work):
    never = os.path.join(work, "never.h5")
    for value in ["nan", "-1", "-0.5", "0", "inf"]:
        rc, text = run([gavel, "run", "ci", "--out", never, "--until-strain", value])
        check(rc != 0 and "--until-strain" in text and "(0, 1)" in text and
              not os.path.exists(never) and not os.path.exists(never + ".partial"),
              f"--until-strain {value} is refused by name")
    # a configuration that passes validation but fails in loading does not replace a good file
    good = os.path.join(work, "good.h5")
    shutil.copyfile(os.path.join(work, "reference.h5"), good)
    before = digest(good)
    rc, text = run([gavel, "run", "ci", "--out", good, "--overwrite", "-q", "--set",
                    "loading.strain_rate=1e300"])
    check(rc != 0 and digest(good) == before and not os.path.exists(good + ".partial"),
          "a run that fails before its first checkpoint leaves the file it would replace intact")
    # --until-strain is a stop that a resume continues to loading.until_strain (README's promise)
    stop = os.path.join(work, "until.h5")
    for stale in (stop, stop + ".partial", stop + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)
    rc, text = run(base(gavel, stop, "--until-strain", "0.0004"), expect=0)
    with h5py.File(stop, "r") as f:
        stopped_at = float(f.attrs["final_strain_y"])
        check(rc == 0 and int(f.attrs["finished"]) == 0 and 0.0004 <= stopped_at < 0.0005,
              f"--until-strain 0.0004 stops at eps_y {stopped_at:.6f}, not finished")
    rc, text = run([gavel, "run", "--resume", stop, "-q"], expect=0)
    same_as_reference(work, stop, "--until-strain then --resume continues to loading.until_strain")
    # a residual beyond the documented bound is said in the log, the file and gavel info
    loose = os.path.join(work, "friction3.h5")
    for stale in (loose, loose + ".partial", loose + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)
    rc, text = run(base(gavel, loose, "--set", "contact.friction=3"), expect=0)
    check(rc == 0 and "energy balance does not close" in text,
          "contact.friction = 3: the log warns that the energy balance does not close (--quiet)")
    with h5py.File(loose, "r") as f:
        check(int(f.attrs["energy_residual_bound_exceeded"]) == 1 and
              float(f.attrs["energy_residual_max_relative"]) > float(f.attrs["energy_residual_bound"]),
              "the file says so (energy_residual_bound_exceeded = 1)")
    rc, info = run([gavel, "info", loose])
    check(rc == 0 and "energy balance does not close" in info, "gavel info says so")
    with h5py.File(os.path.join(work, "reference.h5"), "r") as f:
        check(int(f.attrs["energy_residual_bound_exceeded"]) == 0,
              "the reference run is within the bound")
    # SIGTERM during preparation (no checkpoint yet): 143, and no file
    early = os.path.join(work, "early.h5")
    for stale in (early, early + ".partial", early + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)
    p = subprocess.Popen(base(gavel, early), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True)
    wait_for(early + ".partial", p)
    time.sleep(0.5)
    preparing = p.poll() is None and not os.path.exists(early)
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate()
    check(not preparing or (p.returncode == 143 and "interrupted during" in err and
                            not os.path.exists(early) and not os.path.exists(early + ".partial")),
          f"SIGTERM during preparation: status 143 (got {p.returncode}), no file left")
    # SIGTERM while a large configuration is read: the process stops (it does not ignore it)
    big = os.path.join(work, "big.toml")
    with open(big, "w") as f:
        f.write('[run]\npreset = "ci"\n[output]\ntraces = [')
        f.write(", ".join(str(i) for i in range(3_000_000)))
        f.write("]\n")
    p = subprocess.Popen([gavel, "run", big, "--out", never], stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    time.sleep(0.3)
    parsing = p.poll() is None
    p.send_signal(signal.SIGTERM)
    try:
        p.wait(timeout=30)
        stopped = p.returncode in (-signal.SIGTERM, 143)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
        stopped = False
    check(not parsing or stopped,
          f"SIGTERM while the configuration is read ends the process (status {p.returncode})")
    for stale in (never, never + ".partial", never + ".bak"):
        if os.path.exists(stale):
            os.remove(stale)


CASES = {"reference": case_reference, "outputs": case_outputs, "locking": case_locking,
         "kills": case_kills, "disk": case_disk, "corrupt": case_corrupt, "inputs": case_inputs,
         "backup": case_backup}


def main():
    gavel, work, case = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    CASES[case](gavel, work)
    print(f"{len(failures)} failure(s)" + "".join(f"\n  {f}" for f in failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
