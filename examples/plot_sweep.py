#!/usr/bin/python3
"""Plots of a what-if sweep (dibble sweep): every planting result against the first varied key,
one line per value of the second varied key (if any).

Usage: /usr/bin/python3 examples/plot_sweep.py SWEEP/sweep.csv [SWEEP/sweep.png]
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def number(s):
    try:
        return float(s)
    except ValueError:
        return None


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else "sweep/sweep.csv"
    png = sys.argv[2] if len(sys.argv) > 2 else path.rsplit("/", 1)[0] + "/sweep.png"
    with open(path) as f:
        rows = list(csv.reader(f))
    head, rows = rows[0], rows[1:]
    if not rows:
        print("no finished cases in", path)
        return
    keys = [h for h in head[1:] if "[" not in h]
    results = [h for h in head[1:] if "[" in h and not h.startswith("wall time")]
    col = {h: i for i, h in enumerate(head)}
    x_key = keys[0]
    group_key = keys[1] if len(keys) > 1 else None
    xs = [r[col[x_key]] for r in rows]
    numeric_x = all(number(x) is not None for x in xs)
    shown = [m for m in results if any(number(r[col[m]]) is not None and not math.isnan(number(r[col[m]])) for r in rows)]
    n = len(shown)
    ncol = 3
    nrow = max(1, math.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False)
    groups = sorted({r[col[group_key]] for r in rows}) if group_key else [None]
    for k, m in enumerate(shown):
        ax = axes[k // ncol][k % ncol]
        for g in groups:
            sel = [r for r in rows if g is None or r[col[group_key]] == g]
            pts = [(number(r[col[x_key]]) if numeric_x else r[col[x_key]], number(r[col[m]])) for r in sel]
            if numeric_x:
                pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{group_key} = {g}" if g else None)
        ax.set_xlabel(x_key)
        ax.set_ylabel(m)
        ax.grid(alpha=0.3)
        if group_key and k == 0:
            ax.legend(fontsize=7)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    fig.suptitle(f"dibble sweep: {len(rows)} cases ({path})")
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print("wrote", png)


if __name__ == "__main__":
    main()
