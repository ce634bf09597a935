#!/bin/sh
# See vm_isolation_1_leave: nothing it left behind is still there.
#@ timeout: 30
. /scenarios/lib.sh
grep -q '^vcan ' /proc/modules && fail "vcan is still loaded"
ip link show vcan7 >/dev/null 2>&1 && fail "vcan7 still exists"
pid=$(cat /tmp/dh-isolation-pid 2>/dev/null)
[ -n "$pid" ] || fail "vm_isolation_1_leave did not run first"
# Killed orphans may linger as zombies of PID 1 for a moment; a zombie runs nothing.
if [ -d /proc/$pid ] && ! grep -q '^State:.*Z' /proc/$pid/status 2>/dev/null; then
  fail "the background process $pid is still running: $(grep State /proc/$pid/status)"
fi
[ -e /dev/v4l ] && fail "/dev/v4l is still there"
note "previous scenario's module, interface, process and /dev/v4l link are gone"
exit 0
