#!/bin/sh
# The whole daemon in a real kernel: `deckhand run` for 30 s with its hardware drivers only —
# V4L2 capture from vivid (rendered MT-1 frames injected through vivid's HDMI loop), a 3DM-GX1
# on ttyS1 (host peer host/gx1_device.py, written from PROTOCOLS.md, with garbage bursts), a
# DroneCAN rangefinder on vcan0 (cansend, 10 Hz) and the file PPM emitter — then SIGTERM: PPM to
# failsafe first, clean exit 0, every RT thread allocation-free after start-up, no frame buffer
# leaked. The frames show a vehicle at rest, as the IMU says, so deckhand must lock on and hold
# HOVER to the end. The host check decodes the PPM file.
#
# The vision thread runs at normal priority here: the VM has one TCG vCPU, on which vision
# (about ten times slower than on the vehicle) never catches up with 60 fps, and as SCHED_FIFO it
# would starve the non-real-time frame feeder. Every other thread is SCHED_FIFO as configured.
#@ timeout: 180
#@ serial1-peer: host/gx1_device.py
. /scenarios/lib.sh
need_tool v4l2-ctl
need_tool cansend
need_tool candump
need_tool canplayer
need_module vivid n_devs=1 num_inputs=1 input_types=0x3 num_outputs=1 output_types=0x1 \
  node_types=0x101
need_module vcan
need_module can-raw
wait_for /dev/video1 5
cap=/dev/video0
out=/dev/video1

# Frames: six renders (independent noise) of one pose, level at 0.55 m over MT-1 with the
# GX1's yaw, looped by vivid at 59.94 fps: what a vehicle at rest sees, consistent with the IMU.
echo "frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg" >traj.csv
for i in 0 1 2 3 4 5; do
  echo "$i,$((i * 33333333)),0.01,-0.005,-0.55,0,0,10" >>traj.csv
done
run deckhand render --camera /etc/deckhand/cameras/cam-moire.toml \
  --target /etc/deckhand/targets/mt1.toml --trajectory traj.csv -o mt1.yuyv >render.txt ||
  fail "render: $(cat render.txt)"
expect_ok v4l2-ctl -d $out --set-dv-bt-timings index=0
expect_ok v4l2-ctl -d $cap --set-dv-bt-timings index=0
expect_ok v4l2-ctl -d $out --set-fmt-video-out=width=640,height=480,pixelformat=YUYV
expect_ok v4l2-ctl -d $cap -c loop_video=1 -c osd_text_mode=2
v4l2-ctl -d $out --stream-out-mmap --stream-from=mt1.yuyv --stream-loop >feeder.log 2>&1 &
feeder=$!

# CAN: vcan0, NodeStatus recorded, a rangefinder (node 9, sensor 4) at 0.55 m at 10 Hz: one
# canplayer process looping a log of 32 transfers (every transfer ID once, 0.1 s apart) — a
# cansend per frame would cost a process start each under TCG and could not keep the rate.
ip link add dev vcan0 type vcan && ip link set up vcan0 || fail "cannot create vcan0"
candump -L vcan0 >can.log 2>/dev/null &
dump=$!
tid=0
while [ $tid -lt 32 ]; do
  deckhand can frames --node-id 9 --sensor-id 4 --range 0.55 --transfer-id $tid >frames.txt ||
    fail "can frames"
  while read -r f; do
    printf '(%d.%06d) vcan0 %s\n' $((1000 + tid / 10)) $(((tid % 10) * 100000)) "$f"
  done <frames.txt >>range.log
  tid=$((tid + 1))
done
canplayer -I range.log -l i >/dev/null 2>&1 &
ranger=$!

stty -F "$DH_SERIAL1" raw -echo 38400
cat >deckhand.toml <<TOML
[realtime]
lock_memory = true
[threads.vision]
priority = 0
[ekf]
imu_rate_hz = 100.0
[control]
loop_rate_hz = 100.0
[camera]
device = "$cap"
model = "/etc/deckhand/cameras/cam-moire.toml"
fps = 0
[imu]
protocol = "gx1"
device = "$DH_SERIAL1"
baud = 38400
[can]
enabled = true
iface = "vcan0"
[ppm]
emitter = "file"
device = "$DH_OUT/ppm.csv"
failsafe_mode = "hold"
TOML
cp deckhand.toml "$DH_OUT/"
echo "+ deckhand run (30 s, then SIGTERM)"
deckhand run --config deckhand.toml --target /etc/deckhand/targets/mt1.toml --auto-engage \
  >run.out 2>run.err &
