#!/usr/bin/env bash
# Regenerates the converged reference discharge curves of the P2D cell
# (tests/data/p2d_reference_<rate>C.csv, read by
# tests/components/battery/accuracy_test.cpp; docs/battery-accuracy.md).
#
# Each curve: the Smith cell of `fchps run cell-discharge` at 1C, 5C, 10C and
# 40C from 100 % SOC to 2.8 V, on 48/48/48 finite volumes in x and 161
# radial nodes per particle with geometric spacing (centre interval 30x the
# surface one; second order, so the reference does not lean on the matched
# grid it checks), IDA at rtol 1e-9 / atol 1e-11; V at 1 s and 199 equal
# steps to 95 % of the discharge time. Then each refinement is checked:
# radial nodes doubled (321), x cells doubled (96/96/96), tolerances 10x
# tighter. The script fails unless every one moves V by < 0.1 mV.
#
# Usage: scripts/p2d_reference.sh [build dir]   (about 5 minutes on 2 cores)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
tool="$build/tests/fchps_p2d_curves"
cmake --build "$build" -j2 --target fchps_p2d_curves >/dev/null
data="$root/tests/data"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
ref_mesh=(--mesh 48,48,48,161 --spacing geometric --stretch 30)
compare() {  # reference, candidate, label: prints max |dV| and the cut-off change, fails at >= 0.1 mV
  /usr/bin/python3 - "$1" "$2" "$3" <<'PY'
import sys, numpy as np
def load(f):
    text = open(f).read()
    rows = [l for l in text.splitlines() if l and l[0] not in '#t']
    return np.array([[float(v) for v in l.split(',')] for l in rows]), float(text.split('t_cut_s=')[1].split()[0])
(a, ta), (b, tb) = load(sys.argv[1]), load(sys.argv[2])
d = np.abs(a[:, 1] - b[:, 1]) * 1e3
print(f"  {sys.argv[3]:<28} max |dV| {d.max():.4f} mV, t_cut {tb - ta:+.2e} s")
sys.exit(0 if d.max() < 0.1 else 1)
PY
}
status=0
for rate in 1 5 10 40; do
  out="$data/p2d_reference_${rate}C.csv"
  "$tool" --rate "$rate" "${ref_mesh[@]}" --rtol 1e-9 --atol 1e-11 --grid 200 --out "$out"
  echo "${rate}C: refinements against $out"
  "$tool" --rate "$rate" --times "$out" --mesh 48,48,48,321 --spacing geometric --stretch 30 --rtol 1e-9 \
    --atol 1e-11 --out "$work/r.csv" 2>/dev/null
  compare "$out" "$work/r.csv" "radial nodes 161 -> 321" || status=1
  "$tool" --rate "$rate" --times "$out" --mesh 96,96,96,161 --spacing geometric --stretch 30 --rtol 1e-9 \
    --atol 1e-11 --out "$work/x.csv" 2>/dev/null
  compare "$out" "$work/x.csv" "x cells 48 -> 96" || status=1
  "$tool" --rate "$rate" --times "$out" "${ref_mesh[@]}" --rtol 1e-10 --atol 1e-12 --out "$work/t.csv" 2>/dev/null
  compare "$out" "$work/t.csv" "rtol 1e-9 -> 1e-10" || status=1
done
exit $status
