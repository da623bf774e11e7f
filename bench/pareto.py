#!/usr/bin/env python3
"""Wall time against error for the FCHPS scenarios and the P2D cell discharges
(issue 17's Pareto table): each setting is run several times through the command line,
its median solve time (summary.json's wall_time_s) and median whole-process
time are reported with its steps, Jacobians, events and restarts, and its
error against a tight-tolerance reference run of the same target.

  start-up:  `fchps --help`, `fchps list`, `fchps info rc` as whole processes.
  sim1, sim2, step-20-35, step-30-35: final SOC and the filter's final SOC,
             lambda_O2 at every plateau end (absolute), lambda_O2 min and max
             (relative), the tuning cost J where the scenario has one
             (relative), against rtol = 1e-8, atol = 1e-9.
  discharge: terminal voltage at every common output time (max |dv|) and the
             capacity delivered to the cut-off (relative), against rtol = 1e-9,
             atol = 1e-11.

Usage: bench/pareto.py FCHPS [--repeat N] [--out bench/results/pareto.md]
Writes a markdown table (scripts/bench_report.py puts it into summary.md).
Standard library only; any python3 runs it.
"""
import argparse
import csv
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# (label, --set arguments); the first of each target is the default setting.
# Faster step-size growth than IDA's own (the default): fewer steps after
# restarts, less robust (bench/results/profile.md).
FAST_STEP_GROWTH = ["run.step_growth_max=10", "run.step_hold_min=0.8", "run.step_hold_max=1.2"]
SIM1 = [
    ("default (rtol 5e-4)", []),
    ("rtol 1e-3", ["run.rtol=1e-3", "run.atol=1e-5"]),
    ("rtol 2e-4", ["run.rtol=2e-4", "run.atol=2e-6"]),
    ("rtol 1e-4", ["run.rtol=1e-4", "run.atol=1e-6"]),
    ("rtol 1e-5", ["run.rtol=1e-5", "run.atol=1e-7"]),
    ("rtol 1e-6", ["run.rtol=1e-6", "run.atol=1e-8"]),
    ("rtol 1e-7", ["run.rtol=1e-7", "run.atol=1e-9"]),
    ("SPMe filter", ["ekf.model=spme"]),
    ("step growth 10x, hold 0.8-1.2", FAST_STEP_GROWTH),
    ("every Jacobian evaluated (no reuse)", ["run.jacobian_reuse_steps=0"]),
]
SIM1_REFERENCE = ["run.rtol=1e-8", "run.atol=1e-9"]  # tighter atol: the restarts' Newton stalls at round-off
TOLERANCES = {r: [f"run.rtol={r}", f"run.atol={r * 1e-2:g}"] for r in (1e-4, 1e-5, 1e-6)}
# The paper's other runs and the studies' manoeuvres (the robustness table runs on sim1).
# The tuning's searched edge: where every search of docs/studies.md ends.
TUNED_EDGE = ["power_ctrl.q_I_conv_per_A2=0.003537", "power_ctrl.q_soc=0.0485"]
# (target, title, --set arguments of every run, settings as above).
STUDIES = [
    ("sim2", "sim2 (500 s with measurement noise; limits as sim1's)", [], [
        ("default (rtol 5e-4)", []),
        ("rtol 1e-4", TOLERANCES[1e-4]),
        ("rtol 1e-5", TOLERANCES[1e-5]),
        ("rtol 1e-6", TOLERANCES[1e-6])]),
    ("step-20-35", "step-20-35 (Fig. 6: the filter with 10 % model error; limits as sim1's, the filter's SOC "
     "as the SOC)", [], [
        ("default (rtol 1e-6)", []),
        ("rtol 1e-5", TOLERANCES[1e-5]),
        ("rtol 1e-4", TOLERANCES[1e-4])]),
    ("step-30-35", "step-30-35 (the tuning manoeuvre at the paper's weights; J within 1e-3)", [], [
        ("default (rtol 1e-6)", []),
        ("rtol 1e-5", TOLERANCES[1e-5]),
        ("rtol 1e-4", TOLERANCES[1e-4])]),
    ("step-30-35", "step-30-35 at the tuning's searched edge (q_I = 0.003537, q_SOC = 0.0485; J within 1e-3)",
     TUNED_EDGE, [
        ("default (rtol 1e-6)", []),
        ("rtol 1e-5", TOLERANCES[1e-5]),
        ("rtol 1e-4", TOLERANCES[1e-4])]),
]
DISCHARGE = [
    ("default (rtol 1e-5)", []),
    ("rtol 1e-6", ["run.rtol=1e-6", "run.atol=1e-8"]),
    ("rtol 1e-4", ["run.rtol=1e-4", "run.atol=1e-6"]),
    ("rtol 1e-7", ["run.rtol=1e-7", "run.atol=1e-9"]),
    ("step growth 10x, hold 0.8-1.2", FAST_STEP_GROWTH),
    ("Jacobians formed up to 20 steps (sim1's setting)", ["run.jacobian_reuse_steps=20"]),
]
# rtol 1e-9, atol 1e-11: its capacity is within 3e-12 of a run at rtol 1e-10,
# atol 1e-11. With atol 1e-12 the 1C run sits at the residual's round-off
# floor near the cut-off (150 000 steps at stop 30; IDA_TOO_MUCH_WORK once the
# cell's affine rows were kept, which round differently).
DISCHARGE_REFERENCE = ["run.rtol=1e-9", "run.atol=1e-11"]
C_RATES = [1, 10, 40]


