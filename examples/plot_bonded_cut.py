#!/usr/bin/python3
"""Plots of the bonded-cut example: blade draft force and bond breakage over time, and where bonds broke.

Usage: /usr/bin/python3 examples/plot_bonded_cut.py out/results.h5 [out/bonded_cut.png]
(Debian's /usr/bin/python3 has h5py and matplotlib from python3-h5py and python3-matplotlib.)
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "out/results.h5"
    png = sys.argv[2] if len(sys.argv) > 2 else path.rsplit("/", 1)[0] + "/bonded_cut.png"
    with h5py.File(path, "r") as f:
        blade = f["series/blade/data"][:]
        bonds = f["series/bonds/data"][:]
        broken = f["series/broken_bonds/data"][:] if "series/broken_bonds" in f else None
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    ax[0].plot(blade[:, 0], -blade[:, 1], lw=0.8)
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("draft force on the blade, -F_x [N]")
    ax[0].set_title("blade draft force")
    ax[1].plot(bonds[:, 0], bonds[:, 1], label="intact")
    ax[1].plot(bonds[:, 0], bonds[:, 4], label="broken in tension")
    ax[1].plot(bonds[:, 0], bonds[:, 5], label="broken in shear")
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("bonds [-]")
    ax[1].legend()
    ax[1].set_title("bonds")
    if broken is not None and len(broken):
        sc = ax[2].scatter(broken[:, 1] * 1e3, broken[:, 3] * 1e3, c=broken[:, 0], s=3, cmap="viridis")
        fig.colorbar(sc, ax=ax[2], label="time of breaking [s]")
    ax[2].set_xlabel("x [mm]")
    ax[2].set_ylabel("z [mm]")
    ax[2].set_aspect("equal")
    ax[2].set_title("where bonds broke (side view)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
