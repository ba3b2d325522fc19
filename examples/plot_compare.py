#!/usr/bin/env python3
"""Measured vs model overlays of `dibble compare` (DIR/overlay.csv -> DIR/compare.png): one column per
time-series channel, measured +- sigma and the model above, the residual in units of sigma below,
the phases of the experiment shaded; scalar channels as a bar pair each."""
import csv, sys, collections
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/overlay.csv")))
groups = collections.OrderedDict()
for r in rows:
    groups.setdefault((r["experiment"], r["channel"], r["unit"]), []).append(r)
series = [(k, v) for k, v in groups.items() if len(v) > 1]
scalars = [(k, v[0]) for k, v in groups.items() if len(v) == 1]
cols = len(series) + (1 if scalars else 0)
fig, ax = plt.subplots(2, cols, figsize=(4.5 * cols, 6), squeeze=False, gridspec_kw={"height_ratios": [3, 1]})
colours = ["#f2f2f2", "#dde8f5", "#f5e6dd", "#e3f2dd", "#efe0f2"]
for c, ((exp, ch, unit), v) in enumerate(series):
    t = [float(r["t [s]"]) for r in v]
    m = [float(r["measured"]) for r in v]
    y = [float(r["model"]) for r in v]
    s = [float(r["sigma"]) for r in v]
    phases = []
    for r, tt in zip(v, t):
        if not phases or phases[-1][0] != r["phase"]:
            phases.append([r["phase"], tt, tt])
        phases[-1][2] = tt
    for k, (name, a, b) in enumerate(phases):
        for row in (0, 1):
            ax[row][c].axvspan(a, b, color=colours[k % len(colours)], zorder=0)
        ax[0][c].text(0.5 * (a + b), 1.0, name, transform=ax[0][c].get_xaxis_transform(), ha="center", va="bottom", fontsize=7)
    ax[0][c].fill_between(t, [a - b for a, b in zip(m, s)], [a + b for a, b in zip(m, s)], color="k", alpha=0.15, label="measured +- sigma")
    ax[0][c].plot(t, m, "k.", ms=3, label="measured")
    ax[0][c].plot(t, y, "r-", lw=1.5, label="model")
    ax[0][c].set_ylabel(f"{ch} [{unit}]")
    ax[0][c].set_title(exp, pad=14)
    ax[0][c].legend(fontsize=7)
    ax[1][c].axhline(0, color="k", lw=0.5)
    ax[1][c].plot(t, [(a - b) / e if e > 0 else 0 for a, b, e in zip(y, m, s)], "r.", ms=3)
    ax[1][c].set_ylabel("(model - measured) / sigma")
    ax[1][c].set_xlabel("t [s]")
if scalars:
    a = ax[0][-1]
    names = [f"{e}\n{ch}" for (e, ch, u), r in scalars]
    meas = [float(r["measured"]) for k, r in scalars]
    mod = [float(r["model"]) for k, r in scalars]
    sig = [float(r["sigma"]) for k, r in scalars]
    norm = [abs(x) if x else 1 for x in meas]
    xs = range(len(scalars))
    a.bar([x - 0.2 for x in xs], [1] * len(xs), 0.4, yerr=[s / n for s, n in zip(sig, norm)], color="0.6", label="measured")
    a.bar([x + 0.2 for x in xs], [y / n for y, n in zip(mod, norm)], 0.4, color="r", label="model")
    a.set_xticks(list(xs))
    a.set_xticklabels(names, fontsize=7)
    a.set_ylabel("value / |measured|")
    a.set_title("scalar channels", pad=14)
    a.legend(fontsize=7)
    ax[1][-1].axis("off")
fig.tight_layout()
fig.savefig(d + "/compare.png", dpi=110)
print("wrote " + d + "/compare.png")
