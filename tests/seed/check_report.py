#!/usr/bin/python3
"""CI's check of the seed end to end (issue #19): runs `bash examples/seed/reproduce.sh --quick OUT`
and reads what it wrote. Fails (exit 1, naming what) unless
  - OUT/REPORT.md holds the table of the seed's numbers beside ours and the shear test's checks of
    its sample, every number in them finite;
  - the calibration lowered the misfit of what it was fitted to (the shear test's peaks at 100 and
    400 kPa; sigma: the stated uncertainty and the model's own packing scatter, the model the mean
    of 3 packings), every number of it finite;
  - the calibrated soil reproduces what it was fitted to within the uncertainties: |z| <= 2 for
    each peak, z = (ours - seed) / sigma, sigma the stated uncertainty combined with the scatter of
    the 3-packing mean (a 95 % band). The quick calibration fits the mean of 3 packings at every
    design point (reproduce.sh --quick: recalibrate --replicates 3);
  - the shear test is valid: every sample of the hand-picked and the calibrated soil passes the
    test's own checks (soil above the shear plane, solid fraction, overlaps), and where the final
    soil's fails them, the report's verdict and the loop's output both say so;
  - the loop's verdict on the lab tests together is in the report, and the ledger holds both models.
Usage: /usr/bin/python3 tests/seed/check_report.py SOURCE_DIR OUT [DIBBLE]
"""
import csv
import math
import os
import re
import shutil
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


def run_reproduce(src, out, env):
    """Runs reproduce.sh --quick, echoing what it says; returns its lines."""
    p = subprocess.Popen(["bash", os.path.join(src, "examples/seed/reproduce.sh"), "--quick", out], env=env,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    said = []
    for line in p.stdout:
        sys.stdout.write(line)
        said.append(line)
    if p.wait() != 0:
        fail(f"reproduce.sh --quick exited with {p.returncode}")
    return said


def main():
    src, out = sys.argv[1], sys.argv[2]
    shutil.rmtree(out, ignore_errors=True)  # from nothing: runs of an older build are not reused
    env = dict(os.environ)
    if len(sys.argv) > 3:
        env["DIBBLE"] = sys.argv[3]
    said = run_reproduce(src, out, env)
    report = open(os.path.join(out, "REPORT.md")).read()
    tables = [l for l in report.splitlines() if l.startswith("| ")]
    if not any(l.startswith("| model | channel | seed |") for l in tables):
        fail("REPORT.md lacks the planting table (model | channel | seed | ...)")
    if not any(l.startswith("| model | experiment | channel | seed |") for l in tables):
        fail("REPORT.md lacks the lab-test table")
    if not any(l.startswith("| model | normal stress | sample top |") for l in tables):
        fail("REPORT.md lacks the shear test's checks of its sample (sample.csv)")
    for l in tables:
        if re.search(r"\b(nan|inf|n/a)\b", l, re.I):
            fail("a number in REPORT.md is not finite: " + l)
    work = os.path.join(out, "loop")
    lab = "-repose-seed+direct-shear-100kPa+direct-shear-400kPa"
    peaks = ("direct-shear-100kPa", "direct-shear-400kPa")
    hand = overlay(os.path.join(work, "compare-seed-bonded-handpicked" + lab, "overlay.csv"))
    cal = overlay(os.path.join(work, "compare-seed-bonded-shear" + lab, "overlay.csv"))
    # What the calibration was fitted to, before and after: the peaks' chi2 (sigma: the stated
    # uncertainty and the model's packing scatter; the model: the mean of 3 packings).
    chi2 = {}
    for name, ov in (("hand-picked", hand), ("calibrated", cal)):
        chi2[name] = 0.0
        for e in peaks:
            m, y, s = ov[(e, "peak_shear_stress")]
            print(f"{name} {e} peak: ours {y:.5g}, seed {m:.5g} +- {s:.3g} (z = {(y - m) / s:+.2f})")
            if not all(math.isfinite(x) for x in (m, y, s)):
                fail(f"{name} {e}: a number is not finite")
            chi2[name] += ((y - m) / s) ** 2
    print(f"shear peaks' chi2: hand-picked {chi2['hand-picked']:.4g}, calibrated {chi2['calibrated']:.4g}")
    if not chi2["calibrated"] < chi2["hand-picked"]:
        fail(f"the calibration did not lower the shear peaks' chi2 ({chi2['hand-picked']:.4g} -> {chi2['calibrated']:.4g})")
    # The calibrated soil on its targets (the model: the mean of 3 packings, judged with their scatter).
    for e in peaks:
        m, y, sg = cal[(e, "peak_shear_stress")]
        if not abs(y - m) <= 2 * sg:
            fail(f"the calibrated soil misses the seed's peak in {e}: ours {y:.5g}, seed {m:.5g} +- {sg:.3g} (|z| = {abs(y - m) / sg:.2f} > 2)")
    # A shear test whose sample fails its own checks (experiments/shear_test.h: shear_sample) must
    # not be announced as the soil's strength: the verdict says its agreement does not count.
    # (the final model: the calibrated one, or the one a diagnosis proposed after it; not the hand-picked start)
    checks = [l for l in tables if l.rstrip().endswith(("| FAILS |", "| ok |"))]
    for v in ("seed-bonded-handpicked", "seed-bonded-shear"):
        own = [l for l in checks if l.startswith(f"| {v} |")]
        if len(own) != 2:
            fail(f"the report shows {len(own)} checked shear samples of {v}, not one per stress (2)")
        if any(l.rstrip().endswith("| FAILS |") for l in own):
            fail(f"a shear sample of {v} fails the valid test's own checks: " + " / ".join(own))
    fails = any(l.rstrip().endswith("| FAILS |") for l in checks)
    if fails and "The shear test's agreement does not count" not in report:
        fail("the calibrated soil's shear samples fail their checks, and the verdict does not say so")
    if fails and not any(l.startswith("warning: experiment 'direct-shear-") for l in said):
        fail("the shear runs doubt their own result, and the loop (compare, recalibrate) did not say so")
    print("shear test's own checks of its sample: " + ("failed (the report says its agreement does not count)" if fails else "passed"))
    # The peaks and the repose angle ask for different frictions: the loop must have been asked, and answered.
    if not re.search(r"The loop on the lab tests together: (EXPLAINED|PARTIAL|UNEXPLAINED|UNDETERMINED|NOTHING MISSING|NOT CONFIRMED)", report):
        fail("REPORT.md lacks the loop's verdict on the lab tests together")
    with open(os.path.join(out, "ledger", "models.csv")) as f:
        versions = [r["model"] for r in csv.DictReader(f)]
    for v in ("seed-bonded-handpicked", "seed-bonded-shear"):
        if v not in versions:
            fail(f"the ledger lacks model {v} (it has {versions})")
    print("seed quick: OK")


if __name__ == "__main__":
    main()
