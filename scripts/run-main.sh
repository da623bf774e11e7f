#!/usr/bin/env bash
# The README's main job: installs dependencies, builds fchps in Release and
# runs the flagship scenario, writing results into ./results/<scenario>/.
# Usage: scripts/run-main.sh [scenario] [fchps run options...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
build="${FCHPS_BUILD_DIR:-$root/build/release}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target fchps
scenario="${1:-rlc}"
shift || true
"$build/systems/fchps" run "$scenario" --out "$root/results/$scenario" "$@"
