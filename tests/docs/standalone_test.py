#!/usr/bin/env python3
"""The repository stands alone: no tracked text file points outside it for a fact, and every
citation of a numbered section of docs/method.md, docs/statistics.md or docs/format.md names a
section heading that exists.

Checked in every tracked text file (binary files, e.g. the HDF5 and PNG results under docs/, are
skipped):
- no path into the sibling folder ../shared (the out-of-tree specification and notes), no
  "method spec", "statistics spec" or "format spec", no "style.md" (the out-of-tree style notes);
- no identifier of the out-of-tree specification's open items ("O1" ... "O22");
- outside docs/, method.md, statistics.md and format.md are named with their folder, docs/;
- "<doc>.md section N", "<doc>.md sections N, M and K", "sections N-M" (also as a Markdown link,
  "[method.md](method.md) section N"), also wrapped over two comment lines, and in
  docs/analysis.md "§N" (its shorthand for sections of statistics.md): N is the number of a
  heading of that document ("## 5. ..." or "### 5.3 ...").

Usage: standalone_test.py SOURCE_DIR     check the tree
       standalone_test.py --self-test    plant each kind of fault in a scratch tree and require
                                         that the check finds it (and passes a clean one)
"""
import bisect
import os
import re
import subprocess
import sys
import tempfile

DOCS = ("method", "statistics", "format")
NUMBER = r"\d+(?:\.\d+)*[a-z]?"
NUMBER_LIST = NUMBER + r"(?:(?:-|–|, | and | to )" + NUMBER + r")*"
CITATION = re.compile(r"\b(" + "|".join(DOCS) + r")\.md(?:\]\([^)\s]*\))?,? (sections?) (" +
                      NUMBER_LIST + r")")
HEADING = re.compile(r"^#{1,6}\s+(" + NUMBER + r")[.\s]", re.M)
SECTION_SIGN = re.compile(r"§(" + NUMBER + r")")
FORBIDDEN = [
    (re.compile(r"(?:\.\./)?\bshared/(?:spec|style|gpu|notes)\b|\.\./shared\b"),
     "a path into ../shared, outside the repository"),
    (re.compile(r"\b(?:method|statistics|format) spec\b", re.I),
     "the out-of-tree specification (cite docs/method.md, docs/statistics.md or docs/format.md)"),
    (re.compile(r"(?<![/\w])style\.md\b"),
     "the out-of-tree style notes (state the rule itself)"),
    (re.compile(r"(?<![-\w])O(?:[1-9]|1\d|2[0-2])\b(?![-\w(])"),
     "an open-item identifier of the out-of-tree specification (cite a section instead)"),
]
BARE_DOC = re.compile(r"(?<![/\w\[-])(?<!\]\()(" + "|".join(DOCS) + r")\.md\b")


def tracked_files(root):
    """Tracked files (git ls-files), or every file outside build folders without git."""
    try:
        out = subprocess.run(["git", "-C", root, "ls-files", "-z"], capture_output=True,
                             check=True).stdout.decode()
        files = [f for f in out.split("\0") if f]
        if files:
            return files
    except (OSError, subprocess.CalledProcessError):
        pass
    files = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if not d.startswith((".", "build"))]
        for name in names:
            files.append(os.path.relpath(os.path.join(folder, name), root))
    return files


def read_text(path):
    with open(path, "rb") as f:
        data = f.read()
    if b"\0" in data[:65536]:
        return None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return None


def headings(root):
    found = {}
    for doc in DOCS:
        path = os.path.join(root, "docs", doc + ".md")
        text = read_text(path) if os.path.isfile(path) else None
        found[doc] = set(HEADING.findall(text)) if text is not None else None
    return found


def joined_lines(text):
    """The text as one line, each line's leading blanks and comment marker (//, ///, ///<, #, *)
    replaced by one space, so that a citation wrapped over two comment lines reads whole; with
    the offset at which each original line starts."""
    joined, starts = [], []
    offset = 0
    for i, line in enumerate(text.splitlines()):
        piece = line if i == 0 else " " + re.sub(r"^\s*(?:///<|//!<|///|//|#|\*)?\s*", "", line)
        starts.append(offset + (0 if i == 0 else 1))
        joined.append(piece)
        offset += len(piece)
    return "".join(joined), starts


def cited_numbers(number_list):
    return [n for n in re.split(r"-|–|, | and | to ", number_list) if n]


