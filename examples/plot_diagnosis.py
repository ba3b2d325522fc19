#!/usr/bin/env python3
"""The answer of `dibble diagnose` (DIR/diagnosis.csv, signatures.csv, remaining.csv -> DIR/diagnosis.png):
the chi2 every candidate removes alone (green: selected by forward selection against the simulated
null), the misfit that remains per experiment/channel/phase (red: unexplained), and for each time
series the measured data, the baseline, the selected model and the two best other candidates at
their fitted values."""
import csv, sys, collections
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = sys.argv[1]
cand = list(csv.DictReader(open(d + "/diagnosis.csv")))
sig = list(csv.DictReader(open(d + "/signatures.csv")))
rem = list(csv.DictReader(open(d + "/remaining.csv")))


def label(c):
    if c["kind"] == "parameter":
        return f"{c['parameter']} of {c['pair']}"
    if c["kind"] == "mechanism":
        return f"{c['effect']} (mechanism)"
    return f"{c['effect']} on {c['pair']}"


groups = collections.OrderedDict()
for r in sig:
    groups.setdefault((r["experiment"], r["channel"]), []).append(r)
series = [(k, v) for k, v in groups.items() if len(v) > 1]
fig, ax = plt.subplots(1, 2 + len(series), figsize=(4.8 * (2 + len(series)), 4.6), squeeze=False)
ax = ax[0]
labels = [label(c) for c in cand]
dchi = [max(float(c["delta_chi2"]), 0.0) for c in cand]
ax[0].barh(range(len(cand))[::-1], dchi, color=["tab:green" if c["selected"] == "1" else "0.6" for c in cand])
ax[0].set_yticks(range(len(cand))[::-1])
ax[0].set_yticklabels([f"{l}\n{float(c['value']):.3g} {c['unit']}" for l, c in zip(labels, cand)], fontsize=6)
ax[0].set_xscale("symlog", linthresh=1.0)
ax[0].set_xlabel("chi2 removed alone (green: selected)")
ax[1].barh(range(len(rem))[::-1], [float(r["chi2_per_sample"]) for r in rem],
           color=["tab:red" if r["unexplained"] == "1" else "0.6" for r in rem])
ax[1].set_yticks(range(len(rem))[::-1])
ax[1].set_yticklabels([r["where"] for r in rem], fontsize=6)
ax[1].axvline(1, color="k", lw=0.5)
ax[1].set_xlabel("chi2/n that remains (red: unexplained)")
others = [l for l, c in zip(labels, cand) if c["selected"] != "1"][:2]
for a, ((exp, ch), v) in zip(ax[2:], series):
    t = [float(r["t [s]"]) for r in v]
    m = [float(r["measured"]) for r in v]
    s = [float(r["sigma"]) for r in v]
    a.fill_between(t, [x - e for x, e in zip(m, s)], [x + e for x, e in zip(m, s)], color="k", alpha=0.12)
    a.plot(t, m, "k.", ms=3, label="measured")
    a.plot(t, [float(r["baseline"]) for r in v], "k-", lw=1, label="baseline")
    a.plot(t, [float(r["selected"]) for r in v], "-", color="tab:green", lw=1.4, label="selected")
    for l, col in zip(others, ["tab:orange", "tab:purple"]):
        a.plot(t, [float(r[l]) for r in v], "--", color=col, lw=1, label=l)
    a.set_title(f"{exp}: {ch}")
    a.set_xlabel("t [s]")
    a.legend(fontsize=6)
fig.tight_layout()
fig.savefig(d + "/diagnosis.png", dpi=110)
print("wrote " + d + "/diagnosis.png")