daemon=$!
sleep 30
kill -TERM $daemon
wait $daemon
rc=$?
# Stop the GX1's stream (10 00 00), as the daemon's next start would, and let the line go quiet.
printf '\020\000\000' >"$DH_SERIAL1"
kill $ranger $feeder $dump 2>/dev/null
wait $feeder 2>/dev/null
echo "--- daemon stderr (log)"
cat run.err
echo "--- daemon stdout (report)"
cat run.out
cp run.out run.err can.log "$DH_OUT/"
[ $rc -eq 0 ] || fail "deckhand run exited with status $rc"

# A count from the report: field NAME= on the line starting with PREFIX.
field() { sed -n "s/^$1.* $2=\([0-9]*\).*/\1/p" run.out | head -1; }
atleast() { # NAME VALUE MIN
  [ -n "$2" ] && [ "$2" -ge "$3" ] || fail "$1 = '$2', expected >= $3"
  echo "ok: $1 = $2 (>= $3)"
}
expect_grep '^deckhand run: stopped \(SIGTERM\); PPM failsafe sent' run.out
expect_grep 'camera /dev/video0, IMU /dev/ttyS1.*DroneCAN vcan0' run.err
atleast "frames captured" "$(sed -n 's/^frames: captured=\([0-9]*\).*/\1/p' run.out)" 300
atleast "frames processed by vision" "$(field frames: processed)" 20
atleast "poses" "$(field frames: poses_ok)" 10
atleast "IMU samples" "$(sed -n 's/^imu: samples=\([0-9]*\).*/\1/p' run.out)" 2000
# The GX1 driver's device clock is still converging on its first samples: one of them has been
# seen stamped no later than the one before it (rejected by the EKF as "time not increasing").
# Garbage bursts must cost nothing.
imu_rejected=$(field imu: rejected)
[ -n "$imu_rejected" ] && [ "$imu_rejected" -le 2 ] || fail "IMU samples rejected: $imu_rejected"
echo "ok: IMU samples rejected = $imu_rejected (<= 2, start-up only)"
atleast "range samples" "$(sed -n 's/^range: samples=\([0-9]*\).*/\1/p' run.out)" 200
# The vehicle is at rest at 0.55 m: the rangefinder agrees with vision, the IMU with both.
atleast "range readings fused" "$(field range: range_accepted)" 200
va=$(field ekf: vision_accepted)
vr=$(field ekf: vision_rejected)
atleast "vision poses fused" "$va" 20
[ $((vr * 20)) -le "$va" ] || fail "vision rejected $vr times against $va fused (> 5 %)"
atleast "EKF initialisations" "$(field ekf: initialisations)" 1
# Armed, engaged, locked, and still flying at the end. Vision may miss its deadline now and then
# on one emulated CPU (a TARGET_LOST that is reacquired: seen on the PREEMPT_RT kernel, where
# the normal-priority vision thread waits behind the RT ones) — but the IMU never goes quiet and
# nothing hands the vehicle back.
expect_grep 'flight: ACQUIRE -> HOVER \(target locked\)' run.err
grep 'flight: ' run.err | sed 's/^/  /'
grep -q 'IMU lost\|pilot has control' run.err && fail "deckhand handed back to the pilot"
expect_grep '^control: .* mode=(HOVER|TARGET_LOST|FAILSAFE) ' run.out
steps=$(field control: steps)
atleast "control steps flying" "$(field control: flying)" $((steps * 3 / 4))
atleast "PPM frames" "$(sed -n 's/^ppm: frames=\([0-9]*\).*/\1/p' run.out)" 1000
atleast "PPM failsafe frames" "$(field ppm: failsafe)" 1
expect_grep '^buffers: held_at_exit=0 ' run.out
for t in dh-capture dh-vision dh-imu dh-estimator dh-ppm dh-can; do
  grep -q "^  $t .*rt_allocations=0 " run.out || fail "$t allocated after start-up (or is missing)"
done
echo "ok: no RT thread allocated after start-up"
for t in dh-capture dh-imu dh-estimator dh-ppm dh-can; do
  grep -q "^  $t .*realtime=yes" run.out || fail "$t did not get SCHED_FIFO"
done
echo "ok: SCHED_FIFO on capture, imu, estimator, ppm, can"
# NodeStatus from node 42 at 1 Hz for 30 s.
status=$(grep -c ' 1801552A#' can.log || true)
atleast "NodeStatus frames" "$status" 20
exit 0