def run(fchps, target, sets, out):
    args = [fchps, "run", target, "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    start = time.perf_counter()
    done = subprocess.run(args, capture_output=True, text=True)
    process_s = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"pareto: {' '.join(args)} failed (exit {done.returncode}):\n{done.stderr}")
    summary = json.loads((out / "summary.json").read_text())
    return summary, process_s


def measured(fchps, target, sets, repeat, folder):
    runs = [run(fchps, target, sets, folder) for _ in range(repeat)]
    summary = runs[-1][0]
    summary["median_wall_s"] = statistics.median(r[0]["wall_time_s"] for r in runs)
    summary["median_process_s"] = statistics.median(r[1] for r in runs)
    return summary


def column(path, name):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = [h.split(" [")[0] for h in rows[0]]
    t, k = header.index("time"), header.index(name)
    return [(float(r[t]), float(r[k])) for r in rows[1:]]


def fchps_errors(s, ref):
    plateaus = sorted(k for k in ref if k.startswith("lambda_O2_plateau_end_"))
    errors = {
        "final SOC": abs(s["soc_final"] - ref["soc_final"]),
        "filter's final SOC": abs(s["ekf_soc_final"] - ref["ekf_soc_final"]),
        "lambda_O2 plateau ends": max(abs(s[k] - ref[k]) for k in plateaus),
        "lambda_O2 min, max (rel.)": max(abs(s["lambda_O2_min"] / ref["lambda_O2_min"] - 1),
                                          abs(s["lambda_O2_max"] / ref["lambda_O2_max"] - 1)),
    }
    if ref.get("lambda_cost", 0) > 0:
        errors["J (rel.)"] = abs(s["lambda_cost"] / ref["lambda_cost"] - 1)
    return errors


def discharge_errors(csv_path, ref_csv, s, ref):
    v, v_ref = dict(column(csv_path, "cell.v")), dict(column(ref_csv, "cell.v"))
    t_common = sorted(set(v) & set(v_ref))[:-1]  # the last row is each run's own cut-off
    return {
        "max abs dv [mV]": 1e3 * max(abs(v[t] - v_ref[t]) for t in t_common),
        "capacity (rel.)": abs(s["t_reached"] / ref["t_reached"] - 1),
    }


