#!/bin/sh
# CAN faults on the real vcan driver: error frames (controller, protocol, bus-off) injected with
# cansend (can-utils sends a frame with CAN_ERR_FLAG as an error frame; vcan delivers it to every
# socket whose error filter asks for it), then the interface taken down and brought up again.
# `deckhand can node` must count each class, pause its NodeStatus sends after bus-off, say that
# the interface went down, carry on, and still take range readings afterwards.
#@ timeout: 60
. /scenarios/lib.sh
need_tool cansend
need_tool candump
need_module vcan
need_module can-raw
ip link add dev vcan0 type vcan && ip link set up vcan0 || fail "cannot create vcan0"
deckhand can frames --node-id 9 --sensor-id 4 --range 1.25 --transfer-id 1 >range.1 || fail "frames"
deckhand can frames --node-id 9 --sensor-id 4 --range 0.50 --transfer-id 2 >range.2 || fail "frames"
send_range() { while read -r f; do cansend vcan0 "$f"; done <"$1"; }

# Everything on the bus, error frames included (#FFFFFFFF: the error filter mask).
candump -L vcan0,0:0,#FFFFFFFF >can1.log 2>&1 &
dump=$!
deckhand can node --iface vcan0 --node-id 42 --duration 12 >ranges.csv 2>node.err &
node=$!
sleep 2.5
echo "+ error frames: controller (RX warning), protocol (form error), bus-off"
expect_ok cansend vcan0 20000004#0004000000000000
expect_ok cansend vcan0 20000008#0000020000000000
expect_ok cansend vcan0 20000040#0000000000000000
sleep 2.5
send_range range.1
sleep 0.5
echo "+ ip link set vcan0 down (2 s), then up"
ip link set vcan0 down
sleep 2
ip link set vcan0 up
kill $dump 2>/dev/null  # (candump may have stopped by itself when its interface went down)
wait $dump 2>/dev/null
candump -L vcan0 >can2.log 2>&1 &
dump=$!
sleep 2
send_range range.2
wait $node
rc=$?
kill $dump 2>/dev/null
wait $dump 2>/dev/null
echo "--- deckhand can node stderr"
cat node.err
echo "--- ranges"
cat ranges.csv
cp node.err ranges.csv can1.log can2.log "$DH_OUT/"
[ $rc -eq 0 ] || fail "deckhand can node exited with status $rc"
expect_grep 'vcan0: controller bus-off; sends paused for 1000 ms' node.err
expect_grep 'vcan0: interface down; waiting for it to come back' node.err
expect_grep 'NodeStatus sends resumed' node.err
expect_grep ' 3 error frames \(bus-off 1, controller 1, protocol 1, no ACK 0, restarted 0\)' node.err
grep -q ',9,4,2,1,1.2500,' ranges.csv || fail "the reading after bus-off is missing"
grep -q ',9,4,2,1,0.5000,' ranges.csv || fail "the reading after the interface came back is missing"
# NodeStatus from node 42 went on after the bus-off frame and after the interface came back.
after_busoff=$(sed -n '/20000040#/,$p' can1.log | grep -c ' 1801552A#' || true)
[ "$after_busoff" -ge 1 ] || fail "no NodeStatus after bus-off: $(cat can1.log)"
after_up=$(grep -c ' 1801552A#' can2.log || true)
[ "$after_up" -ge 1 ] || fail "no NodeStatus after the interface came back: $(cat can2.log)"
echo "ok: NodeStatus after bus-off: $after_busoff, after the link came back: $after_up"
exit 0
