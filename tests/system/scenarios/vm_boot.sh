#!/bin/sh
# The VM itself: the static deckhand runs, the target kernel's modules load through modprobe
# (modules.dep made for the subset), the results disk and the console work.
#@ timeout: 30
. /scenarios/lib.sh

note "kernel $(uname -r), target $(cat /etc/dh/target)"
expect_ok deckhand --version
case "$(cat /etc/dh/target)" in
  rt) uname -v | grep -q 'PREEMPT_RT' || fail "target rt but kernel is '$(uname -v)'" ;;
  generic) uname -v | grep -q 'PREEMPT_RT' && fail "target generic but kernel is PREEMPT_RT" ;;
esac
note "uname -v: $(uname -v)"
need_module vcan
grep -q '^vcan ' /proc/modules || fail "vcan not in /proc/modules after modprobe"
expect_ok rmmod vcan
grep -q '^vcan ' /proc/modules && fail "vcan still loaded after rmmod"
echo "hello from the VM" >"$DH_OUT/hello.txt"
note "missing modules: $(tr '\n' ' ' </etc/dh/missing-modules)"
note "missing tools: $(tr '\n' ' ' </etc/dh/missing-tools)"
exit 0
