#!/usr/bin/env bash
# Configure and build Velum (Release) into build/ with all cores.
# Usage: scripts/build.sh [BUILD_DIR] [extra cmake args...]
#   VELUM_BUILD_TARGET=velum_cli builds only the command line (what ./run needs),
#   not the tests and benchmarks (./test builds everything).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-"$root/build"}
shift || true
jobs=$(nproc 2>/dev/null || echo 2)
"$root/scripts/web.sh" "$dir"  # three.js for the editor page (velum serve)
cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$dir" -j"$jobs" ${VELUM_BUILD_TARGET:+--target "$VELUM_BUILD_TARGET"}
