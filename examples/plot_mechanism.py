#!/usr/bin/python3
"""Plots of a `dibble mechanism` run: the tip trajectories (trochoids) against the soil surface
z = 0, and the jaw opening, drive torque and jaw hinge force over time.

Usage: /usr/bin/python3 examples/plot_mechanism.py out/results.h5 [out/mechanism.png]
(Debian's /usr/bin/python3 has h5py and matplotlib from python3-h5py and python3-matplotlib.)
"""
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def columns(f, name):
    c = f["series/" + name].attrs["columns"]
    return (c.decode() if isinstance(c, bytes) else c).split(";")


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "out/results.h5"
    png = sys.argv[2] if len(sys.argv) > 2 else path.rsplit("/", 1)[0] + "/mechanism.png"
    with h5py.File(path, "r") as f:
        main_, mcols = f["series/mechanism/data"][:], columns(f, "mechanism")
    tips = jaws = main_
    tcols = jcols = mcols
    fig, ax = plt.subplots(1, 3, figsize=(17, 4.6))
    ncups = sum(1 for c in tcols if c.endswith(" tip x [m]"))
    for k in range(ncups):
        x, z = tips[:, tcols.index("cup%d tip x [m]" % k)], tips[:, tcols.index("cup%d tip z [m]" % k)]
        ax[0].plot(x, z, lw=1, label="cup %d tip" % k)
    ax[0].axhline(0, color="saddlebrown", lw=1.5, label="soil surface")
    ax[0].set_xlabel("x (travel) [m]")
    ax[0].set_ylabel("z [m]")
    ax[0].set_aspect("equal")
    ax[0].set_title("tip trajectories")
    ax[0].legend(fontsize=8)
    t = jaws[:, 0]
    for k in range(ncups):
        ax[1].plot(t, np.degrees(jaws[:, jcols.index("cup%d front opening [rad]" % k)]), label="cup %d" % k)
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("jaw opening [deg]")
    ax[1].set_title("jaw opening (cam)")
    ax[1].legend(fontsize=8)
    ax[2].plot(main_[:, 0], main_[:, mcols.index("drive torque [N m]")], label="spindle drive torque [N m]")
    hf = np.linalg.norm(jaws[:, [jcols.index("cup0 front hinge f%s [N]" % c) for c in "xyz"]], axis=1)
    ax[2].plot(t, hf, label="cup 0 front jaw hinge force [N]")
    ax[2].set_xlabel("time [s]")
    ax[2].set_title("drive torque and jaw load")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
