#!/usr/bin/env bash
# The whole test suite, exactly what CI runs (.ci/run calls this):
#   install Debian packages → format and lint checks → every preset built and tested
#   (release incl. system tests in qemu, ASan+UBSan, TSan, and the aarch64 / armhf / i686-atom
#   flavours under qemu-user) → fuzzers for a bounded time → firmware build.
# The debug preset is not in the default set: the asan preset is a debug build as well, and CI
# has 90 minutes on 2 cores. DECKHAND_PRESETS="... debug" adds it.
# Options (environment):
#   DECKHAND_PRESETS="release asan"   only these presets (default: all)
#   DECKHAND_JOBS=N                   parallel build jobs (default: nproc)
#   DECKHAND_SKIP_DEPS=1              don't run tools/install-deps.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
jobs=${DECKHAND_JOBS:-$(nproc)}
presets=${DECKHAND_PRESETS:-"release asan tsan aarch64 armhf i686-atom"}
export CCACHE_DIR=${CCACHE_DIR:-$root/build/.ccache}
export CTEST_OUTPUT_ON_FAILURE=1
# The whole suite runs the real ArduCopter SITL (shared/ardupilot): missing, its tests fail.
export DECKHAND_REQUIRE_SITL=${DECKHAND_REQUIRE_SITL:-1}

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

# CI compile time (measured on planar_pnp.cpp, the heaviest file; docs/conventions.md):
# full -g costs 60 % over -g1 at -O2, so every flavour is built with line tables only (-g1) or
# none (cross); GCC's code does not depend on -g. ASan+UBSan at -O1 compiles in half the time
# of -O2 (83 s → 41 s) and is what the ASan documentation recommends. Every flavour compiles its
# libraries as unity batches of 8 files — release too: clang-tidy then lints each batch as one
# translation unit (tools/run-clang-tidy.sh), 2.5× faster than file by file; test programs are
# one unity file each everywhere (DECKHAND_UNITY_TESTS).
# DECKHAND_FULL_DEBUGINFO=1 keeps the presets' own flags and no unity libraries.
# What each flavour builds and tests in CI (2 cores, 90 minutes; DECKHAND_FULL=1 = everything
# everywhere). release: all, incl. system tests in qemu and the slow accuracy tests. asan: every
# test but slow/system (and only the programs those run: no tools, benchmarks or slow-only test
# programs). tsan: the programs with threads (rings, mailboxes, pool, logger, daemon, recorder,
# drivers' threads). aarch64: the armhf/i686 set below plus the daemon, recorder, links codecs,
# MAVLink transports, control and flight suites. i686-atom: the deckhand binary, the
# architecture-sensitive suites of what flies on the Atom (maths, moiré, H marker, nested
# targets' golden frames, ToF deck plane, EKF, replay golden digests, the bundled sample's
# byte-identical CSV, static linkage) — not the renderer (it does not fly; its golden frames run
# on aarch64; 52 s of the i686 step); armhf the part of those listed at armhf_tests — the whole
# suite of each is one DECKHAND_FULL=1 away.
tsan_tests=(test_core test_daemon test_daemon_pipeline test_daemon_cli test_recorder test_drv_ppm
            test_imu_driver test_serial test_camera test_dronecan test_companion test_mavlink_link)
cross_tests=(test_core test_geometry test_render test_moire test_hmarker test_nested test_replay
             test_replay_render test_estimation test_rc test_tof)
# armhf: the 32-bit ARM ABI on the golden digests (maths, moiré, H marker, replay, the bundled
# sample's CSV); the renderer, nested targets, EKF and ToF run on aarch64 (ARM) and i686 (32-bit).
# test_replay_render stays: it writes the dump replay_cli reads (their ctest fixture).
armhf_tests=(test_core test_geometry test_moire test_hmarker test_replay test_replay_render test_rc)
# Cases left out under qemu-user (20× slower there) that test no architecture-dependent number:
# allocation hooks, file handling and frame-size plumbing of the renderer, the ToF accuracy
# sweeps (the golden ToF frames stay). The release flavour runs them all.
cross_gtest_filter='-Renderer.NoAllocationPerFrame:Renderer.FrameSizeFollowsTheCameraFormat:RenderJobFiles.*:TofAccuracy.*:IndependentDepth.*'

