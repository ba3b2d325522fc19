#!/usr/bin/env python3
"""The ranking of `dibble diagnose` (DIR/diagnosis.csv, signatures.csv -> DIR/diagnosis.png): the score
of every candidate effect (chi2 removed less the BIC penalty), and for each time series the
measured data, the baseline and the baseline changed by the three best candidates at their fitted
strengths (their signatures)."""
import csv, sys, collections
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = sys.argv[1]
cand = list(csv.DictReader(open(d + "/diagnosis.csv")))
sig = list(csv.DictReader(open(d + "/signatures.csv")))
groups = collections.OrderedDict()
for r in sig:
    groups.setdefault((r["experiment"], r["channel"]), []).append(r)
series = [(k, v) for k, v in groups.items() if len(v) > 1]
fig, ax = plt.subplots(1, 1 + len(series), figsize=(4.8 * (1 + len(series)), 4.2), squeeze=False)
ax = ax[0]
labels = [f"{c['effect']} on {c['pair']}" for c in cand]
scores = [float(c["score"]) for c in cand]
ax[0].barh(range(len(cand))[::-1], scores, color=["tab:green" if c["supported"] == "1" else "0.6" for c in cand])
ax[0].set_yticks(range(len(cand))[::-1])
ax[0].set_yticklabels([f"{l}\n{float(c['strength']):.3g} {c['unit']}" for l, c in zip(labels, cand)], fontsize=7)
ax[0].axvline(0, color="k", lw=0.5)
ax[0].set_xlabel("score: chi2 removed - ln N (green: supported)")
for a, ((exp, ch), v) in zip(ax[1:], series):
    t = [float(r["t [s]"]) for r in v]
    m = [float(r["measured"]) for r in v]
    s = [float(r["sigma"]) for r in v]
    a.fill_between(t, [x - e for x, e in zip(m, s)], [x + e for x, e in zip(m, s)], color="k", alpha=0.12)
    a.plot(t, m, "k.", ms=3, label="measured")
    a.plot(t, [float(r["baseline"]) for r in v], "k-", lw=1, label="baseline")
    for l, col in zip(labels[:3], ["tab:green", "tab:orange", "tab:purple"]):
        a.plot(t, [float(r[l]) for r in v], "-", color=col, lw=1.2, label=l)
    a.set_title(f"{exp}: {ch}")
    a.set_xlabel("t [s]")
    a.legend(fontsize=7)
fig.tight_layout()
fig.savefig(d + "/diagnosis.png", dpi=110)
print("wrote " + d + "/diagnosis.png")
