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
import tomllib

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HAND = "seed-bonded-handpicked"
CAL = "seed-bonded-shear"
SEED_FINAL_FLOW = -0.00187  # kg/s, the seed's Fig. 9 after the planter left
SEED_SPEEDS = (0.10279, 0.26138)  # m/s, the seed's Figs. 7-8: largest soil speed at the interface, lowest point / max opening
PLANT = "-planting-seed"
# A diagnosis' verdict line (loop/diagnose.h).
VERDICT = re.compile(r"^(EXPLAINED|PARTIAL|UNEXPLAINED|UNDETERMINED|NOTHING MISSING|NOT CONFIRMED)")
# Keys a run's command line may hold beside the model's sets: the experiments' conditions (read
# from the measurement file) and the loop's own.
LOOP_KEYS = {"run.progress_interval"}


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


def read_toml(path):
    """A TOML file (model version, measurements), or exit naming the file and what is wrong."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        sys.exit(f"report.py: cannot read {path}: {e.strerror}")
    except tomllib.TOMLDecodeError as e:
        sys.exit(f"report.py: {path} is not valid TOML ({e}); a model version file holds name, parent and "
                 "sets = ['key=value', ...] (dibble compare --model)")


def model_sets(path):
    """The sets of a model version file (TOML: name, parent, sets = ['key=value', ...])."""
    sets = read_toml(path).get("sets", [])
    if not isinstance(sets, list) or not all(isinstance(s, str) and "=" in s for s in sets):
        sys.exit(f"report.py: {path}: 'sets' must be a list of 'key=value' strings, not {sets!r}")
    return list(sets)


def model_name(path):
    return read_toml(path).get("name", os.path.basename(path))


def condition_keys(meas):
    """Every key an experiment of the measurement file sets in its conditions."""
    data = read_toml(meas)
    return {k for e in data.get("experiments", []) for k in e.get("conditions", {})}


def results_mark(path):
    """The 'results-version=N' line of a run's notes.txt or a bed's record ("" when none: version 1)."""
    if not os.path.exists(path):
        return ""
    return next((l.strip() for l in open(path) if l.startswith("results-version=")), "")


def current_mark(work, experiment):
    """The results version the pool's runs of `experiment` are made at now: its bed's record says it
    (the loop settles a stale bed again before it runs anything of that experiment); an experiment
    without a bed: none, version 1 (every type without a bed is at 1 today: experiments/*.cpp)."""
    return results_mark(os.path.join(work, "beds", "models", experiment + ".txt"))


def find_runs(work, scenario, sets, ignore, need="results.h5", packings=False):
    """The folders of the model's own runs of `scenario`, newest first: each command line holds every
    set of the model, nothing else but keys in `ignore` (the conditions), and no other packing
    seed (the loop's pool and its beds), with `need` in it. A design or probe run sets more.
    packings: the model's runs on other packings instead (the loop's replicates: a factory seed set).
    A pool run made at another results version of its type than now (its notes.txt: docs/loop.md)
    is an earlier dibble's: the pool keeps it under its old id, and it is left out."""
    found = []
    wanted = dict(s.split("=", 1) for s in sets)
    seed_key = re.compile(r"^factories\.[^.]+\.seed$")
    for cmd in glob.glob(os.path.join(work, "runs/cases/*/command.txt")) + glob.glob(os.path.join(work, "beds/cases/*/command.txt")):
        c = open(cmd).read()
        if scenario not in c or ("seed=" in c) != packings or "--from" in c:
            continue
        # The last value of each key on the command line is the one in force.
        given = dict(m.split("=", 1) for m in re.findall(r"--set (\S+)", c))
        own = all(given.get(k) == v for k, v in wanted.items()) and all(
            k in wanted or k in ignore or (packings and seed_key.match(k)) for k in given)
        d = os.path.dirname(cmd)
        # A bed is current by its record (the loop settles a stale one again first); a pool run by its notes.
        pooled = os.path.basename(os.path.dirname(os.path.dirname(d))) == "runs"
        experiment = os.path.basename(d).split(".")[0]
        current = not pooled or results_mark(os.path.join(d, "notes.txt")) == current_mark(work, experiment)
        if own and current and os.path.exists(os.path.join(d, need)):
            found.append(d)
    return sorted(found, key=lambda d: os.path.getmtime(os.path.join(d, need)), reverse=True)


def find_run(work, scenario, sets, ignore, need="results.h5"):
    found = find_runs(work, scenario, sets, ignore, need)
    return found[0] if found else None


def sample_checks(work, model_file, ignore):
    """The shear test's checks of its consolidated sample (sample.csv of the model's own runs, one
    row per normal stress, the newest run of each: experiments/shear_test.h, shear_sample): rows of
    stress, top, plane, layers above, solid fraction, warnings."""
    rows = {}
    for d in find_runs(work, "calibrate shear", model_sets(model_file), ignore, need="sample.csv"):
        for r in read_csv(os.path.join(d, "sample.csv")):
            rows.setdefault(float(r["normal stress target [Pa]"]), r)
    return [rows[k] for k in sorted(rows)]


def lab_folder(work, kind, name):
    """The loop's folder of `kind` (compare, diagnose) for model `name` on the lab tests (their
    names joined by + after the model's: dibble compare --only repose-seed,direct-shear-...)."""
    found = sorted(glob.glob(os.path.join(work, f"{kind}-{name}-repose-seed*")))
    return found[0] if found else os.path.join(work, f"{kind}-{name}-repose-seed")


def coulomb_line(meas, ov):
    """The Coulomb line (least squares) through the model's peaks of the one-stress shear
    experiments: (C [Pa], phi [deg], stresses) or None with fewer than two. tau = C + sigma tan(phi)."""
    data = read_toml(meas)
    pts = []
    for e in data.get("experiments", []):
        st = str(e.get("conditions", {}).get("test.stresses", ""))
        if e.get("type") == "shear" and st and "," not in st and (e["name"], "peak_shear_stress") in ov:
            pts.append((float(st), ov[(e["name"], "peak_shear_stress")][1]))
    if len(pts) < 2:
        return None
    x, y = np.array(pts).T
    slope, c = np.polyfit(x, y, 1)
    return c, math.degrees(math.atan(slope)), sorted(x)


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


def event_value(h5, event, column):
    """Column `column` (its name before " [unit]") of the first `event` row of a run's /series/events;
    NaN when the run lacks either. Read from the results file, so runs whose metrics.csv predates a
    metric (interface_mean_speed_*, 2026-12-24) have it too."""
    with h5py.File(h5, "r") as f:
        if "series/events" not in f:
            return math.nan
        cols = f["series/events"].attrs["columns"]
        cols = (cols.decode() if isinstance(cols, bytes) else cols).split(";")
        codes = dict((m.group(2).strip(), int(m.group(1))) for m in re.finditer(r"(\d+) ([a-z ]+)", cols[1]))
        k = [i for i, c in enumerate(cols) if c.split(" [")[0] == column]
        if event not in codes or not k:
            return math.nan
        for row in f["series/events/data"][:]:
            if int(row[1]) == codes[event]:
                return float(row[k[0]])
    return math.nan


def speed_sensitivity(dirs):
    """Markdown: the soil's speed touching cup 0 read two ways (the seed's largest, and the mean over
    the same particles) in each packing of one soil, with each reading's spread between packings."""
    readings = [("lowest point", "max speed touching cup", "largest, lowest point", SEED_SPEEDS[0]),
                ("lowest point", "mean speed touching cup", "mean, lowest point", None),
                ("max opening", "max speed touching cup", "largest, max opening", SEED_SPEEDS[1]),
                ("max opening", "mean speed touching cup", "mean, max opening", None)]
    rows, cols = [], [[] for _ in readings]
    for d in dirs:
        h5 = os.path.join(d, "results.h5")
        vals = [event_value(h5, e, c) for e, c, _, _ in readings]
        for k, v in enumerate(vals):
            if math.isfinite(v):
                cols[k].append(v)
        rows.append([os.path.basename(d)] + [f"{v:.3g}" for v in vals])
    stats = []
    for k, (_, _, label, seed) in enumerate(readings):
        v = np.array(cols[k])
        if len(v) >= 2:
            m, sd = float(v.mean()), float(v.std(ddof=1))
            stats.append([label, f"{m:.3g} +- {sd:.2g}", f"{sd / m:.2f}" if m else "-", f"{seed:.5g}" if seed else "-"])
    head = ["run"] + [r[2] + " [m/s]" for r in readings]
    return (table(rows, head) + "\n\nAcross the packings (mean +- standard deviation; coefficient of variation):\n\n"
            + table(stats, ["reading", "m/s", "sd / mean", "seed"]))


def plot_flow(runs, png):
    """The interface mass flow of each planting run with cup 0's phases, and the seed's final level.

    Shown from shortly before the first entry: the fill's rain through the sensor's plane (about
    -10 kg/s in the first 0.2 s of a seed-scale run) would flatten the planting's flows, which are
    a thousandth of it, to a line."""
    fig, ax = plt.subplots(figsize=(9, 4))
    start = None
    data = []
    for label, d in runs:
        with h5py.File(os.path.join(d, "results.h5"), "r") as f:
            t, q = series(f, "interface_flow", "flow")
            ev = events(f)
        data.append((label, t, q, ev))
        if "entry" in ev:
            start = ev["entry"] - 0.3 if start is None else min(start, ev["entry"] - 0.3)
    for label, t, q, ev in data:
        if start is not None:
            keep = t >= start
            t, q = t[keep], q[keep]
        ax.plot(t, q, label=label, lw=1)
        for name, te in ev.items():
            ax.axvline(te, color="0.7", lw=0.7, ls=":")
            ax.text(te, 0.98, " " + name, rotation=90, fontsize=7, va="top", color="0.4", transform=ax.get_xaxis_transform())
    if start is not None:
        ax.set_xlim(left=start)
    ax.axhline(SEED_FINAL_FLOW, color="k", ls="--", lw=1, label="seed, Fig. 9: final -0.00187 kg/s")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("interface mass flow [kg/s] (+ up)")
    ax.set_title("Mass flow through the soil surface over the hole (the seed's Fig. 9)"
                 + (f", from {start:.2f} s" if start is not None else ""))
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
    ignore = condition_keys(meas) | LOOP_KEYS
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
        md.append("**Quick variant**: cheaper tests (the shear peaks at two of the seed's four stresses on an earlier-lid "
                  "variant of the valid shear test, half the repose soil, the short planting run of "
                  "`examples/planting_test.toml`, 10 mm particles), 3 packings per design point. These "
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
    lines = []
    for name in [HAND, CAL] + ([final] if final != CAL else []):
        ov = overlay(lab_folder(work, "compare", name))
        line = coulomb_line(meas, ov)
        if line:
            lines.append([name, fmt(line[0] / 1e3, "kPa"), fmt(line[1], "deg"), ", ".join(fmt(x / 1e3) for x in line[2]) + " kPa"])
        for (e, ch), (m, y, s, unit) in sorted(ov.items()):
            if e == "planting-seed":
                continue
            z, v = verdict(m, y, s)
            rows.append([name, e, ch, fmt(m, unit), fmt(s, unit), fmt(y, unit), f"{z:+.2f}", v])
    if rows:
        md.append("The shear test is compared by its peaks, one experiment per normal stress, on a test that passes "
                  "its own checks of the sample (the test soil 30 x as stiff: docs/seed.md); the seed's line gives "
                  "each peak, C + sigma tan(phi).\n")
        md.append(table(rows, ["model", "experiment", "channel", "seed", "sigma", "ours", "z", "verdict"]))
    if lines:
        md.append("\nThe Coulomb line through our peaks (least squares; derived here, not compared: the peaks are "
                  "the samples), beside the seed's C = 20.46 kPa, phi = 15.64 deg:\n")
        md.append(table(lines, ["model", "cohesion C", "friction angle phi", "normal stresses"]))
    iv = os.path.join(work, f"recalibrate-{CAL}", "intervals.csv")
    if os.path.exists(iv):
        md.append("\nFitted to the direct shear test's peaks (`dibble recalibrate`, quadratic surfaces over the design, 95 % "
                  "profile-likelihood intervals; \"open\" where an end reaches the searched range):\n")
        md.append(table([[r["key"], fmt(float(r["value"])), fmt(float(r["lower"])) + (" (open)" if r["lower_open"] == "1" else ""),
                          fmt(float(r["upper"])) + (" (open)" if r["upper_open"] == "1" else "")] for r in read_csv(iv)],
                        ["key", "value", "lower", "upper"]))
        if os.path.exists(os.path.join(work, f"recalibrate-{CAL}", "compare.png")):
            md.append(f"\n![after the recalibration](loop/recalibrate-{CAL}/compare.png)")

    # The shear test's checks of its own sample: where it fails them, C and phi are not the soil's.
    failed = {}
    rows = []
    checked = [(HAND, "examples/seed/bonded_soil.toml"), (CAL, os.path.join(work, f"recalibrate-{CAL}", "model.toml"))]
    if final != CAL:
        checked.append((final, final_file))
    for name, model_file in checked:
        if not os.path.exists(model_file):
            continue
        for r in sample_checks(work, model_file, ignore):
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
    md.append("\n## 3. What the loop says the lab tests together lack\n")
    md.append("The shear peaks ask for less soil-soil friction than the repose angle does: the loop is asked "
              "(`dibble diagnose` on the repose test and the peaks together) which effect or parameter would give both.\n")
    dia = glob.glob(os.path.join(lab_folder(work, "diagnose", CAL), "diagnosis.txt"))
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
            d = find_run(work, sc, model_sets(model_file), ignore)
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

    # 4b. The loop on the planting (the full run's step 7; the quick variant skips it).
    pdia = os.path.join(work, f"diagnose-{final}{PLANT}", "diagnosis.txt")
    planting_verdict = None
    if os.path.exists(pdia):
        md.append("\n## 4b. What the loop says the planting lacks\n")
        md.append("The final soil's planting against the seed's planting results, asked (`dibble diagnose --only "
                  "planting-seed --from-beds`, the candidates the lab tests do not see: the soil-steel contact's "
                  "friction and rolling friction) what would close the gap, with the planting's own packing "
                  "scatter (5 more seed-scale plantings, factory seeds + 1000 ... + 5000):\n")
        text = open(pdia).read()
        md.append("```\n" + "\n".join(l for l in text.splitlines() if not l.startswith("warning:")) + "\n```")
        v = [l for l in text.splitlines() if VERDICT.match(l)]
        planting_verdict = v[-1] if v else None
        # The packings whose planting phases fired at the planter's start (entry and exit within a
        # few coupling intervals of each other): soil resting on cup 0 above the bed (the fill rains
        # onto the idle planter: docs/planting.md) counted as the free surface, so their phase
        # metrics (speeds at the lowest point and at maximum opening, the flows by phase) are not
        # the planting's, and a scatter or verdict made with them measures nothing.
        bad, runs_seen = [], 0
        own = find_runs(work, "planting_seed.toml", model_sets(final_file), ignore, need="metrics.csv")
        others = find_runs(work, "planting_seed.toml", model_sets(final_file), ignore, need="metrics.csv", packings=True)
        for d in sorted(own + others):
            mv = {r["name"]: float(r["value"]) for r in read_csv(os.path.join(d, "metrics.csv"))}
            entry, exit_ = mv.get("entry_time", math.nan), mv.get("exit_time", math.nan)
            runs_seen += 1
            if exit_ - entry < 0.1:  # NaN (the tip never entered or left) is no misdetection
                bad.append(f"{os.path.basename(d)} (entry {entry:.4f} s, exit {exit_:.4f} s)")
        if bad:
            md.append(f"\n**The verdict above is void.** {len(bad)} of the {runs_seen} packings it was made with had cup 0 "
                      "'in the soil' for under 0.1 s: " + "; ".join(bad) + ". Their entry or exit was not the tip's "
                      "passage through the bed's surface (two such defects were found and mended on 2026-12-24: soil the "
                      "fill rained onto the idle planter taken for the surface, and a slanted entry grazing the "
                      "surface's roughness taken for the exit; such a run now is a new defect), so those runs' phase "
                      "metrics are not the planting's, and the packing scatter made with them (below) is inflated: "
                      "the misfit was judged against noise that is not the soil's.")
            planting_verdict = (planting_verdict or "") + " (void: the scatter's packings include runs with their phases misdetected, section 4b)"
        if len(own + others) >= 2:
            md.append("\n**How much the speed metric moves with the packing alone.** The seed's metric is the largest "
                      "speed of the soil at the contact interface at one instant (section 4's note); beside it, the mean "
                      "speed of the same particles (touching cup 0 or its jaws), which is not the seed's quantity but an "
                      "extreme of a few hundred contacts is not a steady statistic. The final soil's packings:\n")
            md.append(speed_sensitivity(sorted(own + others)))
        check = os.path.join(work, f"diagnose-{final}{PLANT}", "check.txt")
        if os.path.exists(check):
            text = open(check).read().strip()
            # dibble diagnose checks an EXPLAINED by runs of its proposed model, a NOTHING MISSING by the
            # mean of the model's own packings (the scatter's runs: loop/ensemble_check.h).
            label = ("The diagnosis' NOTHING MISSING checked by the mean of the model's own packings (the runs its "
                     "scatter was made with; p per row: chi-square, the variances taken as known):"
                     if text.startswith("the model's mean over") else
                     "Its proposed model, run (the diagnosis' check, the mean of its packings):")
            md.append("\n" + label + "\n\n```\n" + text + "\n```")
        scatter = os.path.join(work, "beds", "scatter-6runs.csv")
        rows = [r for r in read_csv(scatter) if r["experiment"] == "planting-seed"] if os.path.exists(scatter) else []
        if rows:
            md.append("\nThe planting's packing scatter (one run's standard deviation over 6 packings, kept with the beds): "
                      + ", ".join(f"{r['channel']} {float(r['scatter']):.3g}" for r in rows) + ".")
    elif not quick:
        md.append("\n## 4b. What the loop says the planting lacks\n\n(not run yet: step 7 of the full run)")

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
    cal = overlay(lab_folder(work, "compare", final))
    cal.update(overlay(os.path.join(work, f"compare-{final}{PLANT}")))
    agree = [f"{e} {ch}" for (e, ch), (m, y, s, _) in sorted(cal.items()) if abs((y - m) / s) <= 2]
    differ = [f"{e} {ch} (z = {(y - m) / s:+.1f})" for (e, ch), (m, y, s, _) in sorted(cal.items()) if abs((y - m) / s) > 2]
    md.append(f"With the final soil ({final}), within two standard deviations of the seed: " + (", ".join(agree) or "nothing") + ".")
    md.append("\nOutside them: " + (", ".join(differ) or "nothing") + ".")
    if failed.get(final):
        md.append("\nThe shear test's agreement does not count: its sample fails the test's own checks at "
                  + ", ".join(failed[final]) + " (section 2).")
    if dia:
        v = [l for l in open(sorted(dia)[-1]).read().splitlines() if VERDICT.match(l)]
        md.append("\nThe loop on the lab tests together: " + (v[0] if v else "(see section 3)"))
        ct = os.path.join(lab_folder(work, "compare", final), "compare.txt")
        checked_p = None
        if final != CAL and os.path.exists(ct):
            said_chi2 = [l for l in open(ct).read().splitlines() if l.startswith(f"model {final}: chi2")]
            if said_chi2:
                md.append("\nChecked by runs (`dibble compare`, the mean of 3 packings): " + said_chi2[0]
                          + " (its p counts every sample as a degree of freedom; the diagnosis' own check, n - k).")
                m_p = re.search(r"\(p = ([0-9.eE+-]+)\)", said_chi2[0])
                checked_p = float(m_p.group(1)) if m_p else None
        said = v[0].split(":")[0] if v else ""
        # The diagnosis' verdict is a prediction from its probe runs (each candidate's response fitted
        # near the model); the compare of its proposed model is the measurement. When the runs reject
        # what the diagnosis called explained, the runs win and the report says so.
        # (dibble diagnose checks it by the same runs and says NOT CONFIRMED itself; the compare's p
        # counts every sample as a degree of freedom, the diagnosis' check n - k.)
        if said == "NOT CONFIRMED":  # the diagnosis' own check: its p on n - k degrees of freedom
            m_c = re.search(r"p = ([0-9.eE+-]+) on [0-9]+ degrees of freedom", v[0])
            checked_p = float(m_c.group(1)) if m_c else checked_p
        if said == "NOT CONFIRMED" or (said == "EXPLAINED" and checked_p is not None and checked_p < 0.05):
            m_pred = re.search(r"chi2/n [0-9.eE+-]+ -> ([0-9.eE+-]+)", v[0])
            md.append("\n**The runs do not confirm the diagnosis.** It predicted the misfit left to be noise"
                      + (f" (chi2/n {m_pred.group(1)})" if m_pred else "")
                      + "; its proposed model, run, is rejected" + (f" (p = {checked_p:.2g})" if checked_p is not None else "")
                      + ": what it adds explains part of "
                      "the lab tests' misfit, not all of it, and the rest is listed above as outside two standard "
                      "deviations. **So the soil above is not the seed's.** The planting ran with it anyway (the closest "
                      "the loop came), so that its departures from the seed's planting results can be read beside it; "
                      "they are not a verdict on the planter.")
        if said in ("PARTIAL", "UNEXPLAINED"):
            md.append("\n**So the soil above is not the seed's.** The loop says " + said + ": "
                      + ("what it proposes explains part of the lab tests' misfit, and names where the rest lies"
                         if said == "PARTIAL" else "no candidate of the library explains the lab tests' misfit")
                      + " (section 3). The planting ran with the final soil anyway, so that its departures from the "
                      "seed's planting results can be read beside it; they are not a verdict on the planter.")
    if planting_verdict:
        md.append("\nThe loop on the planting (section 4b): " + planting_verdict)
    with open(os.path.join(out, "REPORT.md"), "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
