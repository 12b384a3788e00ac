#!/usr/bin/env bash
# One GPU-machine session for nbv::core: GPU tests, sanitizers, and the benchmark sweeps whose
# numbers go to docs/benchmarks.md. Runs from the unpacked gpu-bundle (/tmp/bundle):
#   tar xzf .gpu/nbv.tgz -C /tmp && /tmp/bundle/nbv_gpu_session.sh PHASE...
# PHASE: tests | sanitize | bench | headline | morton | half. Logs and JSON go to $OUT.
set -uo pipefail
B=/tmp/bundle
export LD_LIBRARY_PATH=$B/lib
out=${OUT:-/tmp/out}
mkdir -p "$out"
for phase in "$@"; do
  case $phase in
    tests)
      nvidia-smi --query-gpu=name,memory.total,clocks.max.sm --format=csv | tee "$out/gpu.txt"
      timeout 300 $B/bin/test_nbv --gtest_brief=1 2>&1 | tee "$out/tests.log" | grep -E -A6 "Failure|FAILED|PASSED|SKIPPED" | tail -40 ;;
    sanitize)
      # memcheck over the GPU tests of few steps; racecheck (shared-memory hazards: the
      # one-block sort) and synccheck over the step-by-step comparison, which runs every GPU
      # path (one-block sort, device sort, cell lists).
      run_tool() {
        timeout "$3" compute-sanitizer --tool "$1" --error-exitcode 9 $B/bin/test_nbv --gtest_filter="$2" 2>&1 \
          | tee "$out/$1.log" | grep -E "ERROR SUMMARY|RACECHECK SUMMARY|PASSED|FAILED" ; echo "$1 rc=${PIPESTATUS[0]}"
      }
      run_tool memcheck '*cuda:CudaDevice.*:*GpuStepsMatch*:*FreeFall*' 150
      run_tool synccheck '*GpuStepsMatch*' 60
      run_tool racecheck '*GpuStepsMatch*' 200 ;;
    bench)
      b() { timeout 200 $B/bin/nbv bench --backend cuda "$@" 2>&1 | grep -E "info|error" ; }
      b --particles 1024,4096,16384,65536,262144,1048576 --colliders 16384 --steps 200 --json "$out/particles.json"
      b --particles 1024,4096,16384,65536,262144,1048576 --colliders 16384 --steps 200 --cell-lists 0 --json "$out/particles_sort.json"
      b --particles 16384 --colliders 65536 --steps 200 --to-nbv --json "$out/headline.json"
      b --particles 16384 --colliders 65536 --steps 200 --to-nbv --whole-fall --json "$out/headline_whole_fall.json"
      b --particles 16384 --colliders 65536 --steps 200 --to-nbv --cell-lists 0 --json "$out/headline_sort.json"
      b --particles 16384 --colliders 65536 --steps 200 --to-nbv --cell-lists 0 --whole-fall --json "$out/headline_paper.json"
      b --particles 16384,1048576 --colliders 262144,1048576 --steps 100 --json "$out/colliders.json"
      # 4M colliders kept after downsampling need a bigger box (64^3 m holds ~1.8M on surfaces)
      b --particles 16384,1048576 --colliders 4194304 --box 128 --steps 100 --json "$out/colliders_4m.json" ;;
    headline)
      # The paper's headline case to NBVs over 8 particle seeds (the convergence rule's steps
      # vary with the draw): default, whole fall with cell lists, the paper's configuration.
      h() { timeout 200 $B/bin/nbv bench --backend cuda --particles 16384 --colliders 65536 --steps 200 \
              --to-nbv --to-nbv-seeds 8 "$@" 2>&1 | grep -E "error" ; }
      h --breakdown --json "$out/headline_seeds.json"
      h --whole-fall --json "$out/headline_seeds_whole_fall.json"
      h --cell-lists 0 --whole-fall --json "$out/headline_seeds_paper.json" ;;
    morton)
      timeout 200 $B/bin/nbv bench --backend cuda --cell-order morton --particles 16384,262144,1048576 \
        --colliders 65536,1048576 --steps 100 --json "$out/morton.json" 2>&1 | grep -E "info|error"
      timeout 200 $B/bin/nbv bench --backend cuda --cell-order linear --particles 16384,262144,1048576 \
        --colliders 65536,1048576 --steps 100 --json "$out/linear.json" 2>&1 | grep -E "info|error" ;;
    half)
      timeout 200 $B/bin/nbv bench --backend cuda --half --particles 16384,262144,1048576 \
        --colliders 65536,1048576 --steps 100 --json "$out/half.json" 2>&1 | grep -E "info|error" ;;
  esac
done
