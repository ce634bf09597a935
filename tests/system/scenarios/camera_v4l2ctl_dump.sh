#!/bin/sh
# A raw dump written by v4l2-ctl itself (SPEC §5: "exactly what v4l2-ctl --stream-mmap
# --stream-to=FILE writes"), copied out for the host check, which counts whole frames and, when
# this build has `deckhand replay`, replays it.
#@ timeout: 60
. /scenarios/lib.sh
need_tool v4l2-ctl
need_module vivid n_devs=1 num_inputs=1 input_types=0x0 node_types=0x1
wait_for /dev/video0 5
expect_ok v4l2-ctl -d /dev/video0 --set-fmt-video=width=640,height=480,pixelformat=YUYV \
  --set-parm=25 --stream-mmap --stream-count=20 --stream-to="$DH_OUT/vivid-640x480.yuyv"
ls -l "$DH_OUT"
exit 0
