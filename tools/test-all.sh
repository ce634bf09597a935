#!/usr/bin/env bash
# The whole test suite, exactly what CI runs (.ci/run calls this):
#   install Debian packages → format and lint checks → every preset built and tested
#   (release incl. system tests in qemu, ASan+UBSan, TSan, debug, and the aarch64 / armhf /
#   i686-atom flavours under qemu-user) → fuzzers for a bounded time → firmware build.
# Options (environment):
#   DECKHAND_PRESETS="release asan"   only these presets (default: all)
#   DECKHAND_JOBS=N                   parallel build jobs (default: nproc)
#   DECKHAND_SKIP_DEPS=1              don't run tools/install-deps.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
jobs=${DECKHAND_JOBS:-$(nproc)}
presets=${DECKHAND_PRESETS:-"release asan tsan debug aarch64 armhf i686-atom"}
export CCACHE_DIR=${CCACHE_DIR:-$root/build/.ccache}
export CTEST_OUTPUT_ON_FAILURE=1

declare -a summary=()
step() {  # step NAME CMD...: runs a step, records its time and result, stops on failure
  local name=$1; shift
  local t0=$SECONDS
  echo "==> $name"
  if "$@"; then
    summary+=("$(printf '%-34s ok    %5ds' "$name" $((SECONDS - t0)))")
  else
    summary+=("$(printf '%-34s FAIL  %5ds' "$name" $((SECONDS - t0)))")
    printf '%s\n' "${summary[@]}"
    echo "test-all: FAILED at '$name'" >&2
    exit 1
  fi
}

format_check() {
  git ls-files '*.cpp' '*.h' '*.c' | grep -v '^firmware/.*/vendor/' |
    xargs clang-format --dry-run -Werror
}

build_preset() {
  cmake --preset "$1" >/dev/null && cmake --build --preset "$1" -j "$jobs"
}

test_preset() {
  local p=$1
  case "$p" in
    release) ctest --preset release -j "$jobs" ;;                       # everything, incl. system + slow
    asan|tsan) ctest --preset "$p" -j "$jobs" -LE 'slow|system' ;;       # sanitizers: skip the long ones
    debug) ctest --preset debug -j "$jobs" -LE 'slow|system' ;;
    *) ctest --preset "$p" -j "$jobs" -LE 'system|host-only' ;;          # cross flavours under qemu-user
  esac
}

if [ -z "${DECKHAND_SKIP_DEPS:-}" ]; then
  step "install dependencies" tools/install-deps.sh
fi
step "clang-format" format_check
for p in $presets; do
  step "build $p" build_preset "$p"
  if [ "$p" = release ]; then
    step "clang-tidy" tools/run-clang-tidy.sh build/release
  fi
  step "test $p" test_preset "$p"
done
for extra in tools/ci.d/*.sh; do
  [ -e "$extra" ] || continue
  step "$(basename "$extra" .sh)" bash "$extra"
done

echo
echo "test-all: summary"
printf '  %s\n' "${summary[@]}"
echo "test-all: passed"
