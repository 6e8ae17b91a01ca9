#!/usr/bin/env bash
# Symmetric vs unconstrained designs (issue #18, paper Fig. 12): `velum design`
# with --symmetry auto and --symmetry none on the mirror-symmetric built-in
# examples and real meshes; one row each with the planes used, #P, #A,
# distinct patterns, seam length (diagonals), Avg/Max D (%), the simulated
# verdict and the time, read from design.json.
# Usage: bench/symmetry.sh [VELUM (default build/velum)] [OUT_DIR (default a temp dir)]
#   MESHES="dome station"   only these (example names or mesh file stems)
source "$(dirname "$0")/common.sh" "$@"
examples=(hypar sail4 cone dome vault wave)
real=(station british_museum_roof xochimilco barrel_vault inspired_mesh hypar_quad)
names=${MESHES:-"${examples[*]} ${real[*]}"}
rows=()
for name in $names; do
  if [[ " ${examples[*]} " == *" $name "* ]]; then
    input=(--example "$name")
  else
    f=$(find "$data" -maxdepth 1 -name "$name.*" | head -1)
    [[ -n "$f" ]] || { echo "symmetry.sh: no mesh $name in $data" >&2; continue; }
    input=("$f")
  fi
  for sym in auto none; do
    dir="$out/$name-$sym.velum"
    set +e
    "$velum" design "${input[@]}" -o "$dir" --force --quiet --symmetry "$sym" > /dev/null 2> "$out/$name-$sym.err"
    code=$?
    set -e
    rows+=("$name|$sym|$code|$dir")
  done
done
python3 - "${rows[@]}" <<'PY'
import json, sys
print("| mesh | symmetry | planes | #P | #A | distinct | seams | Avg D | Max D | seam mismatch | valid | time s |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for row in sys.argv[1:]:
    name, sym, code, d = row.split("|")
    try:
        j = json.load(open(d + "/design.json"))
    except Exception:
        print(f"| {name} | {sym} | - | - | - | - | - | - | - | - | exit {code} | - |")
        continue
    s, y = j["summary"], j.get("symmetry", {})
    planes = len(y.get("planes", []))
    valid = "yes" if j["valid"] else "no: " + j["reason"][:60]
    print(f"| {name} | {sym} | {planes} | {s['patches']} | {s['anchors']} | {s.get('distinct_patterns', s['patches'])} | "
          f"{s['seam_length']:.2f} | {s['avg_distortion_pct']:.2f} | {s['max_distortion_pct']:.2f} | "
          f"{y.get('seam_mismatch_pct', 0):.3f}% | {valid} | {j['timings_s']['total']:.1f} |")
PY
