#!/usr/bin/env bash
# Large input benchmark: `velum design` on a ~200k-face mesh (the canopy
# example at resolution 320, written as an ascii PLY and read back),
# with peak memory (maximum resident set size) and wall time from
# /usr/bin/time -v. The working-mesh logic remeshes inputs above its vertex
# budget, so the long stages run on a coarser mesh; this measures what the
# full-size input itself costs (reading, cleaning, remeshing, measuring the
# result against it).
# Usage: bench/large_input.sh [VELUM_BINARY (default build/velum)] [RESOLUTION (default 320)]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
velum=${1:-"$root/build/velum"}
res=${2:-320}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[[ -x /usr/bin/time ]] || { echo "needs /usr/bin/time (Debian package time)" >&2; exit 2; }

"$velum" example canopy --resolution "$res" -o "$tmp/big.ply"
"$velum" info "$tmp/big.ply" | head -3

measure() {  # label, command...
  local label=$1
  shift
  set +e
  /usr/bin/time -v "$@" >"$tmp/out.txt" 2>"$tmp/time.txt"
  local code=$?
  set -e
  local rss wall
  rss=$(sed -n 's/^\s*Maximum resident set size (kbytes): //p' "$tmp/time.txt")
  wall=$(sed -n 's/^\s*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$tmp/time.txt")
  printf '%-28s exit %d  peak RSS %6d MiB  wall %s\n' "$label" "$code" "$((rss / 1024))" "$wall"
  grep -E "error|working|wrote" "$tmp/time.txt" | grep -v "^\s" | head -3 || true
}

measure "info" "$velum" info "$tmp/big.ply"
measure "design (defaults)" "$velum" design "$tmp/big.ply" -o "$tmp/out.velum" --json
measure "design --max-faces 100000" "$velum" design "$tmp/big.ply" -o "$tmp/out2.velum" --max-faces 100000
