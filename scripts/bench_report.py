#!/usr/bin/python3
"""Goals table, full results table and scaling plot from a Google Benchmark JSON file.

Usage: /usr/bin/python3 scripts/bench_report.py bench/results/framework-<commit>.json
Writes bench/results/summary.md (committed: stamp, the issue's goals beside the
measurements, abstraction-cost ratios, every benchmark, then
bench/results/profile.md, the hand-written "where the time goes") and
bench/results/scaling.png next to the input. Needs Debian's python3-matplotlib
for the plot (the python3 on PATH here has no numpy/matplotlib).

Times are CPU times unless marked: every benchmark is single-threaded, and
on a shared machine the wall time also counts the other jobs.
"""
import json
import math
import sys
from pathlib import Path


def fit_exponent(pts):
    """Least-squares slope of log(y) against log(x)."""
    xs = [math.log(p[0]) for p in pts]
    ys = [math.log(p[1]) for p in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def ms(row):
    """CPU time of a row in milliseconds."""
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[row["time_unit"]]
    return row["cpu_time"] * scale


def fmt_ms(x):
    return f"{x:.3g} ms" if x >= 0.01 else f"{x * 1e3:.3g} us"


def main(path):
    path = Path(path)
    data = json.loads(path.read_text())
    ctx = data.get("context", {})
    rows = [r for r in data["benchmarks"] if r.get("run_type", "iteration") == "iteration"]
    by = {r["name"]: r for r in rows}

    def get(name):
        return by.get(name)

    goals = []  # (goal, measured, status)
    # 1. sim1 end to end.
    sims = [r for r in rows if r["name"].startswith("BM_Sim1/")]
    if sims:
        best = min(sims, key=ms)
        t = ms(best)
        rtf = 500e3 / t
        goals.append((f"sim1 (500 s, {best.get('unknowns', 0):.0f} unknowns) >= 10 000x real time, i.e. <= 50 ms",
                      f"{t:.0f} ms = {rtf:.0f}x real time ({best.get('label', '')}; "
                      + ", ".join(f"{r.get('label', '')} {ms(r):.0f} ms" for r in sims) + ")",
                      "met" if t <= 50 else f"missed, {t / 50:.1f}x too slow"))
    # 2. 300-state 1C discharge.
    cell = get("BM_CellDischarge1C/0")
    if cell:
        t = ms(cell)
        goals.append(("300-state (443-unknown) 1C discharge to 2.8 V in at most 3 ms (issue 17; issue 8 asked for a few, the best published ~3 ms for 301 eqs)",
                      f"{t:.1f} ms ({cell.get('steps', 0):.0f} steps, capacity {cell.get('capacity_Ah', 0):.4f} Ah)",
                      "met" if t <= 3 else f"missed, {t / 3:.1f}x too slow"))
    # 3. KLU vs dense at >= 3000 unknowns.
    k60, d60 = get("BM_FactorAndSolve/60/0"), get("BM_FactorAndSolve/60/1")
    if k60 and d60:
        ratio = ms(d60) / ms(k60)
        run_line = ""
        k30, d30 = get("BM_LinearSolver/30/0"), get("BM_LinearSolver/30/2")
        if k30 and d30:
            run_line = f"; whole Heat2D 30x30 runs (900 unknowns): dense / KLU = {ms(d30) / ms(k30):.0f}x"
        goals.append(("KLU >= 10x dense LU at >= 3 000 unknowns",
                      f"Heat2D 60x60 (3 600 unknowns), one factorisation + solve: KLU {fmt_ms(ms(k60))}, "
                      f"dense {fmt_ms(ms(d60))}: {ratio:.0f}x{run_line}",
                      "met" if ratio >= 10 else "missed"))
    # 4. Scaling exponents.
    fits = []
    scal = [(r["unknowns"], ms(r)) for r in rows if r["name"].startswith("BM_CellDischarge1C/") and "unknowns" in r]
    if len(scal) >= 2:
        fits.append(("1C discharge, mesh refinement", fit_exponent(scal), scal))
    string = [(r["unknowns"], ms(r) / 600.0) for r in rows  # 600 simulated seconds per run
              if r["name"].startswith("BM_SeriesStringScaling/") and "unknowns" in r]
    if len(string) >= 2:
        fits.append(("series string of 1-64 cells, per simulated second", fit_exponent(string), string))
    heat = [(r["unknowns"], ms(r)) for r in rows
            if r["name"].startswith("BM_LinearSolver/") and r["name"].endswith("/0")]
    if len(heat) >= 2:
        fits.append(("Heat2D runs, KLU-AMD", fit_exponent(heat), heat))
    if fits:
        goals.append(("cost growing as N^<=1.15",
                      "; ".join(f"{name}: N^{slope:.2f}" for name, slope, _ in fits),
                      ", ".join(f"{name.split(',')[0]} {'met' if slope <= 1.15 else 'missed'}" for name, slope, _ in fits)))
    # 5. Abstraction cost.
    ratios = []
    pairs = [("residual", "BM_AbstractionCostEval/0", "BM_AbstractionCostEval/1"),
             ("Jacobian (AD vs hand-written)", "BM_AbstractionCostEval/2", "BM_AbstractionCostEval/3"),
             ("1C discharge, same start, same 7 roots", "BM_AbstractionCostDischarge/0", "BM_AbstractionCostDischarge/1"),
             ("1C discharge vs flat with the cut-off root only", "BM_AbstractionCostDischarge/0",
              "BM_AbstractionCostDischarge/2"),
             ("1C discharge vs flat from its own start", "BM_AbstractionCostDischarge/0", "BM_AbstractionCostDischarge/3")]
    for what, a, f in pairs:
        ra, rf = get(a), get(f)
        if ra and rf:
            per_step = ""
            if "steps" in ra and "steps" in rf:
                per_step = f"{(ms(ra) / ra['steps']) / (ms(rf) / rf['steps']):.2f}"
            ratios.append((what, ms(ra), ms(rf), ms(ra) / ms(rf), per_step, ra, rf))
    disc = next((r for r in ratios if r[0].startswith("1C discharge, same")), None)
    if disc:
        goals.append(("framework overhead <= 1.3x the flat hand-written baseline",
                      f"1C discharge {disc[3]:.2f}x ({disc[1]:.1f} vs {disc[2]:.1f} ms); residual "
                      + "; ".join(f"{r[3]:.1f}x" for r in ratios[:1]) + "; Jacobian "
                      + "; ".join(f"{r[3]:.1f}x" for r in ratios[1:2]),
                      "met for the whole run" if disc[3] <= 1.3 else "missed"))

    out = ["# Benchmark summary (issue 8)", "",
           "Written by `scripts/bench_report.py` from the JSON of `scripts/bench.sh`; "
           "do not edit by hand (the last sections come from `bench/results/pareto.md`, written by `bench/pareto.py`, "
           "and `bench/results/profile.md`).", "",
           f"- commit: `{ctx.get('commit', '?')}`, run {ctx.get('date', '?')}",
           f"- machine: {ctx.get('cpu', '?').strip()}, {ctx.get('num_cpus', '?')} CPUs at "
           f"{ctx.get('mhz_per_cpu', '?')} MHz, host {ctx.get('host_name', '?')}",
           f"- compiler: {ctx.get('compiler', '?')}, flags `{ctx.get('flags', '?')}` (CMAKE_BUILD_TYPE=Release)",
           f"- Google Benchmark library build type: {ctx.get('library_build_type', '?')} "
           "(Debian's libbenchmark-dev reports itself as a debug build: the library, not our code; "
           "our code is the Release build above)",
           "- times: CPU time of one run of each benchmark (single-threaded code; the machine is shared, "
           "wall times vary by +-30 % and more while other jobs run)", "",
           "## Goals of issues 8 and 17", "", "| goal | measured | where it stands |", "|---|---|---|"]
    out += [f"| {g} | {m} | {s} |" for g, m, s in goals]
    if ratios:
        out += ["", "## Abstraction cost: component-assembled vs flat hand-written P2D", "",
                "Same mesh (12/12/12, r = 11), equations and parameters; the flat model folds the "
                "circuit in (436 unknowns against 443: the constant current and the ground), has an analytic "
                "Jacobian and drives IDA + KLU directly (`bench/flat_p2d.{hpp,cpp}`). `fchps_flat_p2d_check` "
                "(ctest) checks that its residual and Jacobian equal the assembled ones by name.", "",
                "| what | assembled | flat | ratio | ratio per step |", "|---|---|---|---|---|"]
        for what, a, f, ratio, per_step, ra, rf in ratios:
            extra = ""
            if "steps" in ra:
                extra = f" ({ra['steps']:.0f} / {rf['steps']:.0f} steps)"
            out.append(f"| {what}{extra} | {fmt_ms(a)} | {fmt_ms(f)} | {ratio:.2f} | {per_step} |")
    if fits:
        out += ["", "## Scaling", "", "![time against size](scaling.png)", ""]
        for name, slope, pts in fits:
            out.append(f"- {name}: time ~ N^{slope:.2f} over {len(pts)} sizes "
                       f"({', '.join(f'{int(n)}: {fmt_ms(t)}' for n, t in sorted(pts))})")
    out += ["", "## Every benchmark", "", "| benchmark | label | CPU time | wall time | counters |",
            "|---|---|---|---|---|"]
    skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads", "iterations", "real_time",
            "cpu_time", "time_unit", "label", "family_index", "per_family_instance_index", "aggregate_name",
            "aggregate_unit"}
    for r in rows:
        counters = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                             for k, v in r.items() if k not in skip)
        out.append(f"| {r['name']} | {r.get('label', '')} | {r['cpu_time']:.4g} {r['time_unit']} | "
                   f"{r['real_time']:.4g} {r['time_unit']} | {counters} |")
    # Hand-written and separately measured sections: the wall-time-against-error
    # table (bench/pareto.py) and where the time goes (profile.md).
    for section in ("pareto.md", "profile.md"):
        extra = path.parent / section
        if extra.exists():
            out += ["", extra.read_text().rstrip()]
    (path.parent / "summary.md").write_text("\n".join(out) + "\n")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: install python3-matplotlib for the plot", file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, slope, pts in fits:
        pts = sorted(pts)
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{name} (N^{slope:.2f})")
    if fits:
        n0, t0 = sorted(fits[0][2])[0]
        xs = [n0, n0 * 30]
        ax.loglog(xs, [t0 * (x / n0) ** 1.15 for x in xs], "k--", lw=0.8, label="goal: N^1.15")
    ax.set_xlabel("unknowns")
    ax.set_ylabel("CPU time [ms] (series string: per simulated s)")
    ax.set_title(f"fchps scaling, commit {ctx.get('commit', '?')}", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path.parent / "scaling.png", dpi=100)


if __name__ == "__main__":
    main(sys.argv[1])
