#!/usr/bin/env python3
"""`cmake --install BUILD --component python --prefix PREFIX` puts the package gavel in
PREFIX/<site-packages dir>, from which it imports (without the build tree) and fits.

Usage: test_install.py --cmake CMAKE --build BUILD --site-packages RELATIVE_DIR --work DIR
"""
import argparse
import os
import shutil
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cmake", required=True)
    parser.add_argument("--build", required=True)
    parser.add_argument("--site-packages", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    prefix = os.path.join(args.work, "prefix")
    shutil.rmtree(prefix, ignore_errors=True)
    subprocess.run([args.cmake, "--install", args.build, "--component", "python", "--prefix",
                    prefix], check=True)
    site = os.path.join(prefix, args.site_packages)
    env = dict(os.environ, PYTHONPATH=site)
    probe = ("import gavel, gavel.analysis as a; print(gavel.__file__); "
             "print(a.fit_truncated_power_law([1.5, 2.5] * 10, 1.0, 3.0)['n'])")
    result = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                            text=True, cwd=args.work)
    print(result.stdout + result.stderr)
    where, n = (result.stdout.split() + ["", ""])[:2]
    ok = result.returncode == 0 and where.startswith(site + os.sep) and n == "20"
    print(("ok   " if ok else "FAIL ") + f"gavel imported from {where or '(nothing)'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
