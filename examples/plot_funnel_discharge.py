#!/usr/bin/python3
"""Plots of the funnel-discharge example: outlet mass flow, the plate's load against the weight
that has passed the outlet, and a side view of the heap under the funnel at the end.

Usage: /usr/bin/python3 examples/plot_funnel_discharge.py out/results.h5 [out/funnel_discharge.png]
(Debian's /usr/bin/python3 has h5py and matplotlib from python3-h5py and python3-matplotlib.)
"""
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "out/results.h5"
    png = sys.argv[2] if len(sys.argv) > 2 else path.rsplit("/", 1)[0] + "/funnel_discharge.png"
    with h5py.File(path, "r") as f:
        outlet = f["series/outlet/data"][:]
        plate = f["series/plate/data"][:]
        last = f["frames/" + sorted(f["frames"].keys())[-1]]
        x = last["position"][:]
        verts = f["frames/000000/meshes/funnel/vertices"][:]
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.5))
    ax[0].plot(outlet[:, 0], outlet[:, 1] * 1e3, drawstyle="steps-post")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("mass flow through the outlet [g/s]")
    ax[0].set_title("funnel discharge")
    ax[1].plot(plate[:, 0], -plate[:, 9], label="plate load -F_z (mean over 10 ms)")
    ax[1].plot(outlet[:, 0], outlet[:, 2] * 9.81, "--", label="weight discharged (outlet sensor)")
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("force [N]")
    ax[1].set_title("load on the plate")
    ax[1].legend()
    side = np.abs(x[:, 1]) < 0.004
    ax[2].scatter(x[side, 0] * 1e3, x[side, 2] * 1e3, s=4)
    ring = verts[:, 1] ** 2 < 1e-12
    ax[2].plot(verts[ring, 0] * 1e3, verts[ring, 2] * 1e3, "k.", ms=3)
    ax[2].axhline(0, color="k", lw=1)
    ax[2].set_xlabel("x [mm]")
    ax[2].set_ylabel("z [mm]")
    ax[2].set_aspect("equal")
    ax[2].set_title("heap at the end (slice |y| < 4 mm), funnel edges")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
