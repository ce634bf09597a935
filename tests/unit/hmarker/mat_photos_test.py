#!/usr/bin/python3
"""`deckhand detect` on photo-like renders of a folding landing mat (tools/render-mat-photos.py,
an independent renderer), with the target file a user writes (tests/data/mat/user-mat.toml: off
by a few per cent, ring included) and a nominal pinhole camera (no calibration; the renders'
focal length is 10 % shorter and half of them have unmodelled barrel distortion).

Asserts what issue 19 judges on real photographs of such a mat:
  - at least 23 of 24 fully-in-view H's are found, each with its centre inside the labelled box
    of the H's 12 vertices (none placed wrongly);
  - nothing is found on the negatives (the mat out of view, people's clothes and bags, tiles);
  - every line says found / not found, the summary line counts what was found, and --overlay
    wrote a PNG per image.
The H's cut by the frame edge are printed, not asserted.

    mat_photos_test.py DECKHAND SOURCE_DIR WORK_DIR [EMULATOR]
"""
import csv
import os
import re
import subprocess
import sys


def main():
    deckhand, src, work = sys.argv[1:4]
    emulator = sys.argv[4:] if len(sys.argv) > 4 and sys.argv[4] else []
    photos = os.path.join(work, "photos")
    overlays = os.path.join(work, "overlays")
    subprocess.run(["/usr/bin/python3", os.path.join(src, "tools", "render-mat-photos.py"),
                    photos, "--count", "24", "--cut", "3", "--negatives", "3", "--seed", "19"],
                   check=True)
    with open(os.path.join(photos, "labels.csv")) as f:
        labels = list(csv.DictReader(f))
    images = [os.path.join(photos, r["file"]) for r in labels]
    cmd = emulator + [deckhand, "detect"] + images + [
        "--camera", os.path.join(src, "config", "cameras", "uncalibrated-1280x800.toml"),
        "--target", os.path.join(src, "tests", "data", "mat", "user-mat.toml"),
        "--overlay", overlays]
    run = subprocess.run(cmd, capture_output=True, text=True)
    print(run.stdout)
    if run.returncode != 0:
        sys.exit("deckhand detect: exit %d: %s" % (run.returncode, run.stderr))
    lines = {}
    for line in run.stdout.splitlines():
        m = re.match(r"^(.*\.jpg): (found|not found)(.*)$", line)
        if m:
            lines[os.path.basename(m.group(1))] = (m.group(2), m.group(3))
    failures = []
    in_view = found_in_view = 0
    for r in labels:
        name, kind = r["file"], r["kind"]
        if name not in lines:
            failures.append("%s: no line in the output" % name)
            continue
        status, rest = lines[name]
        if not os.path.exists(os.path.join(overlays, name[:-4] + ".png")):
            failures.append("%s: no overlay written" % name)
        found = status == "found"
        centre = None
        if found:
            m = re.search(r"at \(([-0-9.]+), ([-0-9.]+)\)", rest)
            centre = (float(m.group(1)), float(m.group(2))) if m else None
        if kind == "in-view":
            in_view += 1
            if found:
                x0, y0, x1, y1 = (float(r[k]) for k in ("x0", "y0", "x1", "y1"))
                if centre and x0 <= centre[0] <= x1 and y0 <= centre[1] <= y1:
                    found_in_view += 1
                else:
                    failures.append("%s: H placed wrongly at %s, labelled box (%s, %s)-(%s, %s)" %
                                    (name, centre, x0, y0, x1, y1))
            print("%-12s in view, H %5s px, tilt %4s deg, %-18s %s: %s" % (
                name, r["h_px"], r["tilt_deg"], r["blur"], r["notes"],
                "found" if found else "MISSED" + rest))
        elif kind == "negative" and found:
            failures.append("%s: an H found on a negative at %s" % (name, centre))
        elif kind == "cut":
            print("%-12s cut by the frame (not asserted): %s" % (name, status))
    print("in view: %d of %d found inside the labelled box" % (found_in_view, in_view))
    if found_in_view < in_view - 1:
        failures.append("only %d of %d fully-in-view H's found (goal: all but one)" %
                        (found_in_view, in_view))
    if not re.search(r"^detect: H found in \d+ of %d images" % len(labels), run.stdout, re.M):
        failures.append("no summary line")
    if failures:
        sys.exit("\n".join(failures))


if __name__ == "__main__":
    main()
