#!/bin/sh
# The libcamera flavour (deckhand-libcamera, dynamically linked: its libraries come along into
# the VM) says "no cameras found" clearly: first with no V4L2 driver loaded at all, then with
# vivid loaded, a real media-controller device that no libcamera pipeline handler supports.
#@ timeout: 60
. /scenarios/lib.sh
command -v deckhand-libcamera >/dev/null ||
  fail "deckhand-libcamera is not in the VM: the build found no libcamera-dev (tools/deps/system.txt)"
expect_status 1 deckhand-libcamera list 2>err.txt
expect_grep '^deckhand-libcamera: no cameras found: libcamera v0\.' err.txt
need_module vivid n_devs=1 num_inputs=1 input_types=0x0
wait_for /dev/media0 5
expect_status 1 deckhand-libcamera list 2>err.txt
expect_grep 'no cameras found' err.txt
expect_status 1 deckhand-libcamera capture --count 1 2>err.txt
expect_grep 'no cameras found' err.txt
# deckhand itself (V4L2) does capture from the same device.
expect_ok deckhand camera capture --device /dev/video0 --size 320x180 --count 3
exit 0
