#!/bin/sh
# deckhand-libcamera on a machine without a camera libcamera supports must say so clearly and
# exit 1. This host-side test is strict when the host has no media-controller devices (the
# case on this project's build machines, whose kernel has no V4L2); on a host that has them it
# accepts a camera list instead and says so. tests/system/scenarios/libcamera_no_camera.sh
# runs the strict check in a VM, with and without a V4L2 device present.
tool=$1
out=$("$tool" list 2>&1)
rc=$?
echo "$out"
if ls /dev/media* >/dev/null 2>&1; then
  echo "NOTE: this host has media devices; checking only that the list is well-formed"
  [ $rc -eq 0 ] && echo "$out" | grep -q '^camera ' && exit 0
fi
[ $rc -eq 1 ] || { echo "FAIL: exit status $rc, expected 1"; exit 1; }
echo "$out" | grep -q '^deckhand-libcamera: no cameras found: libcamera v' ||
  { echo "FAIL: no 'no cameras found' message"; exit 1; }
"$tool" capture --count 1 >/dev/null 2>capture.err
rc=$?
[ $rc -eq 1 ] && grep -q 'no cameras found' capture.err ||
  { echo "FAIL: capture without a camera: status $rc, $(cat capture.err)"; exit 1; }
echo "ok: list and capture both report 'no cameras found' with status 1"
