#!/usr/bin/env bash
# Builds and runs the libFuzzer harnesses of fuzz/ with clang++ (ASan + UBSan):
#   fuzz_obj, fuzz_off, fuzz_ply, fuzz_stl   the mesh readers + make_surface,
#                                             compiled from their sources only
#   fuzz_design_args                          CLI11 parsing and parameter checks
#                                             of `velum design`; its app/*.cpp are
#                                             compiled with clang and linked to the
#                                             libraries of a normal (gcc) build
# Each harness runs a fixed number of inputs (FUZZ_RUNS; default 100000 for a
# reader, 10000 for design_args) from a fixed seed (FUZZ_SEED, default 1) and a
# fresh corpus, so a run is reproducible: what passes here passes in CI.
# FUZZ_TIME (default 60 s) caps each harness. Two run at a time; seeds:
# fuzz/seeds/<kind>/, tests/faults/corpus/ and the real meshes. A crash leaves
# its input in BUILD_DIR/artifacts/ and makes the script fail: add the file to
# tests/faults/corpus/ (test_faults reads every file there) and fix the bug.
# Usage: scripts/fuzz.sh [BUILD_DIR (default build-fuzz)] [RELEASE_BUILD (default build)]
#        FUZZ_RUNS=-1 FUZZ_TIME=600 FUZZ_SEED=$RANDOM scripts/fuzz.sh
#                                           longer, new-ground runs by hand
#        FUZZ_ONLY="obj ply" scripts/fuzz.sh only some harnesses
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-"$root/build-fuzz"}
rel=${2:-"$root/build"}
time_s=${FUZZ_TIME:-60}
runs=${FUZZ_RUNS:-}
seed=${FUZZ_SEED:-1}
data=${VELUM_DATA_DIR:-"$root/../shared/data/meshes"}
cxx=${FUZZ_CXX:-clang++}
jobs=$(nproc 2>/dev/null || echo 2)
mkdir -p "$dir/obj" "$dir/artifacts" "$dir/logs"
rm -f "$dir/obj/FAILED"
start=$SECONDS

flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined
  -I"$root/src" -isystem /usr/include/eigen3)

# --- compile (only what changed), at most $jobs at a time
compile() {  # src obj extra-flags...
  local src=$1 obj=$2
  shift 2
  # Headers count too: an object built against an older struct layout (say,
  # DesignParams) links and then fails as a false stack-buffer-overflow.
  if [[ ! -f "$obj" || "$src" -nt "$obj" || "$0" -nt "$obj" ||
        -n "$(find "$root/src" "$root/app" -name '*.hpp' -newer "$obj" -print -quit)" ]]; then
    "$cxx" "${flags[@]}" -fsanitize=fuzzer-no-link "$@" -c "$src" -o "$obj"
  fi
}
lib_srcs=("$root"/src/velum/mesh/io.cpp "$root"/src/velum/mesh/surface.cpp "$root"/src/velum/core/geometry.cpp
  "$root"/src/velum/core/topology.cpp)
lib_objs=()
for s in "${lib_srcs[@]}"; do
  o="$dir/obj/$(basename "$(dirname "$s")")_$(basename "$s" .cpp).o"
  lib_objs+=("$o")
  { compile "$s" "$o" || touch "$dir/obj/FAILED"; } &
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
done

# The design harness needs a normal build (for its libraries and flags).
kinds=(obj off ply stl)
design=0
if [[ -f "$rel/CMakeFiles/velum_cli.dir/link.txt" && -f "$rel/velum" ]]; then
  design=1
  kinds+=(design_args)
  inc=$(sed -n 's/^CXX_INCLUDES = //p' "$rel/CMakeFiles/velum_cli.dir/flags.make")
  defs=$(sed -n 's/^CXX_DEFINES = //p' "$rel/CMakeFiles/velum_cli.dir/flags.make")
  eval "app_flags=($inc $defs)"
  for s in "$root"/app/cmd_design.cpp "$root"/app/design_args.cpp "$root"/app/common.cpp "$root"/app/fabrication.cpp \
    "$root"/app/interrupt.cpp "$root"/app/simulation.cpp; do
    { compile "$s" "$dir/obj/app_$(basename "$s" .cpp).o" -I"$root/app" "${app_flags[@]}" || touch "$dir/obj/FAILED"; } &
    while (($(jobs -rp | wc -l) >= jobs)); do wait -n || true; done
  done
