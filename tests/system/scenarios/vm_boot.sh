#!/bin/sh
# The VM itself: the static deckhand runs, the target kernel's modules load through modprobe
# (modules.dep made for the subset), files come in (beside the scenario, #@ input:) and go out
# (the results disk), the kernel is the one the target names.
#@ timeout: 30
#@ input: config/targets/mt1.toml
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
# Files in: a folder beside the scenario, and #@ input: files.
expect_grep '^a file beside the scenario$' "$DH_FILES/beside.txt"
cmp "$DH_INPUTS/mt1.toml" /etc/deckhand/targets/mt1.toml || fail "#@ input: file differs"
note "missing modules: $(tr '\n' ' ' </etc/dh/missing-modules)"
note "missing tools: $(tr '\n' ' ' </etc/dh/missing-tools)"
exit 0
