#!/usr/bin/python3
"""Heap profile of a virtual repose-angle test (dibble calibrate repose): the free surface of each
azimuthal slice (highest particle top per radial bin) with its fitted line and angle.

Usage: /usr/bin/python3 examples/plot_repose.py OUT/replicate0   (-> OUT/replicate0/repose.png)
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "calibration/replicate0"
    with open(d + "/profile.csv") as f:
        prof = list(csv.DictReader(f))
    with open(d + "/slices.csv") as f:
        fits = list(csv.DictReader(f))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    angles = []
    for s in fits:
        k = s["slice"]
        pts = [(float(p["r [m]"]) * 1e3, float(p["z top above chassis [m]"]) * 1e3) for p in prof if p["slice"] == k]
        if not pts:
            continue
        (line,) = ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", ms=3)
        ang = float(s["angle [deg]"])
        if ang == ang:  # not NaN
            angles.append(ang)
            a, b = float(s["a [m]"]) * 1e3, float(s["slope [-]"])
            r = [min(p[0] for p in pts), max(p[0] for p in pts)]
            ax.plot(r, [a + b * x for x in r], "-", color=line.get_color(), lw=1, label=f"slice {k}: {ang:.1f} deg")
    mean = sum(angles) / len(angles) if angles else float("nan")
    ax.set_xlabel("distance from the axis [mm]")
    ax.set_ylabel("heap surface above the chassis [mm]")
    ax.set_title(f"repose angle {mean:.2f} deg (mean of {len(angles)} slices)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(d + "/repose.png", dpi=110)
    print("wrote", d + "/repose.png")


if __name__ == "__main__":
    main()
