#!/usr/bin/env python3
"""LIGGGHTS data file (atom_style granular) of a dibble results file's first frame: the same
particles (positions, radii), so that both codes start a benchmark from identical particles.
Usage: h5_to_data.py results.h5 out.data DENSITY XLO XHI YLO YHI ZLO ZHI   (one material: its density)"""
import sys

import h5py

src, out, rho = sys.argv[1], sys.argv[2], float(sys.argv[3])
box = [float(v) for v in sys.argv[4:10]]
with h5py.File(src, "r") as f:
    frames = sorted(f["frames"].keys())
    if not frames:
        sys.exit(f"{src}: no frames (run it with a frame at t = 0)")
    g = f["frames"][frames[0]]
    x, r = g["position"][()], g["radius"][()].reshape(-1)
with open(out, "w") as o:
    o.write(f"LIGGGHTS data file from {src} ({frames[0]})\n\n{len(r)} atoms\n1 atom types\n\n")
    o.write(f"{box[0]!r} {box[1]!r} xlo xhi\n{box[2]!r} {box[3]!r} ylo yhi\n{box[4]!r} {box[5]!r} zlo zhi\n\nAtoms\n\n")
    for k in range(len(r)):
        o.write(f"{k + 1} 1 {2 * r[k]!r} {rho!r} {x[k][0]!r} {x[k][1]!r} {x[k][2]!r}\n")
print(f"{out}: {len(r)} particles")
