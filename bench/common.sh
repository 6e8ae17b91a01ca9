# Sourced by the bench scripts: VELUM (first argument, default build/velum),
# OUT_DIR (second, default a temp dir), the real meshes' folder and python3.
# Usage inside a script: source "$(dirname "$0")/common.sh" "$@"
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
velum=${1:-"$root/build/velum"}
out=${2:-$(mktemp -d)}
data=${VELUM_DATA_DIR:-"$root/../shared/data/meshes"}
mkdir -p "$out"
command -v python3 >/dev/null || { echo "$(basename "$0") needs python3 (Debian package python3)" >&2; exit 2; }
