#!/usr/bin/env bash
# The particle planner's standing ablation (issue 35): what its NBVs and its frontier goals each
# add, flown as variants of one mission side by side, then the table of T95, rounds by goal and
# compute per stage (scripts/bench-rows.py --variants).
#   [JOBS=N] [NBV=build/bin/nbv] [BASE=bench/explore_full.yaml] \
#     scripts/ablation.sh OUT_DIR [WORLDS] [SEEDS] [VARIANTS] [-- extra explore options]
# WORLDS and SEEDS are comma lists (default: every embedded world, 1..5). VARIANTS is a comma
# list (default: the four below); each is a preset name, a baseline planner (frontier, nbvp),
# or NAME:KEY=VALUE;KEY=VALUE... for a variant of one's own (keys as `nbv explore
# --print-config` names them, e.g. 'wide:particle.frontier_goal_spacing_m=16').
#   default             the particle planner as configured (NBVs and frontier goals)
#   nbvs-off            particle.nbv_goals: false (no simulation; frontier goals and fallback)
#   frontier-goals-off  particle.frontier_goals: 0 (NBVs; the frontier fallback where none is worth it)
#   both-off            both (every round the frontier fallback: Yamauchi's rule with the turn on arrival)
# Flights run JOBS at a time (default 2) in the order world, seed, variant, so that the variants
# of one world and seed fly side by side and share the machine's load alike. Each variant's
# whole configuration is written to OUT_DIR/VARIANT.yaml; its flights go to OUT_DIR/VARIANT/
# (scripts/explore-bench.sh's layout: a finished flight is not flown again); the rows to
# OUT_DIR/rows.jsonl (tagged variant=...) and the table to OUT_DIR/table.md.
set -euo pipefail
out=${1:?usage: ablation.sh OUT_DIR [WORLDS] [SEEDS] [VARIANTS] [-- options]}
here=$(cd "$(dirname "$0")" && pwd)
nbv=${NBV:-build/bin/nbv}
base=${BASE:-bench/explore_full.yaml}
worlds=${2:-$("$nbv" worlds | awk '{print $1}' | paste -sd,)}
seeds=${3:-1,2,3,4,5}
variants=${4:-default,nbvs-off,frontier-goals-off,both-off}
shift $(( $# < 4 ? $# : 4 )); [ "${1:-}" = "--" ] && shift
mkdir -p "$out"

preset() {
  case $1 in
    default) echo "" ;;
    nbvs-off) echo "particle.nbv_goals=false" ;;
    frontier-goals-off) echo "particle.frontier_goals=0" ;;
    both-off) echo "particle.nbv_goals=false;particle.frontier_goals=0" ;;
    *) echo "ablation: unknown variant '$1' (a preset, frontier, nbvp, or NAME:KEY=VALUE;...)" >&2; return 1 ;;
  esac
}

# One configuration per variant: the base file's every key (--print-config) with the
# variant's keys set; a key that is not there is an error.
jobs_list="$out/.flights"
: > "$jobs_list"
for v in ${variants//,/ }; do
  name=${v%%:*} planner=particle
  case $v in
    frontier | nbvp) planner=$v sets="" ;;
    *:*) sets=${v#*:} ;;
    *) sets=$(preset "$v") ;;
  esac
  "$nbv" explore --config "$base" --print-config > "$out/$name.base.yaml"
  python3 - "$out/$name.base.yaml" "$sets" > "$out/$name.yaml" <<'PY'
import sys
lines = open(sys.argv[1]).read().splitlines()
todo = {k: v for k, v in (s.split("=", 1) for s in sys.argv[2].split(";") if s)}
path = []
for i, line in enumerate(lines):
    body = line.lstrip(" ")
    if not body or body.startswith("#"):
        continue
    depth = (len(line) - len(body)) // 2
    key, _, value = body.partition(":")
    path[depth:] = [key]
    full = ".".join(path)
    if value.strip() and full in todo:
        lines[i] = " " * (2 * depth) + f"{key}: {todo.pop(full)}"
if todo:
    sys.exit(f"ablation: no key {', '.join(todo)} in the configuration")
print("\n".join(lines))
PY
  rm "$out/$name.base.yaml"
  mkdir -p "$out/$name"
  echo "$name $planner" >> "$jobs_list"
done

export NBV_ABL_NBV="$nbv" NBV_ABL_OUT="$out" NBV_ABL_EXTRA="$([ $# -eq 0 ] || printf '%q ' "$@")"
fly() {  # VARIANT PLANNER WORLD SEED
  local run="$NBV_ABL_OUT/$1/$3-$2-$4"
  [ -f "$run/summary.json" ] && [ ! -d "$run/checkpoint" ] && return 0
  echo "ablation: $1 $3 seed $4"
  rm -rf "$run"
  eval "\"\$NBV_ABL_NBV\" explore --world $3 --planner $2 --seed $4 --config \"$NBV_ABL_OUT/$1.yaml\" --out \"$run\" $NBV_ABL_EXTRA" \
    > "$run.log" 2>&1 || echo "ablation: $1 $3 seed $4 failed (exit $?), see $run.log"
}
export -f fly
for w in ${worlds//,/ }; do
  for s in ${seeds//,/ }; do
    while read -r name planner; do echo "$name $planner $w $s"; done < "$jobs_list"
  done
done | xargs -P "${JOBS:-2}" -L 1 bash -c 'fly "$@"' _

for v in ${variants//,/ }; do
  name=${v%%:*}
  python3 "$here/bench-rows.py" --tag "variant=$name" "$out/$name"
done > "$out/rows.jsonl"
python3 "$here/bench-rows.py" --variants "$out/rows.jsonl" | tee "$out/table.md"
