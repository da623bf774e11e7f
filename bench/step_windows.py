#!/usr/bin/env python3
"""Where a sim1 run spends its steps: the run is made with one output row per
accepted step (`run.output_steps=1`), and for each window of time the script
counts the steps and the LQ re-designs. The re-designs are found by replaying
the power split's rule on the recorded scheduling signals: a re-design when
P_load or v_st has moved by more than `threshold` (relative) from its value at
the last design, starting from the first design point. The replay sees the
signals only at the steps, and not the re-designs that a jump fires inside an
event iteration, so it finds fewer than the run's `riccati_solves`.

Usage: bench/step_windows.py FCHPS [--set KEY=VALUE ...] [--threshold 0.01]
       [--design 20e3,250] [--edges 0,40,60,...]
Standard library only; any python3 runs it.
"""
import argparse
import csv
import json
import subprocess
import sys
import tempfile
from pathlib import Path

# Windows around sim1's load steps (40, 80, ..., 200 s up; 250 s down).
EDGES = [0, 39.9, 60, 79.9, 100, 119.9, 125, 159.9, 165, 199.9, 249.9, 252, 260, 300, 500]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("fchps")
    ap.add_argument("--set", action="append", default=[], help="a setting passed to fchps run")
    ap.add_argument("--threshold", type=float, default=0.01, help="the re-design rule's relative move")
    ap.add_argument("--design", default="20e3,250", help="the first design point P_load [W], v_st [V]")
    ap.add_argument("--edges", default=",".join(str(e) for e in EDGES), help="window edges [s]")
    a = ap.parse_args()
    edges = [float(e) for e in a.edges.split(",")]
    with tempfile.TemporaryDirectory() as out:
        cmd = [a.fchps, "run", "sim1", "--out", out, "--set", "run.output_steps=1"]
        for s in a.set:
            cmd += ["--set", s]
        done = subprocess.run(cmd, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"step_windows: {' '.join(cmd)} failed:\n{done.stderr}")
        summary = json.loads((Path(out) / "summary.json").read_text())
        with open(Path(out) / "results.csv") as f:
            rows = csv.reader(f)
            header = next(rows)
            t_col, p_col, v_col = (header.index(n) for n in ("time [s]", "load.P [W]", "fc.v_st [V]"))
            samples = [(float(r[t_col]), float(r[p_col]), float(r[v_col])) for r in rows]
    last = [float(x) for x in a.design.split(",")]
    redesigns = []
    for t, p, v in samples:
        if any(abs(s - s0) > a.threshold * abs(s0) for s, s0 in zip((p, v), last)):
            last = [p, v]
            redesigns.append(t)

    def count(times, lo, hi):
        return sum(lo <= t < hi for t in times)

    times = [t for t, _, _ in samples]
    print(f"sim1: {summary['steps']} steps, {summary['reinits']} restarts, "
          f"{summary['riccati_solves']:.0f} re-designs (replayed: {len(redesigns)}); "
          f"{len(times)} rows (steps and output times)")
    print("| window [s] | rows | re-designs (replayed) |")
    print("|---|---|---|")
    for lo, hi in zip(edges[:-1], edges[1:]):
        print(f"| {lo:g}-{hi:g} | {count(times, lo, hi)} | {count(redesigns, lo, hi)} |")


if __name__ == "__main__":
    main()
