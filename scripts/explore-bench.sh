#!/usr/bin/env bash
# The closed-loop benchmark of issue 7: every world x seeds x planners through `nbv explore`,
# then a table of T50/T80/T95, the time exploration ended (FUEL's exploration time), flight
# time, path length and compute per round.
#   [JOBS=N] [NO_TABLE=1] scripts/explore-bench.sh OUT_DIR [WORLDS] [SEEDS] [PLANNERS] [-- extra explore options]
# WORLDS, SEEDS, PLANNERS are comma lists (default: every embedded world, 1..5, all planners);
# NBV names the program (default build/bin/nbv). The table also says whether every output is
# there and whole (summary, map, cloud, trajectory).
set -euo pipefail
out=${1:?usage: explore-bench.sh OUT_DIR [WORLDS] [SEEDS] [PLANNERS] [-- options]}
nbv=${NBV:-build/bin/nbv}
worlds=${2:-$("$nbv" worlds | awk '{print $1}' | paste -sd,)}
seeds=${3:-1,2,3,4,5}
planners=${4:-particle,fuel,frontier,nbvp}
shift $(( $# < 4 ? $# : 4 )); [ "${1:-}" = "--" ] && shift
mkdir -p "$out"
# Runs go JOBS at a time (default 1); a finished run (a summary and no checkpoint left) is not
# run again, an unfinished one is run afresh.
export NBV_BENCH_NBV="$nbv" NBV_BENCH_OUT="$out" NBV_BENCH_EXTRA="$([ $# -eq 0 ] || printf '%q ' "$@")"
run_one() {
  local w=$1 p=$2 s=$3 run="$NBV_BENCH_OUT/$1-$2-$3"
  echo "explore-bench: $w $p seed $s"
  rm -rf "$run"
  eval "\"\$NBV_BENCH_NBV\" explore --world $w --planner $p --seed $s --out $run $NBV_BENCH_EXTRA" > "$run.log" 2>&1 ||
    echo "explore-bench: $w $p seed $s failed (exit $?), see $run.log"
}
export -f run_one
for w in ${worlds//,/ }; do
  for s in ${seeds//,/ }; do
    for p in ${planners//,/ }; do
      run="$out/$w-$p-$s"
      [ -f "$run/summary.json" ] && [ ! -d "$run/checkpoint" ] || echo "$w $p $s"
    done
  done
done | xargs -P "${JOBS:-1}" -L 1 bash -c 'run_one "$@"' _
[ "${NO_TABLE:-0}" = 1 ] && exit 0
python3 - "$out" <<'PY'
import json, pathlib, sys
rows = []
for f in sorted(pathlib.Path(sys.argv[1]).glob("*/summary.json")):
    s = json.loads(f.read_text())
    t = lambda k: "-" if s[k] is None else f"{s[k]:.0f}"
    d = f.parent
    whole = all((d / n).is_file() and (d / n).stat().st_size > 0 for n in ("map.bt", "cloud.pcd", "trajectory.csv", "report.html")) \
        and (d / "trajectory.csv").read_bytes().endswith(b"\n") and s["termination"] and not s["termination"].startswith("running")
    rows.append(f"| {s['world']} | {s['planner']} | {s['seed']} | {100*s['final_coverage']['surface']:.1f} | "
                f"{t('t50_s')} | {t('t80_s')} | {t('t95_s')} | {s.get('exploration_time_s', 0):.0f} | {s['flight_time_s']:.0f} | "
                f"{s['path_length_m']:.0f} | {s['rounds']} | {s['round_ms']['mean']:.0f} | "
                f"{s['collisions']} | {'yes' if whole else 'NO'} | {s['termination']} |")
print("| world | planner | seed | surface % | T50 s | T80 s | T95 s | explored s | flight s | path m | rounds | ms/round | collisions | outputs whole | termination |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
print("\n".join(rows))
PY
