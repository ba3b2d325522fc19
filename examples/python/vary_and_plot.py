#!/usr/bin/env python3
"""Vary a key in a loop of your own, run, and plot: the settling of a three-size soil (a sieve
curve) poured into a box, for three rolling-friction coefficients, with the bed's kinetic energy
against time and the inserted mass fractions against the sieve curve.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/vary_and_plot.py [OUT]

Writes OUT/settle_<mu_r>/results.h5 (open the .xdmf in ParaView) and OUT/vary_and_plot.png.
About 30 s on two cores.
"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

import dibble

OUT = sys.argv[1] if len(sys.argv) > 1 else "out/python_example"

SCENARIO = """
[run]
name = "sieve-soil"
end_time = 0.15
frame_interval = 0.05
progress_interval = 0
[library]
materials = "builtin:seed"
[domain]
min = [-0.03, -0.03, -0.01]
max = [0.03, 0.03, 0.1]
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "steel"
[[walls]]
name = "x0"
point = [-0.025, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
material = "steel"
[[walls]]
name = "x1"
point = [0.025, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
material = "steel"
[[walls]]
name = "y0"
point = [0.0, -0.025, 0.0]
normal = [0.0, 1.0, 0.0]
material = "steel"
[[walls]]
name = "y1"
point = [0.0, 0.025, 0.0]
normal = [0.0, -1.0, 0.0]
material = "steel"
[[factories]]
name = "soil"
type = "fill"
material = "soil"
region_min = [-0.024, -0.024, 0.003]
region_max = [0.024, 0.024, 0.09]
count = 1500
psd = "sieve"                        # cumulative mass passing at each sieve
psd_sizes = [[2.0e-3, 0.0], [2.5e-3, 0.3], [3.15e-3, 0.75], [4.0e-3, 1.0]]
[[sensors]]
name = "energy"
type = "kinetic_energy"
interval = 0.002
"""

base = dibble.Scenario.from_text(SCENARIO, "vary_and_plot.py")
print(base.check()["time_step_message"])
fig, (ax_e, ax_psd) = plt.subplots(1, 2, figsize=(11, 4.2))
for mu in (0.05, 0.2, 0.4):
    sc = base.copy()
    sc["pairs.soil-soil.rolling_friction"] = mu  # validated as `--set` is
    out = os.path.join(OUT, f"settle_{mu}")
    run = dibble.Run(sc, threads=2, out=out)
    run.run(progress=lambda p: print(f"  mu_r = {mu}: t = {p['time']:.3f} s, ETA {p['eta_seconds']:.0f} s", end="\r"), every=1000)
    print()
    with dibble.Results(run.results_path) as r:
        e = r.series("energy")
        ax_e.semilogy(e["time"], e["total"], label=f"rolling friction {mu}")
        psd = r.series("psd_soil")
print(f"results under {OUT}")
# The sieve classes: target and inserted mass fractions (the same packing for each mu_r: same seed).
mid = 0.5 * (psd["size_lo"] + psd["size_hi"]) * 1e3
ax_psd.bar(mid - 0.06, psd["target_mass_fraction"], width=0.12, label="sieve curve (target)")
ax_psd.bar(mid + 0.06, psd["inserted_mass_fraction"], width=0.12, label="inserted")
ax_psd.set_xlabel("sieve class centre [mm]")
ax_psd.set_ylabel("mass fraction [-]")
ax_psd.legend()
ax_e.set_xlabel("time [s]")
ax_e.set_ylabel("kinetic energy [J]")
ax_e.legend()
ax_e.set_title("settling of a sieve-curve soil")
fig.tight_layout()
png = os.path.join(OUT, "vary_and_plot.png")
fig.savefig(png, dpi=110)
print(f"wrote {png}")