def check(root):
    """Returns a list of 'file:line: problem' strings."""
    problems = []
    sections = headings(root)
    for doc, found in sections.items():
        if found is None:
            problems.append(f"docs/{doc}.md: missing")
    for rel in tracked_files(root):
        path = os.path.join(root, rel)
        if not os.path.isfile(path) or rel == "tests/docs/standalone_test.py":
            continue
        text = read_text(path)
        if text is None:
            continue
        in_docs = rel.startswith("docs/")
        for number, line in enumerate(text.splitlines(), 1):
            where = f"{rel}:{number}"
            for pattern, why in FORBIDDEN:
                m = pattern.search(line)
                if m:
                    problems.append(f"{where}: '{m.group(0)}': {why}")
            if not in_docs:
                for m in BARE_DOC.finditer(line):
                    problems.append(f"{where}: '{m.group(0)}' without its folder: write "
                                    f"docs/{m.group(1)}.md")
            if rel == "docs/analysis.md":
                for m in SECTION_SIGN.finditer(line):
                    if sections["statistics"] is not None and m.group(1) not in sections[
                            "statistics"]:
                        problems.append(f"{where}: '{m.group(0)}': docs/statistics.md has no "
                                        f"section {m.group(1)}")
        joined, starts = joined_lines(text)
        for m in CITATION.finditer(joined):
            doc, numbers = m.group(1), m.group(3)
            where = f"{rel}:{bisect.bisect_right(starts, m.start())}"
            for n in cited_numbers(numbers):
                if sections[doc] is not None and n not in sections[doc]:
                    problems.append(f"{where}: '{m.group(0)}': docs/{doc}.md has no section {n}")
    return problems


def self_test():
    """Each planted fault must be found; the clean scratch tree must pass."""
    clean = {
        "docs/method.md": "# M\n\n## 5. Preparation\n\n### 5.3 Inflation\n",
        "docs/statistics.md": "# S\n\n## 1. Exponents\n\n### 1a. Truncated\n",
        "docs/format.md": "# F\n\n## 6. /catalog\n",
        "docs/analysis.md": "As §1a says; see [method.md](method.md) section 5.3.\n",
        "src/a.cpp": "// docs/method.md sections 5 and 5.3; docs/statistics.md section 1a\n"
                     "// wrapped: docs/method.md\n  // section 5.3\n"
                     "// docs/format.md section 6; compiled with -O3; O(dt^2)\n",
    }
    planted = {
        "../shared path": ("src/b.cpp", "// see ../shared/spec/method.md\n"),
        "shared/spec path": ("README.md", "The specification: shared/spec/format.md.\n"),
        "method spec": ("src/b.cpp", "// (method spec 5.4)\n"),
        "open item": ("src/b.cpp", "double a = 0; // lever arm (O19)\n"),
        "style notes": ("src/b.cpp", "// (style.md: one dispatch helper)\n"),
        "bare doc name": ("src/b.cpp", "// statistics.md section 1a\n"),
        "bare doc name in parentheses": ("src/b.cpp", "// (method.md sections 5 and 5.3)\n"),
        "missing section": ("src/b.cpp", "// docs/method.md section 5.4\n"),
        "missing section in a list": ("src/b.cpp", "// docs/method.md sections 5 and 7\n"),
        "missing section in a range": ("src/b.cpp", "// docs/method.md sections 5.3-5.5\n"),
        "missing section, wrapped": ("src/b.cpp", "/// as in docs/statistics.md\n/// section 4.\n"),
        "missing section in docs": ("docs/method-notes.md", "[format.md](format.md) section 9\n"),
        "missing § section": ("docs/analysis.md", "as §2 says\n"),
    }
    failures = []
    with tempfile.TemporaryDirectory() as scratch:
        def write(files):
            for rel, text in files.items():
                path = os.path.join(scratch, rel)
                os.makedirs(os.path.dirname(path), exist_ok=True)
                with open(path, "w", encoding="utf-8") as f:
                    f.write(text)

        def remove(rel):
            os.remove(os.path.join(scratch, rel))

        write(clean)
        found = check(scratch)
        if found:
            failures.append(f"clean tree flagged: {found}")
        for name, (rel, text) in planted.items():
            original = clean.get(rel)
            write({rel: (original or "") + text})
            found = check(scratch)
            if not found:
                failures.append(f"planted fault not found: {name} ({text.strip()!r} in {rel})")
            else:
                print(f"self-test: {name}: found: {found[0]}")
            if original is None:
                remove(rel)
            else:
                write({rel: original})
    return failures


def main():
    if sys.argv[1:] == ["--self-test"]:
        failures = self_test()
        for f in failures:
            print("FAIL", f)
        return 1 if failures else 0
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    problems = check(sys.argv[1])
    for p in problems:
        print(p)
    print(f"{len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
