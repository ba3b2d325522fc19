#!/usr/bin/python3
"""CI's check of the seed end to end (issue #19): runs `bash examples/seed/reproduce.sh --quick OUT`
and reads what it wrote. Fails (exit 1, naming what) unless
  - OUT/REPORT.md holds the table of the seed's numbers beside ours, every number in it finite;
  - the calibrated soil reproduces the targets it was fitted to (the direct shear test's cohesion and
    friction angle) within two of their stated uncertainties (its verification run, not the surface);
  - the ledger holds the hand-picked and the calibrated model, and the calibrated one's lab-test
    chi-square is below the hand-picked one's.
Usage: /usr/bin/python3 tests/seed/check_report.py SOURCE_DIR OUT [DIBBLE]
"""
import csv
import math
import os
import re
import subprocess
import sys


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def overlay(path):
    with open(path) as f:
        return {(r["experiment"], r["channel"]): (float(r["measured"]), float(r["model"]), float(r["sigma"])) for r in csv.DictReader(f)}


def chi2_of(compare_txt):
    m = re.search(r"chi2 = ([0-9.eE+-]+) over", open(compare_txt).read())
    return float(m.group(1)) if m else math.nan


def main():
    src, out = sys.argv[1], sys.argv[2]
    env = dict(os.environ)
    if len(sys.argv) > 3:
        env["DIBBLE"] = sys.argv[3]
    r = subprocess.run(["bash", os.path.join(src, "examples/seed/reproduce.sh"), "--quick", out], env=env)
    if r.returncode != 0:
        fail(f"reproduce.sh --quick exited with {r.returncode}")
    report = open(os.path.join(out, "REPORT.md")).read()
    tables = [l for l in report.splitlines() if l.startswith("| ")]
    if not any(l.startswith("| model | channel | seed |") for l in tables):
        fail("REPORT.md lacks the planting table (model | channel | seed | ...)")
    if not any(l.startswith("| model | experiment | channel | seed |") for l in tables):
        fail("REPORT.md lacks the lab-test table")
    for l in tables:
        if re.search(r"\b(nan|inf|n/a)\b", l, re.I):
            fail("a number in REPORT.md is not finite: " + l)
    work = os.path.join(out, "loop")
    cal = overlay(os.path.join(work, "recalibrate-seed-bonded-shear", "overlay.csv"))
    for ch in ("cohesion", "friction_angle"):
        m, y, s = cal[("direct-shear-seed", ch)]
        print(f"calibrated {ch}: ours {y:.5g}, seed {m:.5g} +- {s:.3g} (z = {(y - m) / s:+.2f})")
        if not abs(y - m) <= 2 * s:
            fail(f"the calibrated soil's {ch} {y:.5g} is not within 2 x {s:.3g} of its target {m:.5g}")
    before = chi2_of(os.path.join(work, "compare-seed-bonded-handpicked", "compare.txt"))
    after = chi2_of(os.path.join(work, "compare-seed-bonded-shear", "compare.txt"))
    print(f"lab tests chi2: hand-picked {before:.4g}, calibrated {after:.4g}")
    if not after < before:
        fail(f"the calibration did not lower the lab tests' chi2 ({before:.4g} -> {after:.4g})")
    with open(os.path.join(out, "ledger", "models.csv")) as f:
        versions = [r["version"] if "version" in r else list(r.values())[0] for r in csv.DictReader(f)]
    for v in ("seed-bonded-handpicked", "seed-bonded-shear"):
        if v not in versions:
            fail(f"the ledger lacks model {v} (it has {versions})")
    print("seed quick: OK")


if __name__ == "__main__":
    main()
