#!/usr/bin/python3
"""Plots of the blade-draft example: draft force vs time and blade travel, and the pressure map on
the blade (per-triangle pressure averaged over the last frame interval).

Usage: /usr/bin/python3 examples/plot_blade_draft.py out/results.h5 [out/blade_draft.png]
(Debian's /usr/bin/python3 has h5py and matplotlib from python3-h5py and python3-matplotlib.)
"""
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.tri import Triangulation


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "out/results.h5"
    png = sys.argv[2] if len(sys.argv) > 2 else path.rsplit("/", 1)[0] + "/blade_draft.png"
    with h5py.File(path, "r") as f:
        load = f["series/blade/data"][:]
        cols = f["series/blade"].attrs["columns"]
        cols = (cols.decode() if isinstance(cols, bytes) else cols).split(";")
        tris = f["meshes/blade/triangles"][:]
        frames = sorted(f["frames"].keys())
        last = f["frames/" + frames[-2 if len(frames) > 2 else -1] + "/meshes/blade"]
        verts = last["vertices"][:]
        pressure = last["pressure"][:]
        t_map = f["frames/" + frames[-2 if len(frames) > 2 else -1]].attrs["time"]
    fx = load[:, cols.index("fx_mean [N]")]
    fz = load[:, cols.index("fz_mean [N]")]
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    ax[0].plot(load[:, 0], -fx, lw=0.9, label="draft -F_x (mean over 2 ms)")
    ax[0].plot(load[:, 0], fz, lw=0.9, label="vertical F_z")
    ax[0].axvline(0.25, color="k", ls=":", lw=0.8)
    ax[0].text(0.255, 0.5 * ax[0].get_ylim()[1], "blade starts\n(0.1 m/s)", fontsize=8)
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("force on the blade [N]")
    ax[0].set_title("blade draft")
    ax[0].legend(loc="center left")
    tri = Triangulation(verts[:, 1] * 1e3, verts[:, 2] * 1e3, tris)
    pc = ax[1].tripcolor(tri, facecolors=np.asarray(pressure) / 1e3, cmap="inferno", edgecolors="none")
    fig.colorbar(pc, ax=ax[1], label="pressure [kPa]")
    ax[1].set_xlabel("y [mm]")
    ax[1].set_ylabel("z [mm]")
    ax[1].set_aspect("equal")
    ax[1].set_title("pressure on the blade face, t = %.2f s" % t_map)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
