#!/usr/bin/env bash
# Runs every Google Benchmark program of the release build, one core each (taskset), and prints
# markdown tables (tools/bench-to-md.py) for docs/performance.md, with the machine's description.
# Usage: tools/run-benchmarks.sh [FILTER_REGEX] ; JSON goes to build/release/bench-results/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bindir=$root/build/release/bench
out=$root/build/release/bench-results
mkdir -p "$out"
filter=${1:-.}
echo "## Machine"
echo
echo "- CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
echo "- Kernel: $(uname -r); compiler: $(c++ --version | head -1)"
echo "- Load while measuring: $(cut -d' ' -f1-3 /proc/loadavg) (1/5/15-min load average)"
echo
for b in "$bindir"/bench_*; do
  [ -x "$b" ] || continue
  name=$(basename "$b")
  grep -qE "$filter" <<<"$name" || continue
  # Pinned benchmarks set their own affinity; the rest are confined to CPU 0.
  taskset -c 0-$(( $(nproc) - 1 )) "$b" --benchmark_out="$out/$name.json" --benchmark_out_format=json \
    --benchmark_repetitions=3 --benchmark_report_aggregates_only=true >/dev/null
  python3 "$root/tools/bench-to-md.py" "$out/$name.json"
done