else
  echo "velum fuzz: no release build in $rel: skipping fuzz_design_args" >&2
fi
wait
if [[ -f "$dir/obj/FAILED" ]]; then
  rm -f "$dir/obj/FAILED"
  echo "velum fuzz: compilation failed" >&2
  exit 1
fi
for k in obj off ply stl; do
  h="$dir/fuzz_$k"
  compile "$root/fuzz/fuzz_read_mesh.cpp" "$dir/obj/harness_$k.o" -DFUZZ_EXT="\"$k\""
  if [[ ! -x "$h" || "$dir/obj/harness_$k.o" -nt "$h" || -n "$(find "${lib_objs[@]}" -newer "$h")" ]]; then
    "$cxx" "${flags[@]}" -fsanitize=fuzzer "$dir/obj/harness_$k.o" "${lib_objs[@]}" -o "$h"
  fi
done
if ((design)); then
  compile "$root/fuzz/fuzz_design_args.cpp" "$dir/obj/harness_design_args.o" -I"$root/app" "${app_flags[@]}"
  # the libraries and system libraries of the velum link line, relative to $rel
  libs=()
  read -r -a link < "$rel/CMakeFiles/velum_cli.dir/link.txt"
  after=0
  for t in "${link[@]}"; do
    if ((after)); then
      [[ "$t" == *.a || "$t" == *.so* ]] && [[ "$t" != /* ]] && t="$rel/$t"
      libs+=("$t")
    fi
    [[ "$t" == velum ]] && after=1
  done
  "$cxx" "${flags[@]}" -fsanitize=fuzzer "$dir/obj/harness_design_args.o" "$dir"/obj/app_*.o "${libs[@]}" \
    -o "$dir/fuzz_design_args"
fi
echo "velum fuzz: built in $((SECONDS - start)) s" >&2

# --- run
run_one() {  # kind
  local k=$1 corpus="$dir/corpus/$1" seeds=() n=$runs
  [[ -z "$n" ]] && { [[ $k == design_args ]] && n=10000 || n=100000; }
  rm -rf "$corpus"
  mkdir -p "$corpus"
  [[ -d "$root/fuzz/seeds/$k" ]] && seeds+=("$root/fuzz/seeds/$k")
  if [[ $k != design_args ]]; then
    local s="$dir/seeds/$k"
    mkdir -p "$s"
    find "$root/tests/faults/corpus" "$data" -maxdepth 1 -type f -iname "*.$k" -exec cp -f {} "$s/" \; 2>/dev/null || true
    seeds+=("$s")
  fi
  "$dir/fuzz_$k" "$corpus" "${seeds[@]}" -runs="$n" -seed="$seed" -max_total_time="$time_s" -max_len=8192 -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$dir/artifacts/$k-" \
    > "$dir/logs/$k.log" 2>&1
}
only=${FUZZ_ONLY:-${kinds[*]}}
failed=()
declare -A pid_kind=()
for k in $only; do
  run_one "$k" &
  pid_kind[$!]=$k
  while (($(jobs -rp | wc -l) >= jobs)); do sleep 1; done
done
for p in "${!pid_kind[@]}"; do
  k=${pid_kind[$p]}
  if wait "$p"; then
    local_runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/logs/$k.log")
    secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$dir/logs/$k.log")
    echo "velum fuzz: fuzz_$k: ${local_runs:-?} inputs (seed $seed) in ${secs:-?} s, no crash" >&2
  else
    failed+=("$k")
    echo "velum fuzz: fuzz_$k FAILED (log $dir/logs/$k.log):" >&2
    grep -E "ERROR|SUMMARY|artifact|Test unit written" "$dir/logs/$k.log" | head -20 >&2 || true
  fi
done
echo "velum fuzz: total $((SECONDS - start)) s" >&2
((${#failed[@]} == 0))
