#!/usr/bin/python3
"""Plots of a coupled planting run: spindle drive torque, draft and vertical force, jaw loads and
the soil mass flow at the contact interface, with the planting phases marked (entry, lowest
point, opening, maximum opening, exit) from cup 0's tip and jaw.

Usage: /usr/bin/python3 examples/plot_planting.py out/results.h5 [out/planting.png] [--surface Z]
(Debian's /usr/bin/python3 has h5py and matplotlib from python3-h5py and python3-matplotlib.)
The soil surface defaults to the bed sensor's top at the start of planting, minus one radius.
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


def phases(t, tip_z, opening, surface):
    """Times of entry, lowest point, opening, maximum opening and exit of one cup."""
    below = tip_z < surface
    out = {}
    if below.any():
        i_in = np.argmax(below)
        out["entry"] = t[i_in]
        after = np.where(~below[i_in:])[0]
        if len(after):
            out["exit"] = t[i_in + after[0]]
    out["lowest point"] = t[np.argmin(tip_z)]
    if opening.max() > np.radians(0.5):
        out["opening"] = t[np.argmax(opening > np.radians(0.5))]
        out["max opening"] = t[np.argmax(opening >= 0.99 * opening.max())]
    return out


def m_start(f):
    return f["series/mechanism/data"][0, 0]


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    path = args[0] if args else "out/results.h5"
    png = args[1] if len(args) > 1 else path.rsplit("/", 1)[0] + "/planting.png"
    surface = None
    if "--surface" in sys.argv:
        surface = float(sys.argv[sys.argv.index("--surface") + 1])
    with h5py.File(path, "r") as f:
        m, mc = f["series/mechanism/data"][:], columns(f, "mechanism")
        flow = f["series/interface_flow/data"][:] if "series/interface_flow" in f else None
        bed = f["series/bed/data"][:] if "series/bed" in f else None
        # The soil surface before planting: 98th percentile of particle tops in the last frame before it.
        frames = sorted(f["frames"].keys())
        times = [f["frames/" + k].attrs["time"] for k in frames]
        k0 = max([i for i, tt in enumerate(times) if tt <= m_start(f)] or [0])
        g = f["frames/" + frames[k0]]
        tops = g["position"][:, 2] + g["radius"][:]
    t = m[:, 0]
    col = lambda name: m[:, mc.index(name)]
    if surface is None:
        surface = float(np.percentile(tops, 98))
    ph = phases(t, col("cup0 tip z [m]"), col("cup0 front opening [rad]"), surface)
    fig, ax = plt.subplots(2, 2, figsize=(14, 8), sharex=True)
    ax[0, 0].plot(t, col("drive torque [N m]"))
    ax[0, 0].set_ylabel("spindle drive torque [N m]")
    ax[0, 1].plot(t, col("draft force [N]"), label="draft (x)")
    ax[0, 1].plot(t, col("vertical force [N]"), label="vertical (z) on the hitch")
    ax[0, 1].set_ylabel("force of the tractor on the planter [N]")
    ax[0, 1].legend(fontsize=8)
    for side in ("front", "rear"):
        hf = np.linalg.norm(np.stack([col("cup0 %s hinge f%s [N]" % (side, c)) for c in "xyz"]), axis=0)
        ax[1, 0].plot(t, hf, label="cup 0 %s jaw hinge force [N]" % side)
        ax[1, 0].plot(t, col("cup0 %s cam torque [N m]" % side), "--", label="cup 0 %s cam torque [N m]" % side)
    ax[1, 0].legend(fontsize=8)
    ax[1, 0].set_ylabel("jaw loads")
    ax[1, 0].set_xlabel("time [s]")
    if flow is not None:
        sel = flow[:, 0] >= t[0]
        ax[1, 1].plot(flow[sel, 0], flow[sel, 1] * 1e3)
    ax[1, 1].set_ylabel("soil mass flow through the surface over the hole [g/s] (+ up)")
    ax[1, 1].set_xlabel("time [s]")
    colors = {"entry": "tab:green", "lowest point": "tab:red", "opening": "tab:orange", "max opening": "tab:purple",
              "exit": "tab:brown"}
    for a in ax.flat:
        for name, tt in ph.items():
            a.axvline(tt, color=colors[name], ls=":", lw=1)
    for name, tt in ph.items():
        ax[0, 0].text(tt, ax[0, 0].get_ylim()[1], " " + name, rotation=90, va="top", fontsize=7, color=colors[name])
    fig.suptitle("coupled planting run (cup 0); soil surface at z = %.3f m" % surface)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    print("wrote", png)
    for name, tt in ph.items():
        print("%-13s t = %.3f s" % (name, tt))


if __name__ == "__main__":
    main()
