#!/usr/bin/python3
"""Markdown summary and a scaling plot from a Google Benchmark JSON file.

Usage: /usr/bin/python3 scripts/bench_report.py bench/results/framework-<commit>.json
Writes <json>.md and <json>-scaling.png next to the input. Needs Debian's
python3-matplotlib (the python3 on PATH here has no numpy/matplotlib).
"""
import json
import math
import sys
from pathlib import Path

GOALS = {
    "BM_CellDischarge1C/0": "goal: a few ms (best published P2D: ~3 ms for 301 equations)",
    "BM_LinearSolver/60/0": "goal: KLU >= 10x dense LU at >= 3000 unknowns",
    "BM_SeriesStringScaling": "goal: cost growing as N^<=1.15",
}


def main(path):
    data = json.loads(Path(path).read_text())
    ctx = data.get("context", {})
    rows = data["benchmarks"]
    out = [f"# Benchmarks {Path(path).name}", "",
           f"- machine: {ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz",
           f"- commit: {ctx.get('commit', '?')}, flags: {ctx.get('flags', '?')}",
           f"- library build type reported by Google Benchmark: {ctx.get('library_build_type', '?')} (Debian's package; not our code)",
           "", "| benchmark | label | time | unit | counters | goal |", "|---|---|---|---|---|---|"]
    for r in rows:
        counters = {k: v for k, v in r.items() if k not in (
            "name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations",
            "real_time", "cpu_time", "time_unit", "label", "family_index", "per_family_instance_index",
            "aggregate_name", "aggregate_unit")}
        text = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in counters.items())
        goal = next((g for key, g in GOALS.items() if r["name"].startswith(key)), "")
        out.append(f"| {r['name']} | {r.get('label', '')} | {r['real_time']:.4g} | {r['time_unit']} | {text} | {goal} |")
    # Fitted exponents: log(time) against log(unknowns) for the scaling families.
    fits = []
    for family in ("BM_CellDischarge1C", "BM_SeriesStringScaling", "BM_LinearSolver"):
        pts = [(r["unknowns"], r["real_time"]) for r in rows
               if r["name"].startswith(family) and "unknowns" in r and (family != "BM_LinearSolver" or r["name"].endswith("/0"))]
        if len(pts) >= 2:
            xs = [math.log(p[0]) for p in pts]
            ys = [math.log(p[1]) for p in pts]
            mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
            slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
            fits.append((family, slope, pts))
            out.append("")
            out.append(f"Fitted exponent for {family}: time ~ N^{slope:.2f} over {len(pts)} sizes")
    Path(str(path) + ".md").write_text("\n".join(out) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: install python3-matplotlib for the plot", file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    for family, slope, pts in fits:
        pts.sort()
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{family} (N^{slope:.2f})")
    ax.set_xlabel("unknowns")
    ax.set_ylabel("time per run [unit of the benchmark]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(str(path) + "-scaling.png", dpi=120)


if __name__ == "__main__":
    main(sys.argv[1])
