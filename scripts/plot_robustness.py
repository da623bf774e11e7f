#!/usr/bin/python3
"""Table 2 as a bar chart: our robustness metric beside the paper's.

Usage: /usr/bin/python3 scripts/plot_robustness.py <stem>-table.csv <out.png>
Called by `fchps robustness` and `fchps sweep merge` for robustness plans.
Needs Debian's python3-matplotlib (the python3 on PATH here has none).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(table, out):
    rows = [r for r in csv.DictReader(open(table)) if r["parameter"] != "nominal"]
    labels = [f"{r['parameter']} {r['variation']}" for r in rows]

    def values(key):
        return [float(r[key]) if r[key] not in ("", "null") else float("nan") for r in rows]

    ours, paper = values("e_pct2"), values("paper_e_pct2")
    x = range(len(rows))
    fig, ax = plt.subplots(figsize=(11, 4.5))
    ax.bar([k - 0.2 for k in x], ours, width=0.4, label="fchps")
    ax.bar([k + 0.2 for k in x], paper, width=0.4, label="paper (Table 2)")
    if "first_order_pct2" in rows[0]:
        ax.plot([k - 0.2 for k in x], values("first_order_pct2"), "k_", markersize=12, mew=2,
                label="fchps, first order (AD sensitivities)")
    ax.set_yscale("log")
    ax.set_xticks(list(x))
    ax.set_xticklabels(labels, rotation=75, fontsize=7)
    ax.set_ylabel("ē% = mean (100 ΔSOC)²  [(SOC %)²]")
    ax.set_title("SOC filter robustness: perturbed filter vs nominal filter on the same run")
    ax.grid(axis="y", which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    main(*sys.argv[1:3])
