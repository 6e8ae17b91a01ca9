#!/usr/bin/env bash
# The fast anchor search on large instances (issue #19: 500+ candidates):
# `velum membrane` with dense candidates on real meshes, the fast solver only.
# Per instance: candidates, anchors, evaluations (full ones), the selection's
# time and whether it stopped at its limits.
# Usage: bench/greedy.sh [VELUM (default build/velum)] [OUT_DIR (default a temp dir)]
#   INSTANCES="name|options ..."  (% = space; the mesh is a file name in the data folder)
source "$(dirname "$0")/common.sh" "$@"

default_instances="
station-free-668|station.ply%--paths%8%--anchor-spacing%0.01%--edges%free%--delta%0.02
aquadom-cable-549|aquadom.ply%--paths%20%--anchor-spacing%0.02%--edges%cable%--delta%0.02
barrel_vault-cable-1469|barrel_vault.ply%--paths%8%--anchor-spacing%0.01%--edges%cable%--delta%0.02
"
instances=${INSTANCES:-$default_instances}
printf "%-26s %10s %7s %7s %6s %10s %8s %9s\n" instance candidates anchors evals full select_s limit feasible
for inst in $instances; do
  name=${inst%%|*}
  read -r -a o <<< "${inst#*|}"
  o=(${o[@]//%/ })
  set +e
  "$velum" membrane "$data/${o[0]}" "${o[@]:1}" -o "$out/$name" --force --quiet --json > "$out/$name.json" 2> "$out/$name.err"
  set -e
  python3 - "$out/$name.json" "$name" <<'PY'
import json, sys
try:
    d = json.load(open(sys.argv[1]))
except Exception:
    print(f"{sys.argv[2]:<26} failed: see {sys.argv[1][:-5]}.err")
    sys.exit(0)
print(f"{sys.argv[2]:<26} {d['candidates']:>10} {d['anchors']:>7} {d['evaluations']:>7} {d['full_evaluations']:>6} "
      f"{d['selection_time_s']:>10.2f} {'hit' if d['hit_limit'] else '-':>8} {str(d['feasible']):>9}")
PY
done