i686_tests=()
for t in "${cross_tests[@]}"; do [ "$t" = test_render ] || i686_tests+=("$t"); done

cross_cli_tests=(replay_cli sample_replay deckhand_is_static deckhand_self_check deckhand_help
                 deckhand_check_config src_includes_no_drivers)
aarch64_tests=("${cross_tests[@]}" test_daemon test_daemon_pipeline test_daemon_cli test_recorder
               test_imu_codec test_dronecan test_telemetry test_control test_flight
               test_companion test_telemetry_node_read test_mavlink_link)

# The project's executables the tests of a build tree run, but for the excluded labels.
needed_targets() {  # needed_targets PRESET EXCLUDED_LABEL...
  local p=$1
  shift
  ninja -C "build/$p" -t targets all | sed -n 's/^\([^:]*\): CXX_EXECUTABLE_LINKER.*/\1/p' |
    python3 tools/test-targets.py "build/$p" "$@"
}

targets_of() {
  [ -n "${DECKHAND_FULL:-}" ] && return 0
  case "$1" in
    asan) needed_targets asan slow system ;;
    tsan) printf '%s\n' deckhand "${tsan_tests[@]}" ;;
    aarch64) printf '%s\n' deckhand "${aarch64_tests[@]}" ;;
    armhf) printf '%s\n' deckhand "${armhf_tests[@]}" ;;
    i686-atom) printf '%s\n' deckhand "${i686_tests[@]}" ;;
  esac
}
regex_of() { local IFS='|'; echo "^($*)\$"; }

build_preset() {
  local extra=()
  if [ -z "${DECKHAND_FULL_DEBUGINFO:-}" ]; then
    local opt
    case "$1" in
      debug) ;;
      release|tsan) opt="-O2 -g1" ;;
      asan) opt="-O1 -g1" ;;
      *) opt="-O2" ;;
    esac
    [ -n "${opt:-}" ] && extra=("-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$opt -DNDEBUG"
                                "-DCMAKE_C_FLAGS_RELWITHDEBINFO=$opt -DNDEBUG")
    [ "$1" = debug ] || extra+=(-DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=8)
  fi
  local targets
  cmake --preset "$1" "${extra[@]}" >/dev/null || return 1
  mapfile -t targets < <(targets_of "$1") || return 1
  if [ ${#targets[@]} -gt 0 ]; then
    cmake --build --preset "$1" -j "$jobs" --target "${targets[@]}"
  else
    cmake --build --preset "$1" -j "$jobs"
  fi
}

test_preset() {
  local p=$1
  case "$p" in
    release) ctest --preset release -j "$jobs" ;;                       # everything, incl. system + slow
    asan|debug) ctest --preset "$p" -j "$jobs" -LE 'slow|system' ;;     # sanitizers: skip the long ones
    tsan)
      if [ -n "${DECKHAND_FULL:-}" ]; then ctest --preset tsan -j "$jobs" -LE 'slow|system'
      else ctest --preset tsan -j "$jobs" -LE 'slow|system' -R "$(regex_of "${tsan_tests[@]}")"; fi ;;
    aarch64)  # under qemu-user
      if [ -n "${DECKHAND_FULL:-}" ]; then ctest --preset aarch64 -j "$jobs" -LE 'slow|system|host-only'
      else GTEST_FILTER=$cross_gtest_filter ctest --preset aarch64 -j "$jobs" -LE 'slow|system|host-only' \
             -R "$(regex_of "${aarch64_tests[@]}" "${cross_cli_tests[@]}")"; fi ;;
    armhf)
      if [ -n "${DECKHAND_FULL:-}" ]; then ctest --preset "$p" -j "$jobs" -LE 'slow|system|host-only'
      else ctest --preset "$p" -j "$jobs" -LE 'slow|system|host-only' \
             -R "$(regex_of "${armhf_tests[@]}" "${cross_cli_tests[@]}")"; fi ;;
    *)
      if [ -n "${DECKHAND_FULL:-}" ]; then ctest --preset "$p" -j "$jobs" -LE 'slow|system|host-only'
      else GTEST_FILTER=$cross_gtest_filter ctest --preset "$p" -j "$jobs" -LE 'slow|system|host-only' \
             -R "$(regex_of "${i686_tests[@]}" "${cross_cli_tests[@]}")"; fi ;;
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
