#!/usr/bin/env python3
"""The committed reproduction (docs/reproduction/ and docs/reproduction.md) is what its files give.

docs/reproduction.md says that anyone can redo every number of its tables from the reduced
files committed under docs/reproduction/. This test does so with the gavel under test:
1. every manifest entry's reduced file is there with the manifest's sha256, and every reduced
   file has a manifest entry;
2. each reduced file is analysed again (`gavel analyze`, the paper's windows, and the windows
   that its data support, as `reproduce.py reduce` does): the analyses are the committed ones
   (NAME.json, NAME.datawindows.json), and `reproduce.py report --no-figures` on them writes
   the committed pooled analysis (pooled.json), and tables.md and exponents.txt byte for byte;
3. the rows of docs/reproduction.md's tables (Table I, Table II, Table II over the data's
   windows, the pooled table and the differences from the paper) carry the same numbers as
   tables.md for every run and pooled preset they name.

Usage: reproduction_files_test.py GAVEL REPRODUCTION_DIR REPRODUCTION_MD WORKDIR
"""
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts/reproduce/reproduce.py"
sys.path.insert(0, str(SCRIPT.parent))
import reproduce as repro  # noqa: E402

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)


def same(a, b, path=""):
    """None if two analyses agree, else where they first differ: numbers, also those quoted in
    messages, to 1e-9 relative (a fit that does not converge stops at a residual that a build
    may round in its last digit); the analysed file's path, which names the folder it was
    analysed in, is not compared."""
    if isinstance(a, dict) and isinstance(b, dict):
        keys = (set(a) | set(b)) - {"file", "files"}
        for k in sorted(keys):
            if k not in a or k not in b:
                return f"{path}/{k} only in one"
            where = same(a[k], b[k], f"{path}/{k}")
            if where:
                return where
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} against {len(b)} entries"
        for i, (x, y) in enumerate(zip(a, b)):
            where = same(x, y, f"{path}[{i}]")
            if where:
                return where
        return None
    if isinstance(a, float) and isinstance(b, float):
        return None if close(a, b) else f"{path}: {a!r} against {b!r}"
    if isinstance(a, str) and isinstance(b, str):
        # messages quote numbers (a fit's residual): those to the same tolerance
        ta, tb = NUMBER.split(a), NUMBER.split(b)
        na, nb = NUMBER.findall(a), NUMBER.findall(b)
        if ta == tb and len(na) == len(nb) and all(close(float(x), float(y)) for x, y in zip(na, nb)):
            return None
        return f"{path}: {a!r} against {b!r}"
    return None if a == b else f"{path}: {a!r} against {b!r}"


NUMBER = re.compile(r"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?")


def close(a, b):
    return a == b or (a != a and b != b) or abs(a - b) <= 1e-9 * max(abs(a), abs(b))


def tables(text):
    """Every markdown table of `text`: {header line: [rows as lists of stripped cells]}."""
    out, header, lines = {}, None, text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("|") and i + 1 < len(lines) and lines[i + 1].startswith("|---"):
            header = line
            out[header] = []
        elif line.startswith("|---"):
            continue
        elif line.startswith("|") and header is not None:
            out[header].append([c.strip() for c in line.strip().strip("|").split("|")])
        else:
            header = None
    return out


def table(all_tables, starts):
    found = [rows for header, rows in all_tables.items() if header.startswith(starts)]
    if len(found) != 1:
        raise SystemExit(f"reproduction_files_test: {len(found)} tables start with {starts!r}")
    return found[0]


def label(run):
    """docs/reproduction.md's name of a run: D5kSc5-seed0002 -> D5kSc5 seed 2."""
    preset, seed = run.split("-seed")
    return f"{preset} seed {int(seed)}"


def by_label(rows):
    """Rows keyed by their first cell without a trailing parenthesis ("(the paper's sample)")."""
    return {re.sub(r" \(.*\)$", "", r[0]): r for r in rows}


