#!/usr/bin/env bash
# Installs dependencies, configures, builds and runs the whole test suite.
# Usage: scripts/test.sh [extra ctest arguments]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
build="${FCHPS_BUILD_DIR:-$root/build/test}"
# Warnings are errors here: the tree builds warning-free with GCC 12 (-Wall -Wextra -Wpedantic).
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFCHPS_WERROR=ON >/dev/null
cmake --build "$build" -j2
cd "$build"
ctest --output-on-failure -j2 "$@"
