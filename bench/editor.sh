#!/usr/bin/env bash
# The editor's response times (issue 23): `velum serve` on real meshes, then
# over HTTP the preview of a pin (the membrane its anchors hold, at once:
# solve time and round trip), two anchor pins, a vertex near the middle (pin) and the boundary
# vertex farthest from every anchor (edge), each undone, then the edge pin
# redone; an added seam across the middle and the removal of a seam the
# design chose, each undone; and the state the page loads. For each: the round trip (curl,
# request to last byte) and the server's design time (solve_s), whether the
# layout was kept (kept: yes/no), with the state's size.
# Usage: bench/editor.sh [VELUM] [OUT_DIR]     (MESHES="station barrel_vault" to choose)
source "$(dirname "$0")/common.sh" "$@"
meshes=${MESHES:-"sail4 station british_museum_roof barrel_vault"}
printf "%-20s %6s %7s %9s %9s %8s %5s %8s %5s %8s %8s %8s %5s %9s %5s %8s\n" mesh faces first_s preview_s prev_rt_s pin_rt_s kept edge_rt_s kept undo_rt_s redo_rt_s seam_rt_s kept unseam_rt kept state_MB
for m in $meshes; do
  if [[ $m == sail4 ]]; then input=(--example sail4); else input=("$data/$m.ply"); fi
  log="$out/$m.serve.log"
  "$velum" serve "${input[@]}" -q --port 0 --no-simulate -o "$out/$m.velum" >"$out/$m.url" 2>"$log" &
  pid=$!
  start=$(date +%s.%N)
  for _ in $(seq 600); do [[ -s "$out/$m.url" ]] && break; sleep 0.2; done
  first=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.2f}')" "$start" "$(date +%s.%N)")
  url=$(head -1 "$out/$m.url")
  curl -s "${url}api/state" -o "$out/$m.state.json"
  read -r v e sa sm sb us ta tm tb < <(python3 - "$out/$m.state.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); V = s["vertices"]; n = len(V) // 3
cx = sum(V[0::3]) / n; cy = sum(V[1::3]) / n; taken = set(s["anchor_vertex"])
d2 = lambda i, j: sum((V[3*i+k] - V[3*j+k]) ** 2 for k in range(3))
middle = min((i for i in range(n) if i not in taken), key=lambda i: (V[3*i]-cx)**2 + (V[3*i+1]-cy)**2)
boundary = set(s["view"]["boundary"]) - taken
edge = max(boundary, key=lambda i: min(d2(i, a) for a in taken)) if taken else min(boundary)
# An added seam across at 35% (else 15%) of the depth (y): boundary to boundary through the middle.
ys = V[1::3]; h = 0.05 * (max(ys) - min(ys))
def across(f):
    y = min(ys) + f * (max(ys) - min(ys))
    near = [i for i in set(s["view"]["boundary"]) if abs(V[3*i+1] - y) < h]
    a = min(near, key=lambda i: V[3*i]); b = max(near, key=lambda i: V[3*i])
    return a, min(range(n), key=lambda i: (V[3*i]-cx)**2 + (V[3*i+1]-y)**2), b
a, mid, b = across(0.35)
a2, mid2, b2 = across(0.15)
# A seam the design chose, by a vertex a quarter along the drawn seam edges (-1: none).
seams = s["view"]["seams"]; un = seams[len(seams) // 4 * 2] if seams else -1
print(middle, edge, a, mid, b, un, a2, mid2, b2)
PY
)
  rt() { curl -s -o "$out/$m.answer.json" -w "%{time_total}" -X POST -H 'Content-Type: application/json' "${url}api/$1" -d "${2:-}"; }
  kept() { python3 -c "import json,sys; d = json.load(open(sys.argv[1])); print('refused' if 'error' in d else 'yes' if d['layout'].startswith('the layout') else 'no')" "$out/$m.answer.json"; }
  preview=$(rt preview "{\"op\": \"pin_anchor\", \"vertex\": $v}")
  preview_solve=$(python3 -c "import json,sys; print(f\"{json.load(open(sys.argv[1]))['solve_s']:.3f}\")" "$out/$m.answer.json")
  pin=$(rt edit "{\"op\": \"pin_anchor\", \"vertex\": $v}"); pin_kept=$(kept)
  rt undo >/dev/null
  edge=$(rt edit "{\"op\": \"pin_anchor\", \"vertex\": $e}"); edge_kept=$(kept)
  undo=$(rt undo)
  redo=$(rt redo)
  rt undo >/dev/null
  seam=$(rt edit "{\"op\": \"add_seam\", \"vertices\": [$sa, $sm, $sb]}"); seam_kept=$(kept)
  if [[ $seam_kept == refused ]]; then  # it met the boundary (a hole) on the way: nearer the edge
    seam=$(rt edit "{\"op\": \"add_seam\", \"vertices\": [$ta, $tm, $tb]}"); seam_kept=$(kept)
  fi
  [[ $seam_kept == refused ]] || rt undo >/dev/null
  unseam=0; unseam_kept=-
  if [[ $us -ge 0 ]]; then
    unseam=$(rt edit "{\"op\": \"remove_seam\", \"vertex\": $us}"); unseam_kept=$(kept)
    rt undo >/dev/null
  fi
  faces=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['view']['faces']) // 3)" "$out/$m.state.json")
  size=$(python3 -c "import os,sys; print(f'{os.path.getsize(sys.argv[1]) / 1e6:.2f}')" "$out/$m.state.json")
  printf "%-20s %6s %7s %9s %9.3f %8.2f %5s %8.2f %5s %8.3f %8.3f %8.2f %5s %9.2f %5s %8s\n" "$m" "$faces" "$first" "$preview_solve" "$preview" "$pin" "$pin_kept" "$edge" "$edge_kept" "$undo" "$redo" "$seam" "$seam_kept" "$unseam" "$unseam_kept" "$size"
  kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null || true
done
