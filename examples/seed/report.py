#!/usr/bin/python3
"""The report of examples/seed/reproduce.sh: OUT/REPORT.md with its PNGs, from what the pipeline
wrote (the Table 4 refit, the loop's compare/recalibrate/diagnose folders, the ledger, the planting
runs' results.h5). It computes nothing the pipeline did not: it reads, tabulates and plots, and
states for every seed number whether ours lies within two standard deviations of it.

Usage: /usr/bin/python3 examples/seed/report.py OUT MEASUREMENTS FINAL_MODEL [--quick]
(FINAL_MODEL: the model version the planting ran with: the calibrated one, or the diagnosis' next
model when it proposed one.)
(Debian's /usr/bin/python3 has h5py and matplotlib from python3-h5py and python3-matplotlib.)
"""
import csv
import glob
import math
import os
import re
import subprocess
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HAND = "seed-bonded-handpicked"
CAL = "seed-bonded-shear"
SEED_FINAL_FLOW = -0.00187  # kg/s, the seed's Fig. 9 after the planter left
LAB = "-repose-seed+direct-shear-seed"  # the report folders' ends (dibble compare --only ...)
PLANT = "-planting-seed"


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def overlay(folder):
    """(experiment, channel) -> (measured, model, sigma) of a compare folder's scalars."""
    out = {}
    path = os.path.join(folder, "overlay.csv")
    if not os.path.exists(path):
        return out
    for r in read_csv(path):
        out[(r["experiment"], r["channel"])] = (float(r["measured"]), float(r["model"]), float(r["sigma"]), r["unit"])
    return out


def model_sets(path):
    """The sets of a model version file (TOML list of 'key=value' strings)."""
    text = open(path).read()
    m = re.search(r"sets\s*=\s*\[(.*?)\]\s*(\n[a-z_]+\s*=|\Z)", text, re.S)
    return re.findall(r"['\"]([^'\"]+=[^'\"]*)['\"]", m.group(1)) if m else []


def model_name(path):
    m = re.search(r'^name\s*=\s*["\']([^"\']*)["\']', open(path).read(), re.M)
    return m.group(1) if m else os.path.basename(path)


def find_run(work, scenario, sets, need="results.h5"):
    """The folder of the model's own run of `scenario`: its command line holds every set and no
    other packing seed (the loop's pool and its beds; the newest when several match), with `need` in it."""
    found = []
    for cmd in glob.glob(os.path.join(work, "runs/cases/*/command.txt")) + glob.glob(os.path.join(work, "beds/cases/*/command.txt")):
        c = open(cmd).read()
        if scenario not in c or "seed=" in c or "--from" in c:
            continue
        # The last value of each key on the command line is the one in force.
        given = dict(m.split("=", 1) for m in re.findall(r"--set (\S+)", c))
        wanted = dict(s.split("=", 1) for s in sets)
        if all(given.get(k) == v for k, v in wanted.items()) and os.path.exists(os.path.join(os.path.dirname(cmd), need)):
            found.append(os.path.dirname(cmd))
    return max(found, key=lambda d: os.path.getmtime(os.path.join(d, need))) if found else None


def sample_checks(work, model_file):
    """The shear test's checks of its consolidated sample (sample.csv of the model's own run:
    experiments/shear_test.h, shear_sample): rows of stress, top, plane, layers above, solid fraction, warnings."""
    d = find_run(work, "calibrate shear", model_sets(model_file), need="sample.csv")
    return read_csv(os.path.join(d, "sample.csv")) if d else []


def fmt(x, unit=""):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    x = x + 0.0  # no "-0"
    a = abs(x)
    s = f"{x:.4g}" if (a == 0 or 1e-3 <= a < 1e5) else f"{x:.3e}"
    return s + (" " + unit if unit else "")


def verdict(measured, model, sigma):
    z = (model - measured) / sigma
    return z, ("agrees (within 2 sigma)" if abs(z) <= 2 else "differs")


def series(f, name, column):
    cols = f["series/" + name].attrs["columns"]
    cols = (cols.decode() if isinstance(cols, bytes) else cols).split(";")
    data = f["series/" + name + "/data"][:]
    k = [i for i, c in enumerate(cols) if c == column or c.split(" [")[0] == column]
    return data[:, 0], (data[:, k[0]] if k else None)


