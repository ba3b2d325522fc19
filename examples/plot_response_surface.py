#!/usr/bin/python3
"""Plots of a response-surface fit (dibble calibrate fit): the surface over factor pairs with the
other factors at their centre (like the seed's Fig. 4), predicted vs actual, and residuals by run.

Usage: /usr/bin/python3 examples/plot_response_surface.py FIT_DIR [PAIRS]
PAIRS: e.g. AB,AD,BC,CD (default: every pair, at most 6). Writes FIT_DIR/surfaces.png and
FIT_DIR/diagnostics.png.
"""
import csv
import itertools
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def load(fit_dir):
    with open(fit_dir + "/fit.csv") as f:
        lines = f.read().splitlines()
    factors = []
    for tok in lines[0].split("factors", 1)[1].split():
        letter, rest = tok.split("=", 1)
        key, lo, hi = rest.rsplit(":", 2)
        factors.append((letter, key, float(lo), float(hi)))
    rows = list(csv.reader(lines[1:]))
    k = len(factors)
    terms = [([int(e) for e in r[1 : 1 + k]], float(r[1 + k])) for r in rows[1:]]
    with open(fit_dir + "/runs.csv") as f:
        runs = list(csv.DictReader(f))
    return factors, terms, runs


def predict(terms, x):
    y = 0.0
    for e, c in terms:
        t = c
        for i, p in enumerate(e):
            t = t * x[i] ** p
        y = y + t
    return y


def main():
    fit_dir = sys.argv[1] if len(sys.argv) > 1 else "calibration"
    factors, terms, runs = load(fit_dir)
    k = len(factors)
    letters = [f[0] for f in factors]
    if len(sys.argv) > 2:
        pairs = [(letters.index(p[0]), letters.index(p[1])) for p in sys.argv[2].split(",")]
    else:
        pairs = list(itertools.combinations(range(k), 2))[:6]
    fig = plt.figure(figsize=(5 * len(pairs), 4.2))
    g = np.linspace(-1, 1, 41)
    for n, (i, j) in enumerate(pairs):
        ax = fig.add_subplot(1, len(pairs), n + 1, projection="3d")
        X, Y = np.meshgrid(g, g)
        x = [np.zeros_like(X) for _ in range(k)]
        x[i], x[j] = X, Y
        Z = predict(terms, x)
        ai = factors[i][2] + (X + 1) / 2 * (factors[i][3] - factors[i][2])
        aj = factors[j][2] + (Y + 1) / 2 * (factors[j][3] - factors[j][2])
        ax.plot_surface(ai, aj, Z, cmap="viridis", linewidth=0, alpha=0.9)
        ax.set_xlabel(f"{letters[i]}: {factors[i][1]}", fontsize=7)
        ax.set_ylabel(f"{letters[j]}: {factors[j][1]}", fontsize=7)
        ax.set_zlabel("response", fontsize=7)
        ax.set_title(f"{letters[i]}{letters[j]} (others at centre)", fontsize=9)
    fig.tight_layout()
    fig.savefig(fit_dir + "/surfaces.png", dpi=100)
    actual = np.array([float(r["actual"]) for r in runs])
    pred = np.array([float(r["predicted"]) for r in runs])
    stud = np.array([float(r["external studentised"]) for r in runs])
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(actual, pred, "o")
    lim = [min(actual.min(), pred.min()), max(actual.max(), pred.max())]
    ax[0].plot(lim, lim, "k--", lw=0.8)
    ax[0].set_xlabel("actual")
    ax[0].set_ylabel("predicted")
    ax[0].set_title("predicted vs actual")
    runs_i = np.arange(1, len(runs) + 1)
    ok = np.isfinite(stud)
    ax[1].bar(runs_i[ok], stud[ok])
    ax[1].axhline(3.5, color="r", lw=0.8)
    ax[1].axhline(-3.5, color="r", lw=0.8)
    ax[1].set_xlabel("run")
    ax[1].set_ylabel("externally studentised residual")
    ax[1].set_title("residuals by run (leverage-1 runs omitted)")
    fig.tight_layout()
    fig.savefig(fit_dir + "/diagnostics.png", dpi=100)
    print("wrote", fit_dir + "/surfaces.png", fit_dir + "/diagnostics.png")


if __name__ == "__main__":
    main()
