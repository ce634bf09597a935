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
status=0
for target in gx1 mip dronecan candump mavlink; do
  mkdir -p "$work/$target"
  cp "$root/tests/fuzz/corpus/$target/"* "$work/$target/"
  echo "run-fuzzers: fuzz_$target for ${seconds}s"
  if ! (cd "$work" && "$build/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 "$work/$target" > "$work/$target.log" 2>&1); then
    echo "run-fuzzers: fuzz_$target FAILED" >&2
    tail -40 "$work/$target.log" >&2
    mkdir -p "$root/build/fuzz-failures"
    cp "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$root/build/fuzz-failures/" 2>/dev/null || true
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::new_units_added" "$work/$target.log" | sed "s/^/  /"
  fi
done
exit $status
