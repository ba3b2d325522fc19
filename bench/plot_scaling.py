#!/usr/bin/python3
"""Plot of bench/scaling.sh's table: cost per particle-step and memory per particle against size."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
for t in sorted({r["threads"] for r in rows}, key=int):
    rs = [r for r in rows if r["threads"] == t]
    n = [int(r["particles"]) for r in rs]
    a.plot(n, [float(r["ns_per_particle_step"]) * int(t) for r in rs], "o-", label=f"{t} thread(s)")
    if t == "1":
        b.plot(n, [float(r["bytes_per_particle"]) / 1024 for r in rs], "s-", color="k", label="peak RSS / particle")
for ax in (a, b):
    ax.set_xscale("log")
    ax.set_xlabel("particles")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
a.set_ylabel("core time per particle-step [ns]")
a.set_ylim(bottom=0)
a.set_title("cost (settled-bed lattice, widened)")
b.set_ylabel("KiB per particle")
b.set_ylim(bottom=0)
b.set_title("memory (includes ~20 MB of program)")
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=110)
print("wrote", sys.argv[2])
