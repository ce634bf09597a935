#!/bin/sh
# Leaves things behind on purpose — a loaded module with its network interface, a background
# process, a /dev/v4l link — for vm_isolation_2_check, which runs next (alphabetical order) and
# must find none of it: every scenario starts from the same VM.
#@ timeout: 30
. /scenarios/lib.sh
need_module vcan
expect_ok ip link add dev vcan7 type vcan
sleep 1000 &
echo $! >/tmp/dh-isolation-pid
mkdir -p /dev/v4l/by-id && ln -sf ../../null /dev/v4l/by-id/left-behind
exit 0
