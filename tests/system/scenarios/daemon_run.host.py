#!/usr/bin/env python3
"""Host check of daemon_run: the PPM file the daemon wrote in the VM (file emitter timeline,
frame,edge,t_ns,level) ends in the failsafe frame of its config ([ppm] failsafe_us, default
1500 1500 1000 1500 1000 1000 1500 1500), every frame is whole (8 channels + sync), and frames
follow each other at the configured period (22.5 ms), and most of them carry deckhand's sticks
(it hovered for the 30 s)."""
import collections
import csv
import os
import sys

FAILSAFE_US = [1500, 1500, 1000, 1500, 1000, 1000, 1500, 1500]
PERIOD_NS = 22_500_000


def main(out_dir):
    edges = collections.OrderedDict()
    with open(os.path.join(out_dir, "ppm.csv"), newline="") as f:
        rows = csv.reader(f)
        header = next(rows)
        if header[:4] != ["frame", "edge", "t_ns", "level"]:
            print(f"FAIL: header {header}")
            return 1
        for row in rows:
            edges.setdefault(int(row[0]), []).append(int(row[2]))
    frames = {}
    for frame, ts in edges.items():
        frames[frame] = [(ts[i + 2] - ts[i]) / 1000.0 for i in range(0, len(ts) - 2, 2)]
    if len(frames) < 1000:
        print(f"FAIL: only {len(frames)} PPM frames")
        return 1
    bad = [n for n, w in frames.items() if len(w) != len(FAILSAFE_US)]
    if bad:
        print(f"FAIL: {len(bad)} frames without 8 channels, first {bad[0]}: {frames[bad[0]]}")
        return 1
    starts = [ts[0] for ts in edges.values()]
    periods = [b - a for a, b in zip(starts, starts[1:])]
    # Each frame starts one period after the previous; a late frame shows as a longer period.
    short = [p for p in periods if p < PERIOD_NS - 1000]
    if short:
        print(f"FAIL: {len(short)} frames closer than the period, e.g. {short[0]} ns")
        return 1
    last_n = max(frames)
    last = frames[last_n]
    if any(abs(a - b) > 0.5 for a, b in zip(last, FAILSAFE_US)):
        print(f"FAIL: last frame {last_n} is {last}, not the failsafe {FAILSAFE_US}")
        return 1
    commanded = sum(1 for w in frames.values()
                    if any(abs(a - b) > 0.5 for a, b in zip(w, FAILSAFE_US)))
    if commanded < len(frames) // 2:
        print(f"FAIL: only {commanded} of {len(frames)} frames carried commands (HOVER for 30 s)")
        return 1
    late = sum(1 for p in periods if p > PERIOD_NS + 2_000_000)
    print(f"ok: {len(frames)} whole PPM frames, last = failsafe {last}; {commanded} frames "
          f"carried commands; {late} frames more than 2 ms late")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
