#!/usr/bin/env bash
# Device call: the particle planner on the GPU backend, paper's scanner (bench/explore_full.yaml),
# urban, forest, quarry x seeds 1-5, 8 flights at once; summaries tarred into $OUT.
set -u
tar xzf .gpu/cur.tgz -C /tmp
B=/tmp/bundle/run
mkdir -p $OUT/f /tmp/r/s
{ nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader; nproc; date -u; } > $OUT/f/device.txt
timeout 60 $B test_nbv --gtest_brief=1 > $OUT/f/test_nbv.txt 2>&1; echo "test_nbv rc=$?" >> $OUT/f/device.txt
fly() {  # fly WORLD SEED
  local t0=$(date +%s)
  timeout 420 /tmp/bundle/run nbv explore --world $1 --planner particle --seed $2 --backend cuda \
    --config $PWD/bench/explore_full.yaml --out /tmp/r/$1-$2 > /tmp/r/$1-$2.log 2>&1
  echo "$1 $2 rc=$? wall=$(( $(date +%s) - t0 ))s" >> $OUT/f/device.txt
  cp /tmp/r/$1-$2/summary.json /tmp/r/s/$1-particle-$2.json
}
export -f fly; export OUT
for s in 1 2 3 4 5; do for w in urban forest quarry; do echo $w $s; done; done | xargs -P 8 -L 1 bash -c 'fly "$@"' _
date -u >> $OUT/f/device.txt
tar czf $OUT/f/summaries.tgz -C /tmp/r/s .
tar czf $OUT/f/logs.tgz -C /tmp/r $(cd /tmp/r && ls *.log)
cat $OUT/f/device.txt; tail -3 $OUT/f/test_nbv.txt
