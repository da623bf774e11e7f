#!/usr/bin/env bash
# Builds in Release and runs the benchmarks; JSON goes to bench/results/,
# stamped with the commit, the CPU, the compiler and its flags; then
# scripts/bench_report.py writes bench/results/summary.md (the goals table,
# committed) and bench/results/scaling.png. Debian's libbenchmark reports
# itself as a debug build ("***WARNING*** Library was built as DEBUG"): the
# library, not our code. FCHPS_BUILD_DIR picks the build directory; extra
# arguments go to the benchmark program (e.g. --benchmark_filter=Sim1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install-deps.sh"
build="${FCHPS_BUILD_DIR:-$root/build/release}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 --target fchps_bench
commit="$(git -C "$root" describe --always --dirty 2>/dev/null || echo unknown)"  # -dirty: uncommitted changes
mkdir -p "$root/bench/results"
out="$root/bench/results/framework-$commit.json"
"$build/bench/fchps_bench" --benchmark_out="$out" --benchmark_out_format=json \
  --benchmark_context=commit="$commit" \
  --benchmark_context=flags="$(grep CMAKE_CXX_FLAGS_RELEASE: "$build/CMakeCache.txt" | cut -d= -f2)" \
  --benchmark_context=compiler="$("$(grep CMAKE_CXX_COMPILER: "$build/CMakeCache.txt" | cut -d= -f2)" --version | head -1)" \
  --benchmark_context=cpu="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')" "$@"
echo "wrote $out"
# Markdown summary and scaling plot (Debian's python3 with matplotlib).
if ! /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get install -y -qq python3-matplotlib >/dev/null || echo "bench: python3-matplotlib unavailable, no plot"
fi
/usr/bin/python3 "$root/scripts/bench_report.py" "$out" && echo "wrote $root/bench/results/summary.md and scaling.png"
