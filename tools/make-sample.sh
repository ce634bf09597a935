#!/usr/bin/env bash
# Renders the bundled sample dump: 60 frames (2 s at 30 fps) of cam-moire over MT-1 along
# config/samples/mt1-hover.traj.csv (a slow descent from 0.55 m with sway and a yaw drift), with
# the realistic options (light variation, motion blur, the camera file's noise and PSF).
# The renderer is seeded and deterministic, so every machine and architecture gets the same
# bytes (tests/unit/replay pins the digests); 37 MB of raw YUYV does not belong in git, its
# recipe does.
#   tools/make-sample.sh [DECKHAND] [OUTDIR]     default build/release/deckhand, build/sample
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
deckhand=${1:-$root/build/release/deckhand}
out=${2:-$root/build/sample}
mkdir -p "$out"
"$deckhand" render --camera "$root/config/cameras/cam-moire.toml" \
  --target "$root/config/targets/mt1.toml" \
  --trajectory "$root/config/samples/mt1-hover.traj.csv" \
  --realistic --seed 7 -o "$out/mt1-hover.yuyv"
