#!/usr/bin/env bash
# Sanitizer pass of the test suite: builds the library stages and their unit
# tests with AddressSanitizer + UndefinedBehaviorSanitizer (-O1, no benchmarks,
# no command line) and runs them with LeakSanitizer on. The end-to-end tests
# (tests/cli, tests/faults: they run the real binary and are slow) are left to
# the normal build. Called by ./test; VELUM_SKIP_SANITIZE=1 skips it (local runs
# only: CI always runs it).
# Usage: scripts/sanitize.sh [BUILD_DIR]   (default build-asan/)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-"$root/build-asan"}
if [[ "${VELUM_SKIP_SANITIZE:-0}" == 1 && "${CI:-}" != true ]]; then
  echo "velum sanitize: skipped (VELUM_SKIP_SANITIZE=1)" >&2
  exit 0
fi
jobs=$(nproc 2>/dev/null || echo 2)

# Every tests/<stage>/ with sources, except the ones that drive the binary
# and those of VELUM_SANITIZE_SKIP (default: report, whose tests render the
# report in a browser and draw previews: 145 s of CPU under the sanitizers,
# the largest share, for writers of text and pixels that the normal build
# tests; and run, the whole of `velum design` over the other stages, which
# links the report stage and draws its previews too; VELUM_SANITIZE_SKIP=''
# keeps them). VELUM_SANITIZE_STAGES="core mesh ..."
# picks a subset, e.g. to save CI time.
skip=${VELUM_SANITIZE_SKIP-report run}
stages=()
for d in "$root"/tests/*/; do
  s=$(basename "$d")
  [[ "$s" == cli || "$s" == faults ]] && continue
  [[ " $skip " == *" $s "* ]] && continue
  [[ -n "${VELUM_SANITIZE_STAGES:-}" && " $VELUM_SANITIZE_STAGES " != *" $s "* ]] && continue
  compgen -G "$d*.cpp" >/dev/null && stages+=("$s")
done
targets=("${stages[@]/#/test_}")
labels="^($(IFS='|'; echo "${stages[*]}"))\$"

start=$SECONDS
# -O1 keeps the instrumented code reasonably fast; -g1 gives file:line in the
# stacks; asserts stay on (Eigen's index checks) except CGAL's costly ones.
cmake -S "$root" -B "$dir" -DVELUM_SANITIZE=ON -DVELUM_BUILD_BENCH=OFF -DVELUM_PYTHON=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DCGAL_NDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" >/dev/null
cmake --build "$dir" -j"$jobs" --target "${targets[@]}"
echo "velum sanitize: built ${targets[*]} in $((SECONDS - start)) s" >&2

export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:check_initialization_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
supp="$root/scripts/lsan.supp"
[[ -f "$supp" ]] && export LSAN_OPTIONS="suppressions=$supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
cd "$dir"
# The designs of whole real meshes (tests named *Real*) run in the normal
# build only: under the sanitizers they took 5-10x longer, several minutes of
# CI, and the same code paths run here on the small generated meshes (the
# mesh readers also under the fuzzers). VELUM_SANITIZE_EXCLUDE='' keeps them.
exclude=${VELUM_SANITIZE_EXCLUDE-Real}
echo "velum sanitize: running the tests labelled $labels${exclude:+ except those matching $exclude}" >&2
ctest --output-on-failure -j"$jobs" -L "$labels" ${exclude:+-E "$exclude"}
