#!/usr/bin/env bash
# Runs every libFuzzer target at once, each for SECONDS, and prints what each found.
#   fuzz/run-all.sh BIN_DIR SECONDS OUT_DIR [TARGET...]
# BIN_DIR holds the fuzz_* executables (a build-fuzz folder, its bin/, or an unpacked
# gpu-bundle). The seeds (corpus/, regressions/, dicts/) come from this script's folder, or
# from $NBV_FUZZ_SEEDS. New inputs go to OUT_DIR/<target>/, crashes (and timeouts, OOMs,
# leaks) to OUT_DIR/<target>/crashes/, each fuzzer's log to OUT_DIR/<target>.log. A finding
# does not end a target's run (fork mode). TARGET names (pcd, fuzz_pcd, ...) pick some
# targets only (one at a time on a small machine: NICE=10 fuzz/run-all.sh build-fuzz/bin 180
# out pcd).
set -uo pipefail
[ $# -ge 3 ] || { sed -n '2,12p' "$0" >&2; exit 2; }
bin_dir=$(cd "$1" && pwd) || exit 2
seconds=$2
out_dir=$3
shift 3
seeds=${NBV_FUZZ_SEEDS:-$(cd "$(dirname "$0")" && pwd)}
[[ "$seconds" =~ ^[0-9]+$ ]] && [ "$seconds" -gt 0 ] || { echo "run-all.sh: SECONDS must be a positive integer" >&2; exit 2; }

# Leaks inside third-party libraries are not findings (see lsan.supp).
[ -f "$seeds/lsan.supp" ] && export LSAN_OPTIONS="suppressions=$seeds/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"

# An unpacked gpu-bundle keeps the shared libraries beside bin/.
for lib in "$bin_dir/lib" "$bin_dir/../lib"; do
  [ -d "$lib" ] && export LD_LIBRARY_PATH="$(cd "$lib" && pwd)${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
done

find_binary() {
  local name=$1
  for dir in "$bin_dir" "$bin_dir/bin" "$bin_dir/fuzz"; do
    [ -x "$dir/$name" ] && { echo "$dir/$name"; return; }
  done
}

targets=()
if [ $# -gt 0 ]; then
  for t in "$@"; do targets+=("fuzz_${t#fuzz_}"); done
else
  for f in "$bin_dir"/fuzz_* "$bin_dir"/bin/fuzz_* "$bin_dir"/fuzz/fuzz_*; do
    [ -x "$f" ] && [[ "$(basename "$f")" != *_replay ]] && targets+=("$(basename "$f")")
  done
fi
[ ${#targets[@]} -gt 0 ] || { echo "run-all.sh: no fuzz_* executable in $bin_dir" >&2; exit 2; }
mkdir -p "$out_dir"
out_dir=$(cd "$out_dir" && pwd)

# One target, in libFuzzer's fork mode: a finding is saved and fuzzing goes on (an input
# that crashes is never added to the corpus, so a restart cannot trip over it).
fuzz_one() {
  local t=$1 exe scratch
  exe=$(find_binary "$t")
  [ -n "$exe" ] || { echo "$t: no executable" > "$out_dir/$t.log"; return; }
  mkdir -p "$out_dir/$t/crashes"
  local extra=()
  for d in "$seeds/corpus/$t" "$seeds/regressions/$t"; do [ -d "$d" ] && extra+=("$d"); done
  [ -f "$seeds/dicts/$t.dict" ] && extra+=("-dict=$seeds/dicts/$t.dict")
  scratch=$(mktemp -d)  # the targets write each input to a file here
  TMPDIR=$scratch nice -n "${NICE:-0}" "$exe" "$out_dir/$t" "${extra[@]}" -fork=1 -ignore_crashes=1 \
    -ignore_timeouts=1 -ignore_ooms=1 -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$out_dir/$t/crashes/" > "$out_dir/$t.log" 2>&1
  rm -rf "$scratch"
}

for t in "${targets[@]}"; do fuzz_one "$t" & done
wait

printf '%-18s %8s %12s %8s %8s %8s %8s %s\n' target seconds executions exec/s cov ft crashes oom/timeout/crash
for t in "${targets[@]}"; do
  log="$out_dir/$t.log"
  # Fork mode's status lines: "#EXECS: cov: C ft: F corp: ... exec/s: ...".
  last=$(grep -E '^#[0-9]+:? .*cov: [0-9]+' "$log" | tail -n 1)
  execs=$(grep -oE '^#[0-9]+' <<< "$last" | tr -d '#')
  execs=${execs:-0}
  cov=$(grep -o 'cov: [0-9]*' <<< "$last" | awk '{print $2}')
  ft=$(grep -o 'ft: [0-9]*' <<< "$last" | awk '{print $2}')
  kinds=$(grep -oE 'oom/timeout/crash: [0-9/]+' <<< "$last" | awk '{print $2}')
  crashes=$(find "$out_dir/$t/crashes" -type f 2>/dev/null | wc -l)  # saved inputs
  printf '%-18s %8s %12s %8s %8s %8s %8s %s\n' "$t" "$seconds" "$execs" "$(( execs / seconds ))" \
    "${cov:--}" "${ft:--}" "$crashes" "${kinds:--}"
done
