#!/usr/bin/env bash
# clang-tidy over the project's own sources (src/, drivers/) with the repo's .clang-tidy.
# Usage: tools/run-clang-tidy.sh [BUILD_DIR [FILE...]]
#   (needs compile_commands.json; default build/release; FILEs: lint just those .cpp files)
# Exits non-zero on any finding.
#
# Without FILEs every translation unit of the compile database that is, or includes, one of the
# project's .cpp files is linted: in a unity build (CI builds release in unity batches of 8,
# tools/test-all.sh) that is CMake's Unity/unity_N_cxx.cxx files, each parsed once for its eight
# sources — 2.5× less time than file by file, since most of the cost is the checks' matchers
# walking Eigen's instantiations once per translation unit, with the same findings
# (bugprone-suspicious-include, which flags a unity file's own #include "x.cpp", is off for
# those). FILEs need a per-file database (the release preset's own, without CMAKE_UNITY_BUILD).
#
# Diagnostics are reported for the project's own files — under <repository root>/src or
# <repository root>/drivers (headers, and the .cpp files a unity file includes). That filter
# is anchored here, at the root this script finds, and passed as --header-filter: a regex in
# .clang-tidy is matched against absolute paths and cannot know where the clone lives (at
# ~/src/deckhand, '.*/(src|drivers)/.*' also matched the C header firmware/ppm-encoder/ppm_link.h
# and failed the run; issue 22). --config-file names the repository's .clang-tidy, which a unity
# file under a build directory outside the tree would not find by itself.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
[ $# -gt 0 ] && shift
[ -f "$build/compile_commands.json" ] || { echo "run-clang-tidy: no $build/compile_commands.json (configure first)" >&2; exit 2; }
tidy=$(command -v clang-tidy || command -v clang-tidy-14)
units=()
if [ $# -gt 0 ]; then
  files=()
  for f in "$@"; do
    case "$f" in /*) files+=("$f") ;; *) files+=("$PWD/$f") ;; esac
  done
else
  # The project's sources, then the database's entries that are one of them (per-file) or a
  # unity file including one of them; a source in neither fails the run (it would go unlinted).
  mapfile -t sources < <(cd "$root" && git ls-files 'src/*.cpp' 'drivers/*.cpp' | grep -v '^drivers/camera/libcamera/' | sed "s#^#$root/#")
  lists=$(python3 - "$build/compile_commands.json" "${sources[@]}" <<'PY'
import json, re, sys
entries = json.load(open(sys.argv[1]))
want = set(sys.argv[2:])
covered, files, units = set(), [], {}
for e in entries:
    f = e["file"]
    if f in want:
        files.append(f); covered.add(f)
    elif "/Unity/" in f:
        inc = set(re.findall(r'#include "([^"]+)"', open(f).read())) & want
        if inc:
            # Its weight, to lint the largest first: the bytes of the sources it includes.
            units[f] = sum(len(open(i, "rb").read()) for i in inc); covered |= inc
missing = sorted(want - covered)
if missing:
    sys.exit("run-clang-tidy: not in the compile database: " + " ".join(missing))
print("\n".join("F " + f for f in dict.fromkeys(files)))
print("\n".join("U " + f for f in sorted(units, key=units.get, reverse=True)))
PY
) || exit 2
  mapfile -t files < <(sed -n 's/^F //p' <<<"$lists")
  mapfile -t units < <(sed -n 's/^U //p' <<<"$lists")
fi
# The root as a regex (its ERE metacharacters escaped).
root_re=$(printf '%s' "$root" | sed 's/[][\.*^$()+?{}|]/\\&/g')
header_filter="^${root_re}/(src|drivers)/.*\\.(h|cpp)\$"
# GCC-only flags in the compile database that clang does not know.
# -Wdouble-promotion: clang's NAN/INFINITY are float constants; GCC (the compiler of record, which
# builds with -Wdouble-promotion -Werror) does not count a constant's promotion.
extra=(--extra-arg=-Wno-unknown-warning-option --extra-arg=-Wno-unused-command-line-argument
       --extra-arg=-Wno-double-promotion "--header-filter=$header_filter"
       "--config-file=$root/.clang-tidy")
status=0
: > "$build/clang-tidy.log"
# One translation unit per call (unity files the largest first), so the cores finish together.
lint() {  # lint EXTRA_ARG... < paths
  xargs -r -P "$(nproc)" -n 1 "$tidy" -p "$build" --quiet "${extra[@]}" "$@" 2>/dev/null >> "$build/clang-tidy.log"
}
[ ${#files[@]} -eq 0 ] || printf '%s\n' "${files[@]}" | lint || status=$?
[ ${#units[@]} -eq 0 ] || printf '%s\n' "${units[@]}" | lint --checks=-bugprone-suspicious-include || status=$?
if grep -qE "(warning|error):" "$build/clang-tidy.log"; then
  grep -E -A3 "(warning|error):" "$build/clang-tidy.log" | head -200
  echo "run-clang-tidy: findings above" >&2
  exit 1
fi
[ $status -eq 0 ] || { cat "$build/clang-tidy.log" | tail -50; echo "run-clang-tidy: clang-tidy failed ($status)" >&2; exit 1; }
echo "run-clang-tidy: ${#files[@]} files and ${#units[@]} unity files clean (reported: $header_filter)"
