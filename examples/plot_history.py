#!/usr/bin/env python3
"""The error of every model version in a ledger (LEDGER/models.csv, errors.csv -> LEDGER/history.png):
chi2 per sample by version (1 = the noise level of the stated uncertainty) and each channel's NRMSE."""
import csv, sys, collections
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

d = sys.argv[1]
models = list(csv.DictReader(open(d + "/models.csv")))
models.sort(key=lambda r: int(r["version"]))
errors = [r for r in csv.DictReader(open(d + "/errors.csv")) if r["phase"] == "all"]
names = [m["model"] for m in models]
fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
ax[0].plot(range(len(models)), [float(m["chi2_per_sample"]) for m in models], "o-", color="tab:red")
ax[0].axhline(1.0, color="k", ls="--", lw=0.8, label="noise level")
ax[0].set_yscale("log")
ax[0].set_ylabel("chi2 per sample")
ch = collections.OrderedDict()
for r in errors:
    ch.setdefault(r["experiment"] + "/" + r["channel"], {})[r["model"]] = float(r["nrmse"])
for k, v in ch.items():
    ax[1].plot(range(len(models)), [v.get(n, float("nan")) for n in names], "o-", label=k)
ax[1].set_ylabel("NRMSE")
for a in ax:
    a.set_xticks(range(len(models)))
    a.set_xticklabels([f"v{m['version']}\n{m['model']}" for m in models], fontsize=7)
    a.legend(fontsize=7)
fig.suptitle("model versions against " + (models[0]["compared_with"] if models else ""), fontsize=9)
fig.tight_layout()
fig.savefig(d + "/history.png", dpi=110)
print("wrote " + d + "/history.png")
