#!/bin/sh
# vcan scenario for the qemu VM harness (tests/system): the DroneCAN node's socket path against
# the real vcan driver, with can-utils on the other end. Runs inside the VM under busybox sh with
# deckhand, cansend and candump on PATH. Exit 0 = pass.
#
# The range frames below were produced by the independent Python peer
# (tests/unit/dronecan/dronecan_peer.py encode-range, from the DroneCAN specification), not by
# deckhand: node 9, sensor 4, transfer IDs 3 and 4, 2.25 m and 0.75 m.
set -eu
fail() { echo "can_vcan: FAIL: $*" >&2; exit 1; }

modprobe vcan 2>/dev/null || true
# Load the protocol before two programs open sockets at once: left to the kernel's on-demand
# module loading, candump's socket() may trigger it while deckhand's fails with "no SocketCAN"
# (seen once in CI on the generic kernel).
modprobe can-raw 2>/dev/null || true
ip link show vcan0 >/dev/null 2>&1 || ip link add dev vcan0 type vcan || fail "cannot create vcan0"
ip link set up vcan0

candump -L vcan0 > /tmp/can.log 2>/dev/null &
dump=$!
deckhand can node --iface vcan0 --node-id 42 --count 2 --duration 15 \
  > /tmp/ranges.csv 2> /tmp/node.err &
node=$!
sleep 2

# A transfer with a corrupted CRC first: it must be rejected, not printed.
cansend vcan0 14041A09#F46515CD5B070083
cansend vcan0 14041A09#0000040681662B23
cansend vcan0 14041A09#11804043
# Then the two good ones.
for f in 14041A09#F46515CD5B070083 14041A09#0000040681662A23 14041A09#11804043 \
         14041A09#B1A115CD5B070084 14041A09#0000040681662A24 14041A09#11003A44; do
  cansend vcan0 "$f"
done
sleep 1.5  # at least one more NodeStatus period

wait "$node" || fail "deckhand can node exited with $? ($(cat /tmp/node.err))"
kill "$dump" 2>/dev/null || true
wait "$dump" 2>/dev/null || true

head -1 /tmp/ranges.csv | grep -q '^t_ns,source_node,sensor_id,sensor_type,reading,range_m,' \
  || fail "no CSV header"
[ "$(grep -c '^[0-9]*,9,4,2,1,' /tmp/ranges.csv)" -eq 2 ] || fail "expected 2 readings: $(cat /tmp/ranges.csv)"
grep -q ',9,4,2,1,2.2500,' /tmp/ranges.csv || fail "2.25 m reading missing"
grep -q ',9,4,2,1,0.7500,' /tmp/ranges.csv || fail "0.75 m reading missing"
grep -q '1 bad CRC' /tmp/node.err || fail "corrupted transfer not counted: $(cat /tmp/node.err)"

# NodeStatus from node 42: ID 1801552A (priority 24, type 341, source 42), 7 bytes + tail,
# health OK / mode operational in byte 4, single-frame tail (start+end).
status=$(grep -c ' 1801552A#[0-9A-F]\{8\}00[0-9A-F]\{4\}[C-D][0-9A-F]' /tmp/can.log || true)
[ "$status" -ge 2 ] || fail "expected ≥ 2 NodeStatus frames at 1 Hz, got $status: $(cat /tmp/can.log)"
echo "can_vcan: pass ($status NodeStatus frames, 2 range readings, 1 bad transfer rejected)"
