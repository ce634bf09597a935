# Helpers for system-test scenarios (busybox sh). Source with: . /scenarios/lib.sh
# Every helper that checks something prints what it checked; a failed check exits the scenario
# with status 1 and a line starting "FAIL:" that names what was expected and what was seen.

fail() {
  echo "FAIL: $*"
  exit 1
}

note() {
  echo "-- $*"
}

# need_tool NAME: the program is on PATH (copied from the host by vmtest.py, see tools.txt).
need_tool() {
  command -v "$1" >/dev/null 2>&1 && return 0
  if grep -qx "$1" /etc/dh/missing-tools 2>/dev/null; then
    fail "$1 is not in the VM image: it is not installed on the host (see tests/system/tools.txt)"
  fi
  fail "$1 is not on PATH inside the VM"
}

# need_module NAME [PARAMS...]: load a kernel module of the target kernel.
need_module() {
  mod=$1
  shift
  if grep -qx "$mod" /etc/dh/missing-modules 2>/dev/null; then
    fail "kernel module $mod does not exist for $(uname -r) (see tests/system/modules.txt)"
  fi
  modprobe "$mod" "$@" || fail "modprobe $mod $* failed"
}

# run CMD...: runs a command, echoing it and its exit status; returns that status.
run() {
  echo "+ $*"
  "$@"
  rc=$?
  [ $rc -eq 0 ] || echo "  (exit status $rc)"
  return $rc
}

# expect_ok CMD...: the command must succeed.
expect_ok() {
  run "$@" || fail "expected success from: $*"
}

# expect_status N CMD...: the command must exit with status N.
expect_status() {
  want=$1
  shift
  run "$@"
  got=$?
  [ "$got" -eq "$want" ] || fail "expected exit status $want from '$*', got $got"
}

# expect_grep PATTERN FILE: FILE has a line matching the extended regex PATTERN.
expect_grep() {
  grep -Eq -- "$1" "$2" || {
    echo "---- $2 ----"
    cat "$2"
    echo "----"
    fail "no line matching '$1' in $2"
  }
}

# wait_for PATH SECONDS: waits until PATH exists (a device node appearing after modprobe).
wait_for() {
  n=0
  while [ ! -e "$1" ]; do
    n=$((n + 1))
    [ $n -le $(($2 * 10)) ] || fail "$1 did not appear within $2 s"
    usleep 100000
  done
}

# keep FILE...: copies files to the results disk; the host finds them in the scenario's out/.
keep() {
  cp "$@" "$DH_OUT"/ || fail "could not copy $* to the results disk"
}
