#!/usr/bin/env bash
# Device call: config variants of the particle planner on the GPU (paper's scanner), 8 flights at once.
set -u
tar xzf .gpu/cur.tgz -C /tmp
mkdir -p $OUT/f /tmp/r/s /tmp/r/cfg
{ nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader; nproc; date -u; } > $OUT/f/device.txt
base=$(cat bench/explore_full.yaml)
printf '%s\n' "$base" | sed 's/^particle:/particle:\n  frontier_goal_spacing_m: 8\n  frontier_goals: 24/' > /tmp/r/cfg/cubes8.yaml
printf '%s\n' "$base" | sed 's/^particle:/particle:\n  visited_gap_radius_m: 2/' > /tmp/r/cfg/radius2.yaml
cp /tmp/r/cfg/*.yaml $OUT/f/
fly() {  # fly VARIANT WORLD SEED
  local t0=$(date +%s)
  timeout 400 /tmp/bundle/run nbv explore --world $2 --planner particle --seed $3 --backend cuda \
    --config /tmp/r/cfg/$1.yaml --out /tmp/r/$1-$2-$3 > /tmp/r/$1-$2-$3.log 2>&1
  echo "$1 $2 $3 rc=$? wall=$(( $(date +%s) - t0 ))s" >> $OUT/f/device.txt
  mkdir -p /tmp/r/s/$1; cp /tmp/r/$1-$2-$3/summary.json /tmp/r/s/$1/$2-particle-$3.json
}
export -f fly; export OUT
{ for s in 1 2 3 4 5; do for w in urban forest industrial quarry bridge; do echo cubes8 $w $s; done; done; } | xargs -P 8 -L 1 bash -c 'fly "$@"' _
date -u >> $OUT/f/device.txt
tar czf $OUT/f/summaries.tgz -C /tmp/r/s .
cat $OUT/f/device.txt
