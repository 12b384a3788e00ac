#!/usr/bin/env bash
# One GPU-machine session for nbv::core: GPU tests, sanitizers, and the benchmark sweeps whose
# numbers go to docs/benchmarks.md. Runs from the unpacked gpu-bundle (/tmp/bundle):
#   tar xzf .gpu/nbv.tgz -C /tmp && /tmp/bundle/nbv_gpu_session.sh PHASE...
# PHASE: tests | sanitize | bench | morton. Logs and JSON go to $OUT.
set -uo pipefail
B=/tmp/bundle
export LD_LIBRARY_PATH=$B/lib
out=${OUT:-/tmp/out}
mkdir -p "$out"
for phase in "$@"; do
  case $phase in
    tests)
      nvidia-smi --query-gpu=name,memory.total,clocks.max.sm --format=csv | tee "$out/gpu.txt"
      timeout 300 $B/bin/test_nbv --gtest_brief=1 2>&1 | tee "$out/tests.log" | tail -25 ;;
    sanitize)
      for tool in memcheck racecheck; do
        timeout 240 compute-sanitizer --tool $tool --error-exitcode 9 $B/bin/test_nbv \
          --gtest_filter='*Hole*cuda:*Colliders*cuda:*OneHole*cuda:CudaDevice.*' 2>&1 \
          | tee "$out/$tool.log" | grep -E "ERROR SUMMARY|PASSED|FAILED|rc=" ; echo "$tool rc=${PIPESTATUS[0]}"
      done ;;
    bench)
      b() { timeout 200 $B/bin/nbv bench --backend cuda "$@" 2>&1 | grep -E "info|error" ; }
      b --particles 1024,4096,16384,65536,262144,1048576 --colliders 16384 --steps 200 --json "$out/particles.json"
      b --particles 16384 --colliders 65536 --steps 200 --to-nbv --json "$out/headline.json"
      b --particles 16384,1048576 --colliders 262144,1048576,4194304 --steps 100 --json "$out/colliders.json" ;;
    morton)
      timeout 200 $B/bin/nbv bench --backend cuda --cell-order morton --particles 16384,262144,1048576 \
        --colliders 65536,1048576 --steps 100 --json "$out/morton.json" 2>&1 | grep -E "info|error"
      timeout 200 $B/bin/nbv bench --backend cuda --cell-order linear --particles 16384,262144,1048576 \
        --colliders 65536,1048576 --steps 100 --json "$out/linear.json" 2>&1 | grep -E "info|error" ;;
  esac
done
