#!/usr/bin/env bash
# The closed-loop benchmark of issue 7: every world x seeds x planners through `nbv explore`,
# then a table of T50/T80/T95, flight time, path length and compute per round.
#   scripts/explore-bench.sh OUT_DIR [WORLDS] [SEEDS] [PLANNERS] [-- extra explore options]
# WORLDS, SEEDS, PLANNERS are comma lists (default: every embedded world, 1..5, all planners).
set -euo pipefail
out=${1:?usage: explore-bench.sh OUT_DIR [WORLDS] [SEEDS] [PLANNERS] [-- options]}
nbv=${NBV:-build/bin/nbv}
worlds=${2:-$("$nbv" worlds | awk '{print $1}' | paste -sd,)}
seeds=${3:-1,2,3,4,5}
planners=${4:-particle,frontier,nbvp}
shift $(( $# < 4 ? $# : 4 )); [ "${1:-}" = "--" ] && shift
mkdir -p "$out"
for w in ${worlds//,/ }; do
  for s in ${seeds//,/ }; do
    for p in ${planners//,/ }; do
      run="$out/$w-$p-$s"
      [ -f "$run/summary.json" ] && continue   # resumable
      echo "explore-bench: $w $p seed $s"
      "$nbv" explore --world "$w" --planner "$p" --seed "$s" --out "$run" "$@" > "$run.log" 2>&1 ||
        echo "explore-bench: $w $p seed $s failed (exit $?), see $run.log"
    done
  done
done
python3 - "$out" <<'PY'
import json, pathlib, sys
rows = []
for f in sorted(pathlib.Path(sys.argv[1]).glob("*/summary.json")):
    s = json.loads(f.read_text())
    t = lambda k: "-" if s[k] is None else f"{s[k]:.0f}"
    rows.append(f"| {s['world']} | {s['planner']} | {s['seed']} | {100*s['final_coverage']['surface']:.1f} | "
                f"{t('t50_s')} | {t('t80_s')} | {t('t95_s')} | {s['flight_time_s']:.0f} | "
                f"{s['path_length_m']:.0f} | {s['rounds']} | {s['round_ms']['mean']:.0f} | "
                f"{s['collisions']} | {s['termination']} |")
print("| world | planner | seed | surface % | T50 s | T80 s | T95 s | flight s | path m | rounds | ms/round | collisions | termination |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
print("\n".join(rows))
PY
