#!/usr/bin/env python3
"""Host side of camera_stream: deckhand's dump against v4l2-ctl's capture of the same image.

Checks the SPEC §5 layout (whole frames, back to back), the .ts.csv (one row per frame,
frame index 0..N-1, strictly increasing timestamps), and that every frame deckhand wrote equals
the frames v4l2-ctl captured (vivid with its on-screen text off draws the same image each time),
which proves the zero-copy path hands out exactly the driver's bytes."""
import sys
from pathlib import Path

FRAME = 640 * 480 * 2
out = Path(sys.argv[1])
ours = (out / "deckhand-640x480.yuyv").read_bytes()
ref = (out / "v4l2ctl-640x480.yuyv").read_bytes()
fail = []
if len(ours) != 75 * FRAME:
    fail.append(f"deckhand dump is {len(ours)} bytes, expected 75 frames of {FRAME}")
if len(ref) != 10 * FRAME:
    fail.append(f"v4l2-ctl dump is {len(ref)} bytes, expected 10 frames of {FRAME}")
rows = (out / "deckhand-640x480.yuyv.ts.csv").read_text().splitlines()
if rows[0] != "frame,t_ns":
    fail.append(f"ts.csv header is {rows[0]!r}")
stamps = [tuple(int(v) for v in r.split(",")) for r in rows[1:]]
if [f for f, _ in stamps] != list(range(75)):
    fail.append("ts.csv frame column is not 0..74")
if any(b[1] <= a[1] for a, b in zip(stamps, stamps[1:])):
    fail.append("ts.csv timestamps are not strictly increasing")
reference = ref[:FRAME]
if any(ref[i * FRAME:(i + 1) * FRAME] != reference for i in range(len(ref) // FRAME)):
    fail.append("v4l2-ctl frames differ from each other: vivid is not drawing a still image")
bad = [i for i in range(len(ours) // FRAME) if ours[i * FRAME:(i + 1) * FRAME] != reference]
if bad:
    fail.append(f"{len(bad)} deckhand frames differ from v4l2-ctl's, first {bad[0]}")
if len(set(reference)) < 8:
    fail.append("the reference frame is nearly uniform: not vivid's colour bars")
for f in fail:
    print("FAIL:", f)
if not fail:
    mean_ms = (stamps[-1][1] - stamps[0][1]) / (len(stamps) - 1) / 1e6
    print(f"75 deckhand frames identical to v4l2-ctl's; ts.csv monotonic, mean interval "
          f"{mean_ms:.2f} ms")
sys.exit(1 if fail else 0)
