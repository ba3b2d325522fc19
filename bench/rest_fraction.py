#!/usr/bin/python3
"""How much of a run's soil is at rest, frame by frame: the reach of skipping work for particles at
rest (issue #17's idea) before anyone builds it.

A particle counts as at rest below a speed threshold when both its speed and its surface speed from
spin (|omega| r) are below it. A sleeping scheme (a particle frozen while it and its neighbours are
at rest, woken by any touch) could skip at most that fraction of the particle work of a frame;
bonded soil transmits the tool's push through its bonds, so this is the number to look at first.

usage: /usr/bin/python3 bench/rest_fraction.py RESULTS.h5 [THRESHOLD [m/s] ...]
"""
import sys

import h5py
import numpy as np


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    path = sys.argv[1]
    try:
        th = [float(x) for x in sys.argv[2:]] or [1e-4, 1e-3, 1e-2]
    except ValueError as e:
        sys.exit(f"{path}: thresholds must be speeds in m/s: {e}")
    if not all(x > 0 for x in th):
        sys.exit(f"{path}: thresholds must be positive speeds in m/s, got {th}")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        sys.exit(f"{path}: cannot open as HDF5 ({e})")
    if "frames" not in f:
        sys.exit(f"{path}: no group 'frames' (a dibble results file has one per frame)")
    print("time [s],particles," + ",".join(f"at rest below {t:g} m/s [-]" for t in th))
    for k in sorted(f["frames"].keys()):
        g = f["frames"][k]
        missing = [n for n in ("velocity", "angular_velocity", "radius") if n not in g]
        if missing:
            sys.exit(f"{path}: frame {k} lacks {', '.join(missing)} (a dibble results frame has all three)")
        v = np.linalg.norm(g["velocity"][:], axis=1)
        spin = np.linalg.norm(g["angular_velocity"][:], axis=1) * g["radius"][:]
        s = np.maximum(v, spin)
        t = g.attrs.get("time", float("nan"))
        print(f"{t:.4f},{len(s)}," + ",".join(f"{np.mean(s < x):.3f}" for x in th))


if __name__ == "__main__":
    try:
        main()
    except BrokenPipeError:  # piped into head: the reader has what it wanted
        sys.exit(0)
