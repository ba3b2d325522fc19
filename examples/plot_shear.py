#!/usr/bin/python3
"""Plots of a virtual direct-shear series (dibble calibrate shear): shear stress vs displacement per
normal stress, and the peak shear stresses with their Coulomb line.

Usage: /usr/bin/python3 examples/plot_shear.py OUT   (-> OUT/shear.png)
"""
import csv
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "calibration"
    with open(d + "/curves.csv") as f:
        rows = list(csv.reader(f))[1:]
    with open(d + "/shear.csv") as f:
        peaks = [[float(x) for x in r] for r in list(csv.reader(f))[1:]]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for target in sorted({r[0] for r in rows}, key=float):
        sel = [r for r in rows if r[0] == target]
        ax[0].plot([float(r[1]) * 1e3 for r in sel], [float(r[2]) / 1e3 for r in sel], label=f"{float(target) / 1e3:.0f} kPa")
    ax[0].set_xlabel("shear displacement [mm]")
    ax[0].set_ylabel("shear stress [kPa]")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    s = np.array([p[1] for p in peaks]) / 1e3
    t = np.array([p[2] for p in peaks]) / 1e3
    ax[1].plot(s, t, "o", label="peak shear stress")
    xs = np.linspace(0, s.max() * 1.1, 10)
    if len(s) >= 2:  # one normal stress: a peak, no line
        b, a = np.polyfit(s, t, 1)
        ax[1].plot(xs, a + b * xs, "-", label=f"C = {a:.1f} kPa, phi = {np.degrees(np.arctan(b)):.1f} deg")
    ax[1].plot(xs, 20.46 + np.tan(np.radians(15.64)) * xs, "--", label="seed, measured: C = 20.46 kPa, phi = 15.64 deg")
    ax[1].set_xlabel("normal stress [kPa]")
    ax[1].set_ylabel("shear stress [kPa]")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(d + "/shear.png", dpi=110)
    print("wrote", d + "/shear.png")


if __name__ == "__main__":
    main()
