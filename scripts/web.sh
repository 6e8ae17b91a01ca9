#!/usr/bin/env bash
# The editor page's three.js (velum serve), from the npm registry at the
# versions of web/package-lock.json, into BUILD_DIR/web/three/. Nothing is
# fetched when that copy is already there for the same lock file.
# Usage: scripts/web.sh BUILD_DIR
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: scripts/web.sh BUILD_DIR}
deps="$build/web-deps" out="$build/web/three"
if [[ -f "$out/three.module.js" && -f "$deps/package-lock.json" ]] && cmp -s "$root/web/package-lock.json" "$deps/package-lock.json"; then
  exit 0
fi
if ! command -v npm >/dev/null; then
  echo "velum web: npm is missing (scripts/setup.sh installs it); velum serve will say its page is incomplete" >&2
  [[ "${CI:-}" == true ]] && exit 1
  exit 0
fi
mkdir -p "$deps" "$out/addons/controls"
cp "$root/web/package.json" "$root/web/package-lock.json" "$deps/"
echo "velum web: fetching three.js from the npm registry (web/package-lock.json)" >&2
(cd "$deps" && npm ci --no-audit --no-fund --loglevel=error >&2)
src="$deps/node_modules/three"
cp "$src/build/three.module.js" "$src/build/three.core.js" "$src/LICENSE" "$out/"
cp "$src/examples/jsm/controls/OrbitControls.js" "$out/addons/controls/"
