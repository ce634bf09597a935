#!/usr/bin/env bash
# Runs every libFuzzer target in tests/fuzz for SECONDS each (default 30), starting from the
# committed seed corpus (copied, so the repository is not modified). Exit 0 only if no target
# crashed or reported a sanitizer finding. Needs clang-14 and libclang-rt-14-dev
# (tools/deps/links.txt).
#   tools/run-fuzzers.sh 60
set -euo pipefail
seconds=${1:-30}
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build/fuzz
cxx=${FUZZ_CXX:-clang++-14}
command -v "$cxx" >/dev/null || { echo "run-fuzzers: $cxx not found (tools/deps/links.txt)" >&2; exit 2; }
cmake -S "$root/tests/fuzz" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DDECKHAND_FUZZ=ON >/dev/null
cmake --build "$build" -j2 >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The targets run side by side, as many at a time as there are cores (each is single-threaded):
# the same SECONDS of fuzzing each, in a fraction of the wall time.
parallel=${FUZZ_PARALLEL:-$(nproc)}
targets=(gx1 mip dronecan candump mavlink)
fuzz_one() {  # fuzz_one TARGET: its own corpus copy and working directory (crash files land there)
  local target=$1
  mkdir -p "$work/$target" "$work/run-$target"
  cp "$root/tests/fuzz/corpus/$target/"* "$work/$target/"
  (cd "$work/run-$target" && "$build/fuzz_$target" -max_total_time="$seconds" -timeout=10 \
     -rss_limit_mb=2048 -print_final_stats=1 "$work/$target" > "$work/$target.log" 2>&1)
}
declare -A pid_of=()
running=0
for target in "${targets[@]}"; do
  if [ "$running" -ge "$parallel" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  echo "run-fuzzers: fuzz_$target for ${seconds}s"
  fuzz_one "$target" &
  pid_of[$target]=$!
  running=$((running + 1))
done
status=0
for target in "${targets[@]}"; do
  if ! wait "${pid_of[$target]}"; then
    echo "run-fuzzers: fuzz_$target FAILED" >&2
    tail -40 "$work/$target.log" >&2
    mkdir -p "$root/build/fuzz-failures"
    cp "$work/run-$target"/crash-* "$work/run-$target"/leak-* "$work/run-$target"/timeout-* \
       "$root/build/fuzz-failures/" 2>/dev/null || true
    status=1
  else
    echo "run-fuzzers: fuzz_$target ok"
    grep -E "stat::number_of_executed_units|stat::new_units_added" "$work/$target.log" | sed "s/^/  /"
  fi
done
exit $status
