#!/usr/bin/env python3
"""Host side of camera_loop_video: every captured frame is one of the injected frames."""
import sys
from pathlib import Path

FRAME = 640 * 480 * 2
out = Path(sys.argv[1])
inj = (out / "injected.yuyv").read_bytes()
cap = (out / "captured.yuyv").read_bytes()
sources = [inj[i * FRAME:(i + 1) * FRAME] for i in range(len(inj) // FRAME)]
if len(sources) != 3 or len(cap) != 30 * FRAME:
    print(f"FAIL: {len(sources)} injected and {len(cap) / FRAME} captured frames")
    sys.exit(1)
which = []
for i in range(30):
    frame = cap[i * FRAME:(i + 1) * FRAME]
    match = [j for j, s in enumerate(sources) if s == frame]
    if not match:
        print(f"FAIL: captured frame {i} is none of the injected frames")
        sys.exit(1)
    which.append(match[0])
if len(set(which)) != 3:
    print(f"FAIL: only injected frames {sorted(set(which))} came back: {which}")
    sys.exit(1)
print(f"all 30 captured frames are injected frames, byte for byte: {which}")
