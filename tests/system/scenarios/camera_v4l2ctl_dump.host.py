#!/usr/bin/env python3
"""Host side of camera_v4l2ctl_dump: a real v4l2-ctl capture from vivid.

Frame count = file size / frame size must be whole (SPEC §5). When the deckhand of the build
tree has a `replay` subcommand, it must read the dump (cam-moire is 640x480 YUYV) and write one
CSV row per frame; and a copy with a torn last frame must be refused, naming the file, the frame
size and the byte count (issue 6)."""
import os
import re
import subprocess
import sys
from pathlib import Path

FRAME = 640 * 480 * 2
out = Path(sys.argv[1])
dump = out / "vivid-640x480.yuyv"
size = dump.stat().st_size
if size % FRAME or size // FRAME != 20:
    print(f"FAIL: {dump} is {size} bytes: {size / FRAME:.3f} frames of {FRAME} B, expected 20")
    sys.exit(1)
print(f"{dump.name}: {size} bytes = 20 whole 640x480 YUYV frames")

build = Path(os.environ.get("DH_BUILD_DIR", ""))
src = Path(os.environ["DH_SOURCE_DIR"])
deckhand = build / "deckhand"
help_text = subprocess.run([str(deckhand), "--help"], capture_output=True,
                           text=True).stdout if deckhand.is_file() else ""
has_replay = re.search(r"^\s+replay\s", help_text, re.M) is not None
if not has_replay:
    print("NOTE: this build has no `deckhand replay` yet: the dump was checked by size only")
    sys.exit(0)
poses = out / "poses.csv"
args = [str(deckhand), "replay", "DUMP", "--camera", str(src / "config/cameras/cam-moire.toml"),
        "--target", str(src / "config/targets/mt1.toml"), "--fps", "25"]
def replay(path, csv):
    return subprocess.run([str(path) if a == "DUMP" else a for a in args] + ["--out", str(csv)],
                          capture_output=True, text=True)


r = replay(dump, poses)
if r.returncode != 0:
    print(f"FAIL: deckhand replay exit {r.returncode}: {r.stderr.strip()}")
    sys.exit(1)
rows = poses.read_text().splitlines()
if not rows[0].startswith("frame,t_ns,status,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg") or \
        len(rows) != 21:
    print(f"FAIL: replay wrote {len(rows)} lines, header {rows[0]!r}")
    sys.exit(1)
torn = out / "torn.yuyv"
torn.write_bytes(dump.read_bytes()[:size - 1000])
r = replay(torn, out / "torn.csv")
message = r.stderr.strip()
if r.returncode == 0 or str(torn) not in message and torn.name not in message or \
        str(FRAME) not in message or str(FRAME - 1000) not in message:
    print(f"FAIL: torn dump: exit {r.returncode}, message {message!r}")
    sys.exit(1)
print("deckhand replay read it (20 rows) and refused a torn copy:", message)
