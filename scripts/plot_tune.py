#!/usr/bin/python3
"""Plot one `fchps tune` output directory: convergence and the searched points.

    /usr/bin/python3 scripts/plot_tune.py DIR

Reads DIR/history.csv (one row per generation: best cost so far, best log10
weights, population mean cost) and, if present, DIR/evaluations.csv (every
evaluated point) and DIR/best.json (the paper's cost and weights). Writes
DIR/history.png with two panels:
  left:  best cost so far and population mean per generation, the paper's
         Q = diag(10, 0.143), R = 1e6 as a horizontal line;
  right: every evaluated (log10 q_I_conv, log10 q_soc) coloured by its cost,
         the paper's and the best weights marked.
Prints the written path. Exit codes: 0 ok; 2 if history.csv is missing or
empty. Needs numpy and matplotlib (Debian's /usr/bin/python3).
"""
import csv
import json
import math
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out_dir = argv[1]
    history_path = os.path.join(out_dir, "history.csv")
    if not os.path.exists(history_path):
        print(f"plot_tune.py: no {history_path}", file=sys.stderr)
        return 2
    history = read_csv(history_path)
    if not history:
        print(f"plot_tune.py: {history_path} has no rows", file=sys.stderr)
        return 2
    best = {}
    best_path = os.path.join(out_dir, "best.json")
    if os.path.exists(best_path):
        with open(best_path) as f:
            best = json.load(f)
    evaluations_path = os.path.join(out_dir, "evaluations.csv")
    points = read_csv(evaluations_path) if os.path.exists(evaluations_path) else []

    gen = np.array([int(r["generation"]) for r in history])
    best_cost = np.array([float(r["best_cost"]) for r in history])
    mean_cost = np.array([float(r["population_mean_cost"]) for r in history])
    algorithm = best.get("algorithm", "?")
    paper = best.get("paper", {})
    paper_cost = paper.get("cost")

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.8))
    ax1.semilogy(gen, best_cost, "o-", label="best so far")
    ax1.semilogy(gen, mean_cost, "s--", alpha=0.6, label="population mean (penalties included)")
    if paper_cost is not None:
        ax1.axhline(paper_cost, color="k", ls=":", label=f"paper Q = diag(10, 0.143): {paper_cost:.4g}")
    ax1.set_xlabel("generation (0 = initial population)")
    ax1.set_ylabel(r"$\int (\lambda_{O_2} - 2)^2\,dt$ [s]")
    ax1.set_title(f"{algorithm}, population {best.get('population', '?')}, seed {best.get('seed', '?')}")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=8)

    if points:
        x = np.array([float(p["log10_q_I_conv"]) for p in points])
        y = np.array([float(p["log10_q_soc"]) for p in points])
        c = np.array([float(p["cost"]) for p in points])
        ok = np.array([p["status"] == "ok" for p in points])
        sc = ax2.scatter(x[ok], y[ok], c=np.log10(c[ok]), cmap="viridis_r", s=18)
        fig.colorbar(sc, ax=ax2, label="log10 cost")
        if (~ok).any():
            ax2.scatter(x[~ok], y[~ok], marker="x", color="r", label="failed (penalised)")
    if paper:
        ax2.plot(math.log10(paper["q_I_conv_per_A2"]), math.log10(paper["q_soc"]), "k*", ms=14, label="paper")
    if "best" in best:
        ax2.plot(best["best"]["log10_q_I_conv"], best["best"]["log10_q_soc"], "r*", ms=14, label="best")
    bounds = best.get("bounds_log10", {})
    if bounds:
        ax2.set_xlim(*bounds["q_I_conv"])
        ax2.set_ylim(*bounds["q_soc"])
    ax2.set_xlabel(r"log10 $q_{I}$ [1/A$^2$]")
    ax2.set_ylabel(r"log10 $q_{SOC}$")
    ax2.set_title("evaluated weights (R = 1e6 fixed)")
    ax2.grid(True, alpha=0.3)
    ax2.legend(fontsize=8)

    fig.tight_layout()
    path = os.path.join(out_dir, "history.png")
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
