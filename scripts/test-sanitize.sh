#!/usr/bin/env bash
# Builds the whole project with AddressSanitizer and UndefinedBehaviorSanitizer
# (-DFCHPS_SANITIZE=ON) in its own build folder and runs the test suite under
# them: any report (a heap overflow, a use after free, a leak, undefined
# behaviour such as a signed overflow or a bad shift) stops the program that
# made it, so the test fails and ctest prints the report.
#
# Usage: scripts/test-sanitize.sh [extra ctest arguments]
#   FCHPS_SANITIZE_BUILD_DIR  the build folder (default: build/sanitize)
#   FCHPS_SANITIZE_JOBS       parallel compile jobs (default: 1; an
#                             instrumented build needs about 2 GB per job)
#   FCHPS_SANITIZE_TESTS      a ctest -R regular expression to run a subset
#                             (default: the whole suite)
#   FCHPS_SANITIZE_TARGETS    the targets to build (default: all); e.g.
#                             "fchps fchps_parallel fchps_fuzz" with FCHPS_SANITIZE_TESTS=Fuzz
#                             runs the fuzzing harness alone, without building
#                             the GoogleTest suite
# e.g. FCHPS_SANITIZE_TESTS='Reliability|Fuzz' scripts/test-sanitize.sh for the input-facing tests only.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FCHPS_SANITIZE_BUILD_DIR:-$root/build/sanitize}"
jobs="${FCHPS_SANITIZE_JOBS:-1}"
# RelWithDebInfo: -O2 keeps the instrumented suite within reach of a short
# session, -g gives the reports file and line.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFCHPS_SANITIZE=ON -DFCHPS_BUILD_BENCH=OFF >/dev/null
if [[ -n "${FCHPS_SANITIZE_TARGETS:-}" ]]; then
  # shellcheck disable=SC2086  # a list of target names
  cmake --build "$build" -j"$jobs" --target ${FCHPS_SANITIZE_TARGETS}
else
  cmake --build "$build" -j"$jobs"
fi

# halt_on_error: the first report ends the program with a non-zero status
# (UBSan otherwise prints and goes on). detect_leaks: LeakSanitizer runs at
# exit; the suppressions name leaks inside system libraries (OpenMPI's
# initialisation keeps its buffers to the end), none of ours.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:detect_stack_use_after_return=0:strict_string_checks=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/sanitize-suppressions.txt:print_suppressions=0"
cd "$build"
args=(--output-on-failure -j2 --timeout 1500)
if [[ -n "${FCHPS_SANITIZE_TESTS:-}" ]]; then args+=(-R "$FCHPS_SANITIZE_TESTS"); fi
# The MPI tests run without LeakSanitizer: the ranks' OpenMPI allocations are
# reported from components OpenMPI has unloaded (no module name to suppress).
# AddressSanitizer and UBSan stay on for them.
status=0
exclude='Mpi'
# The install test installs every target (the Python module too): not in a subset.
if [[ -n "${FCHPS_SANITIZE_TARGETS:-}" ]]; then exclude='Mpi|fchps.install'; fi
ctest "${args[@]}" -E "$exclude" "$@" || status=$?
if [[ -z "${FCHPS_SANITIZE_TESTS:-}" ]]; then
  ASAN_OPTIONS="${ASAN_OPTIONS/detect_leaks=1/detect_leaks=0}" ctest "${args[@]}" -R 'Mpi' "$@" || status=$?
fi
exit $status
