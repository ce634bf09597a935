#!/bin/sh
#@ timeout: 120
. /scenarios/lib.sh
need_module vivid n_devs=1 node_types=0x101 input_types=0x81
ls -la /dev/video* /dev/v4l 2>&1; ls -laR /dev/v4l 2>&1 | head
v4l2-ctl --all -d /dev/video0 2>&1 | head -60
v4l2-ctl --list-formats-ext -d /dev/video0 2>&1 | head -40
v4l2-ctl -d /dev/video0 -L 2>&1 | head -80
v4l2-ctl -d /dev/video0 --list-inputs
v4l2-ctl -d /dev/video1 --all 2>&1 | head -30
ls /sys/class/video4linux/; cat /sys/class/video4linux/*/name
ls -la /sys/class/video4linux/video0/device/ /sys/bus/platform/drivers/vivid/ 2>&1
