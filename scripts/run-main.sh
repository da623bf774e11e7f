#!/usr/bin/env bash
# The README's main job: installs dependencies, builds fchps in Release, runs
# the paper's simulation 1 (or the scenario named) and draws its figures.
# Results and figures go into ./results/<scenario>/.
# Usage: scripts/run-main.sh [scenario] [fchps run options...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
build="${FCHPS_BUILD_DIR:-$root/build/release}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target fchps
scenario="${1:-sim1}"
shift || true
out="$root/results/$scenario"
status=0
"$build/app/fchps" run "$scenario" --out "$out" "$@" || status=$?
# Figures for the FCHPS scenarios (Debian's python3 has numpy and matplotlib).
if [[ -f "$out/results.csv" ]] && head -1 "$out/results.csv" | grep -q "fc.lambda_O2"; then
  case "$scenario" in
    sim1) title="Simulation 1" ;;
    sim2) title="Simulation 2" ;;
    step-20-35) title="Fig. 6: 20 -> 35 kW, 10 % model error" ;;
    *) title="" ;;
  esac
  /usr/bin/python3 "$root/scripts/plot_fchps.py" "$out" --title "$title" >/dev/null
  echo "figures: $out/*.png (index: $out/figures.md)"
fi
echo "summary: $out/summary.json"
exit $status