def row(label, s, errors, default):
    cells = [("**" + label + "**") if default else label, f"{1e3 * s['median_wall_s']:.1f}",
             f"{1e3 * s['median_process_s']:.0f}", str(s["steps"]), str(s["jacobian_evals"]), str(s["events"]),
             str(s["reinits"])]
    cells += [f"{e:.2g}" for e in errors.values()]
    return "| " + " | ".join(cells) + " |"


def table(title, names, rows):
    head = ["setting", "solve [ms]", "process [ms]", "steps", "Jacobians", "events", "restarts"] + names
    return [f"### {title}", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + rows + [""]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("fchps")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--out", default=str(Path(__file__).resolve().parent / "results" / "pareto.md"))
    a = p.parse_args()
    lines = ["## Wall time against error (bench/pareto.py)", "",
             f"Medians of {a.repeat} runs of `{Path(a.fchps).name} run` per setting; solve = the integration "
             "(summary.json wall_time_s), process = the whole command, start-up included. Errors against a "
             "tight-tolerance run of the same target. The default setting is in bold. Reproduce: "
             f"`bench/pareto.py build/release/app/fchps --repeat {a.repeat}`.", ""]
    # Start-up: verbs that solve nothing, as whole processes (goal: < 10 ms).
    lines += ["### Start-up (goal: `fchps --help` and `fchps list` under 10 ms)", "",
              "| command | process [ms] |", "|---|---|"]
    for verb in (["--help"], ["list"], ["info", "rc"]):
        times = []
        for _ in range(max(5, a.repeat)):
            start = time.perf_counter()
            subprocess.run([a.fchps] + verb, capture_output=True, check=True)
            times.append(time.perf_counter() - start)
        lines.append(f"| `fchps {' '.join(verb)}` | {1e3 * statistics.median(times):.1f} |")
    lines.append("")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        ref = measured(a.fchps, "sim1", SIM1_REFERENCE, 1, tmp / "sim1-ref")
        rows = []
        for i, (label, sets) in enumerate(SIM1):
            s = measured(a.fchps, "sim1", sets, a.repeat, tmp / f"sim1-{i}")
            errors = fchps_errors(s, ref)
            rows.append(row(label, s, errors, i == 0))
        lines += table("sim1 (500 s; goals: <= 50 ms solve, final SOC within 1e-4, plateau ends within 1e-3, "
                       "min/max within 1 %)", list(errors), rows)
        for k, (target, title, base, settings) in enumerate(STUDIES):
            ref = measured(a.fchps, target, base + SIM1_REFERENCE, 1, tmp / f"study{k}-ref")
            rows = []
            for i, (label, sets) in enumerate(settings):
                s = measured(a.fchps, target, base + sets, a.repeat, tmp / f"study{k}-{i}")
                errors = fchps_errors(s, ref)
                rows.append(row(label, s, errors, i == 0))
            lines += table(title, list(errors), rows)
        for c in C_RATES:
            base = [f"c_rate={c}", f"run.output_interval_s={15.0 / c:g}"]
            ref_dir = tmp / f"cell{c}-ref"
            ref = measured(a.fchps, "cell-discharge", base + DISCHARGE_REFERENCE, 1, ref_dir)
            rows = []
            for i, (label, sets) in enumerate(DISCHARGE):
                d = tmp / f"cell{c}-{i}"
                s = measured(a.fchps, "cell-discharge", base + sets, a.repeat, d)
                errors = discharge_errors(d / "results.csv", ref_dir / "results.csv", s, ref)
                rows.append(row(label, s, errors, i == 0))
            goal = " (goals: <= 3 ms solve, <= 25 ms process, within 0.5 mV and 0.05 %)" if c == 1 else ""
            lines += table(f"{c}C discharge of the default cell to 2.8 V{goal}", list(errors), rows)
    Path(a.out).write_text("\n".join(lines))
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