def main():
    gavel, into, md, work = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), Path(sys.argv[4])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    manifest = json.loads((into / "manifest.json").read_text())

    # 1. the files and their checksums
    reduced = {m["reduced_file"] for m in manifest.values()}
    for name, m in manifest.items():
        path = into / m["reduced_file"]
        check(path.is_file(), f"{name}: {path} missing")
        if path.is_file():
            digest = repro.sha256(path)  # the driver's hashlib digest, which wrote the manifest
            check(digest == m["reduced_sha256"],
                  f"{name}: {path.name} has sha256 {digest}, the manifest {m['reduced_sha256']}")
    for path in sorted(into.glob("*.h5")):
        check(path.name in reduced, f"{path.name} is in {into} but not in manifest.json")
    print(f"reproduction_files_test: {len(manifest)} runs, checksums checked")

    # 2. analysed again, reported again
    shutil.copy(into / "manifest.json", work / "manifest.json")
    for name, m in manifest.items():
        source = into / m["reduced_file"]
        local = work / m["reduced_file"]
        shutil.copy(source, local)
        repro.analyse(gavel, local, work / f"{name}.json", [])
        windows = repro.data_windows(local)
        if windows:
            (e_lo, e_hi), (k_lo, k_hi) = windows
            repro.analyse(gavel, local, work / f"{name}.datawindows.json",
                          [f"--energy-window={e_lo:.2f},{e_hi:.2f}",
                           f"--energy-window-high={e_lo:.2f},{e_hi:.2f}",
                           f"--kinetic-window={k_lo:.2f},{k_hi:.2f}",
                           f"--kinetic-window-high={k_lo:.2f},{k_hi:.2f}"])
        check(bool(windows) == (into / f"{name}.datawindows.json").exists(),
              f"{name}: data windows {'found' if windows else 'not found'} again, committed "
              f"{'with' if (into / f'{name}.datawindows.json').exists() else 'without'} them")
    for name in manifest:
        for kind in (".json", ".datawindows.json"):
            committed, again = into / f"{name}{kind}", work / f"{name}{kind}"
            if committed.exists() and again.exists():
                where = same(json.loads(committed.read_text()), json.loads(again.read_text()))
                check(where is None, f"{committed.name} is not what gavel analyze gives now: {where}")
    done = subprocess.run([sys.executable, str(SCRIPT), "report", "--gavel", gavel, "--into",
                           str(work), "--no-figures"], capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"reproduction_files_test: report failed:\n{done.stdout}{done.stderr}")
    where = same(json.loads((into / "pooled.json").read_text()),
                 json.loads((work / "pooled.json").read_text()))
    check(where is None, f"pooled.json is not what gavel analyze gives now: {where}")
    for written in ("tables.md", "exponents.txt"):
        new, old = (work / written).read_text(), (into / written).read_text()
        if new != old:
            diff = [f"  committed: {a}\n  again:     {b}" for a, b in
                    zip(old.splitlines(), new.splitlines()) if a != b][:5]
            failures.append(f"{written} differs from its files' analysis:\n" + "\n".join(diff))
    print("reproduction_files_test: analysed and reported again")

    # 3. docs/reproduction.md against tables.md
    t = tables((into / "tables.md").read_text())
    d = tables(md.read_text())
    t1 = {r[0]: r for r in table(t, "| run | in paper |")}
    t2 = {r[0]: r for r in table(t, "| run | events | events in kappa window |")}
    tw = {r[0]: r for r in table(t, "| run | Delta U~ window |")}
    tp = {r[0]: r for r in table(t, "| preset | runs | events |")}
    d1 = by_label(table(d, "| run | N | sigma_x"))
    d2 = by_label(table(d, "| run | events | in kappa window |"))
    dw = by_label(table(d, "| run | Delta U~ window |"))
    dp = by_label(table(d, "| preset | events | kappa |"))
    dd = {r[0]: r for r in table(d, "| | events (paper) |")}
    compared = 0
    for run in manifest:
        key = label(run)
        row1, row2 = d1.get(key), d2.get(key)
        check(row1 is not None, f"docs/reproduction.md Table I has no row {key}")
        check(row2 is not None, f"docs/reproduction.md Table II has no row {key}")
        if row1:
            # N, phi_0 reached, events
            want = (t1[run][2], t1[run][7], t1[run][13])
            check((row1[1], row1[5], row1[8]) == want,
                  f"Table I {key}: N, phi_0, events {row1[1]}, {row1[5]}, {row1[8]}; tables.md {want}")
        if row2:
            c = t2[run]
            want = (c[1], c[2], c[3], c[6], c[9], c[12])
            check(tuple(row2[1:7]) == want, f"Table II {key}: {row2[1:7]}; tables.md {list(want)}")
            compared += 1
        if key in dw:
            check(dw[key][1:] == tw[run][1:], f"data windows {key}: {dw[key][1:]}; tables.md {tw[run][1:]}")
        if key in dd:
            c = t2[run]
            want = [c[3], c[6], c[9], f"{c[5]}, {c[8]}, {c[11]}"]
            check(dd[key][3:7] == want, f"against the paper {key}: {dd[key][3:7]}; tables.md {want}")
    for preset, c in tp.items():
        rows = [r for k, r in dp.items() if k == preset]
        check(len(rows) == 1, f"the pooled table has {len(rows)} rows for {preset}")
        if rows:
            want = [c[2], c[4], c[8], c[12]]
            check(rows[0][1:5] == want, f"pooled {preset}: {rows[0][1:5]}; tables.md {want}")
        pooled = [r for k, r in dd.items() if k.startswith(f"{preset} pooled")]
        if pooled:
            want = [c[4], c[8], c[12], f"{c[7]}, {c[11]}, {c[15]}"]
            check(pooled[0][3:7] == want, f"{preset} pooled against the paper: {pooled[0][3:7]}; tables.md {want}")
    # our pooled N = 1593 series against the paper's samples at the same sigma_x and rate
    for row in table(d, "| | kappa | epsilon | gamma | pooled - paper"):
        # (the dense and the loose series are both compared with the paper's dense sample)
        wants = [[c[6], c[10], c[14], f"{c[7]}, {c[11]}, {c[15]}"] for c in tp.values()
                 if c[3].startswith(f"{row[0]} (N ")]
        check(row[1:5] in wants, f"pooled against the paper's {row[0]}: {row[1:5]}; tables.md {wants}")
    print(f"reproduction_files_test: {compared} runs' rows and {len(tp)} pooled presets compared "
          f"with docs/reproduction.md")

    if failures:
        print("reproduction_files_test: FAILED")
        for f in failures:
            print("  " + f)
        return 1
    print("reproduction_files_test: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