def events(f):
    if "series/events" not in f:
        return {}
    cols = f["series/events"].attrs["columns"]
    cols = (cols.decode() if isinstance(cols, bytes) else cols).split(";")
    names = dict((int(m.group(1)), m.group(2).strip()) for m in re.finditer(r"(\d+) ([a-z ]+)", cols[1]))
    out = {}
    for row in f["series/events/data"][:]:
        out.setdefault(names.get(int(row[1]), "?"), row[0])
    return out


def plot_flow(runs, png):
    """The interface mass flow of each planting run with cup 0's phases, and the seed's final level."""
    fig, ax = plt.subplots(figsize=(9, 4))
    for label, d in runs:
        with h5py.File(os.path.join(d, "results.h5"), "r") as f:
            t, q = series(f, "interface_flow", "flow")
            ev = events(f)
        ax.plot(t, q, label=label, lw=1)
        for name, te in ev.items():
            ax.axvline(te, color="0.7", lw=0.7, ls=":")
            ax.text(te, 0.98, " " + name, rotation=90, fontsize=7, va="top", color="0.4", transform=ax.get_xaxis_transform())
    ax.axhline(SEED_FINAL_FLOW, color="k", ls="--", lw=1, label="seed, Fig. 9: final -0.00187 kg/s")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("interface mass flow [kg/s] (+ up)")
    ax.set_title("Mass flow through the soil surface over the hole (the seed's Fig. 9)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def table(rows, header):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quick = "--quick" in sys.argv
    out, meas, final_file = args[0], args[1], args[2]
    final = model_name(final_file)
    work = os.path.join(out, "loop")
    md = []
    md.append("# The seed end to end" + (" (quick variant)" if quick else ""))
    md.append("")
    md.append(f"Written by `examples/seed/report.py` from `{out}` (`bash examples/seed/reproduce.sh"
              + (" --quick" if quick else "") + f"`), measurements `{meas}`. "
              "Zeng et al. 2021 is \"the seed\"; its numbers are beside ours with the difference in standard "
              "deviations (z = (ours - seed) / sigma, sigma the measurement file's uncertainty: the seed states none; "
              "the file says why each was chosen). How the seed's open choices were made: `examples/seed/README.md`.")
    if quick:
        md.append("")
        md.append("**Quick variant**: cheaper tests (the shear test at two stresses, half the repose soil, the short "
                  "planting run of `examples/planting_test.toml`, 10 mm particles), 3 packings per design point. These "
                  "numbers show that the pipeline runs end to end; they are not the comparison with the seed (the "
                  "full run's are in docs/seed.md).")

    # 1. Table 4/5 refit.
    md.append("\n## 1. The seed's Table 4 refit\n")
    log = open(os.path.join(out, "table4.log")).read() if os.path.exists(os.path.join(out, "table4.log")) else ""
    keep = [l for l in log.splitlines() if re.search(r"R2|R\^2|target|largest|optimum|predicted|Lack of fit|Pure error", l)]
    md.append("The seed's 29 runs refitted with its own model (`calibrate fit --model seed-cubic`, Table 5's terms):\n")
    md.append("```\n" + "\n".join(keep[:14]) + "\n```")
    fit_dir = os.path.join(out, "table4")
    if os.path.exists(os.path.join(fit_dir, "fit.csv")):
        subprocess.run(["/usr/bin/python3", "examples/plot_response_surface.py", fit_dir, "AB,AD,BC,CD"], check=False,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if os.path.exists(os.path.join(fit_dir, "surfaces.png")):
            md.append("\n![the refitted surfaces](table4/surfaces.png)")
    md.append("\nFinding: the seed's measured 36.23 deg lies above everything its own surface reaches inside its factor "
              "box: no combination of its four factors gives it, so the calibration below asks the loop which other "
              "parameter or effect would.")

    # 2. Calibration of the bonds.
    md.append("\n## 2. The soil calibrated at 3 mm\n")
    rows = []
    for name, folder in [(HAND, f"compare-{HAND}{LAB}"), (CAL, f"compare-{CAL}{LAB}")] + ([(final, f"compare-{final}{LAB}")] if final != CAL else []):
        ov = overlay(os.path.join(work, folder))
        for (e, ch), (m, y, s, unit) in sorted(ov.items()):
            if e == "planting-seed":
                continue
            z, v = verdict(m, y, s)
            rows.append([name, e, ch, fmt(m, unit), fmt(s, unit), fmt(y, unit), f"{z:+.2f}", v])
    if rows:
        md.append(table(rows, ["model", "experiment", "channel", "seed", "sigma", "ours", "z", "verdict"]))
    iv = os.path.join(work, f"recalibrate-{CAL}", "intervals.csv")
    if os.path.exists(iv):
        md.append("\nFitted to the direct shear test (`dibble recalibrate`, quadratic surfaces over the design, 95 % "
                  "profile-likelihood intervals; \"open\" where an end reaches the searched range):\n")
        md.append(table([[r["key"], fmt(float(r["value"])), fmt(float(r["lower"])) + (" (open)" if r["lower_open"] == "1" else ""),
                          fmt(float(r["upper"])) + (" (open)" if r["upper_open"] == "1" else "")] for r in read_csv(iv)],
                        ["key", "value", "lower", "upper"]))
        if os.path.exists(os.path.join(work, f"recalibrate-{CAL}", "compare.png")):
            md.append(f"\n![after the recalibration](loop/recalibrate-{CAL}/compare.png)")

    # The shear test's checks of its own sample: where it fails them, C and phi are not the soil's.
    failed = {}
    rows = []
    for name, model_file in ((HAND, "examples/seed/bonded_soil.toml"), (final, final_file)):
        for r in sample_checks(work, model_file):
            bad = int(r["warnings"]) > 0
            rows.append([name, fmt(float(r["normal stress target [Pa]"]) / 1e3, "kPa"), fmt(1e3 * float(r["sample top [m]"]), "mm"),
                         fmt(1e3 * float(r["shear plane [m]"]), "mm"), f'{float(r["layers above the plane"]):+.2f}',
                         f'{float(r["solid fraction"]):.2f}',
                         f'{100 * float(r["mean overlap [r]"]):.1f} %' if "mean overlap [r]" in r else "-", "FAILS" if bad else "ok"])
            if bad:
                failed.setdefault(name, []).append(fmt(float(r["normal stress target [Pa]"]) / 1e3, "kPa"))
    if rows:
        md.append("\nThe shear test's own checks of the consolidated sample when shearing starts (`sample.csv`: "
                  "soil must stand above the shear plane, at least one particle diameter, and the solid fraction "
                  "stay below 0.74, the densest packing of equal spheres, and the touching pairs' mean overlap below "
                  "10 % of the radius, or Hertz contact, a small-overlap law, no longer describes the particles):\n")
        md.append(table(rows, ["model", "normal stress", "sample top", "shear plane", "diameters above the plane",
                               "solid fraction", "mean overlap / r", "check"]))
        if failed:
            md.append("\n**The shear test fails its own checks** (" + "; ".join(f"{n} at {', '.join(v)}" for n, v in failed.items())
                      + "): the seed's soft soil (shear modulus 1 MPa) pressed at the seed's stresses overlaps far past "
                      "Hertz contact's small-overlap range and sinks to or below the shear plane, the upper half carries "
                      "no load and the lid shears the soil. The cohesion and friction angle above, and the bonds "
                      "calibrated to them, are those of this test, not of the seed's soil: the calibration matches "
                      "numbers, not the physics of a direct shear test. (A test soil 30 x as stiff, "
                      "`test.stiffness_scale`, passes every check at these stresses: docs/seed.md has what it measures.)")

    # 3. The loop on what is out of reach.
    md.append("\n## 3. What the loop says the repose test lacks\n")
    dia = glob.glob(os.path.join(work, "diagnose-*-repose-seed", "diagnosis.txt"))
    if dia:
        text = open(sorted(dia)[-1]).read()
        md.append("```\n" + "\n".join(text.splitlines()[:40]) + "\n```")
    else:
        md.append("(no diagnosis ran)")

    # 4. Planting.
    md.append("\n## 4. Planting with the calibrated soil against the seed's planting results\n")
    rows = []
    for name in (HAND, final):
        ov = overlay(os.path.join(work, f"compare-{name}{PLANT}"))
        for (e, ch), (m, y, s, unit) in sorted(ov.items()):
            if e != "planting-seed":
                continue
            z, v = verdict(m, y, s)
            rows.append([name, ch, fmt(m, unit), fmt(s, unit), fmt(y, unit), fmt(y - m, unit), f"{z:+.2f}", v])
    if rows:
        md.append(table(rows, ["model", "channel", "seed", "sigma", "ours", "ours - seed", "z", "verdict"]))
    runs = []
    sc = "planting_test.toml" if quick else "planting_seed.toml"
    for name, model_file in ((HAND, "examples/seed/bonded_soil.toml"), (final, final_file)):
        if os.path.exists(model_file):
            d = find_run(work, sc, model_sets(model_file))
            if d:
                runs.append((name, d))
    for name, d in runs:
        png = os.path.join(out, f"planting-{name}.png")
        subprocess.run(["/usr/bin/python3", "examples/plot_planting.py", os.path.join(d, "results.h5"), png], check=False,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if os.path.exists(png):
            md.append(f"\n{name}: drive torque, draft, jaw loads, mass flow (run `{d}`)\n\n![{name}]({os.path.basename(png)})")
        metrics = os.path.join(d, "metrics.csv")
        if os.path.exists(metrics):
            keep = [r for r in read_csv(metrics) if r["name"] in ("drive_torque_peak", "drive_torque_mean", "draft_peak",
                                                                 "jaw_load_peak", "hole_depth", "reflux_mass", "layer_speed_lowest",
                                                                 "layer_speed_max_opening", "tip_speed_lowest",
                                                                 "tip_speed_max_opening", "mass_flow_lowest_opening",
                                                                 "mass_flow_opening_exit")]
            md.append("\n" + table([[r["name"], fmt(float(r["value"]), r["unit"]), r["doc"]] for r in keep], ["metric", "value", "how"]))
    if runs:
        plot_flow(runs, os.path.join(out, "mass_flow.png"))
        md.append("\n![mass flow against the seed's Fig. 9](mass_flow.png)")

    # 5. The ledgers: the lab tests, and planting (each compares versions on the same data).
    md.append("\n## 5. The error, version by version (the ledgers)\n")
    for title, txt, png in (("lab tests (repose, shear)", "history.txt", "ledger/history.png"),
                            ("planting", "history_planting.txt", "ledger_planting/history.png")):
        md.append(f"**{title}**\n")
        if os.path.exists(os.path.join(out, txt)):
            md.append("```\n" + "\n".join(l for l in open(os.path.join(out, txt)).read().strip().splitlines()
                                            if not l.startswith(("wrote", "plot:"))) + "\n```")
        if os.path.exists(os.path.join(out, png)):
            md.append(f"\n![history]({png})\n")

    # 6. Verdict, from the tables above.
    md.append("\n## 6. Verdict\n")
    cal = overlay(os.path.join(work, f"compare-{final}{LAB}"))
    cal.update(overlay(os.path.join(work, f"compare-{final}{PLANT}")))
    agree = [f"{e} {ch}" for (e, ch), (m, y, s, _) in sorted(cal.items()) if abs((y - m) / s) <= 2]
    differ = [f"{e} {ch} (z = {(y - m) / s:+.1f})" for (e, ch), (m, y, s, _) in sorted(cal.items()) if abs((y - m) / s) > 2]
    md.append(f"With the final soil ({final}), within two standard deviations of the seed: " + (", ".join(agree) or "nothing") + ".")
    md.append("\nOutside them: " + (", ".join(differ) or "nothing") + ".")
    if failed.get(final):
        md.append("\nThe shear test's agreement does not count: its sample fails the test's own checks at "
                  + ", ".join(failed[final]) + " (section 2).")
    if dia:
        v = [l for l in open(sorted(dia)[-1]).read().splitlines() if re.match(r"^(EXPLAINED|PARTIAL|UNEXPLAINED|UNDETERMINED|NOTHING MISSING)", l)]
        md.append("\nThe loop on the repose test: " + (v[0] if v else "(see section 3)"))
    with open(os.path.join(out, "REPORT.md"), "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
