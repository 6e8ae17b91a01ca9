#!/usr/bin/env bash
# How close the fast anchor selection is to the optimum (issue #19): for each
# instance, `velum membrane` with the fast solver (greedy count and time,
# no bound) and with --exact (the Benders search: count, proven or not, the
# lower bound and the time; it stops after 60 s with its best bound).
# Usage: bench/anchors.sh [VELUM (default build/velum)] [OUT_DIR (default a temp dir)]
#   INSTANCES="hypar|--example%hypar%--edges%cable%--delta%0.02 ..."  name|options (% = space)
# Exit code 0 even when an instance fails (its row says so).
source "$(dirname "$0")/common.sh" "$@"

p="--paths%4"
default_instances="
hypar-cable-2|--example%hypar%--edges%cable%--delta%0.02%$p
hypar-free-2|--example%hypar%--edges%free%--delta%0.02%$p
hypar-cable-1|--example%hypar%--edges%cable%--delta%0.01%$p
sail4-cable-3|--example%sail4%--edges%cable%--delta%0.03%$p
sail4-free-3|--example%sail4%--edges%free%--delta%0.03%$p
dome-cable-2|--example%dome%--edges%cable%--delta%0.02%$p
dome-free-5|--example%dome%--edges%free%--delta%0.05%$p
wave-cable-2|--example%wave%--edges%cable%--delta%0.02%$p
vault-cable-5|--example%vault%--edges%cable%--delta%0.05%$p
cone-cable-3|--example%cone%--edges%cable%--delta%0.03%$p
canopy-cable-2|--example%canopy%--edges%cable%--delta%0.02%$p
tent-cable-3|$data/tent.ply%--edges%cable%--delta%0.03%$p
station-cable-3|$data/station.ply%--edges%cable%--delta%0.03%$p
tent-free-5|$data/tent.ply%--edges%free%--delta%0.05%$p
"
instances=${INSTANCES:-$default_instances}

rows=()
for inst in $instances; do
  name=${inst%%|*}
  opts=${inst#*|}
  read -r -a o <<< "${opts//%/ }"
  for mode in fast exact; do
    flag=()
    [[ $mode == exact ]] && flag=(--exact)
    set +e
    "$velum" membrane "${o[@]}" "${flag[@]}" --bound-checks 0 -o "$out/$name-$mode" --force --quiet --json \
      > "$out/$name-$mode.json" 2> "$out/$name-$mode.err"
    set -e
  done
  rows+=("$name")
done

python3 - "$out" "${rows[@]}" <<'PY'
import json, sys, os
out, names = sys.argv[1], sys.argv[2:]
def load(path):
    try:
        return json.load(open(path))
    except Exception:
        return None
print("| instance | candidates | greedy | greedy s | exact | proven | bound | exact s | greedy/opt | speed-up |")
print("|---|---|---|---|---|---|---|---|---|---|")
for n in names:
    f, e = load(f"{out}/{n}-fast.json"), load(f"{out}/{n}-exact.json")
    if not f or not e:
        print(f"| {n} | failed: see {out}/{n}-*.err |||||||||")
        continue
    gs, es = f["selection_time_s"], e["selection_time_s"]
    proven = e.get("proven_optimal", False)
    bound = e.get("lower_bound", 0)
    ratio = f"{f['anchors'] / e['anchors']:.2f}" if proven and e["anchors"] else "-"
    if e.get("proven_infeasible", False):
        print(f"| {n} | {f['candidates']} | infeasible | {gs:.3f} | infeasible | yes | - | {es:.1f} | - | - |")
        continue
    print(f"| {n} | {f['candidates']} | {f['anchors']} | {gs:.3f} | {e['anchors']} | {'yes' if proven else 'no'} | "
          f"{bound} | {es:.1f} | {ratio} | {es / max(gs, 1e-3):.0f}x |")
PY
