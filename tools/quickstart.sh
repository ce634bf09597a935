#!/usr/bin/env bash
# Quick start: install the build dependencies and what `--plot` needs (python3-matplotlib),
# build the release deckhand, put it on PATH, render the bundled sample dump
# (tools/make-sample.sh) and replay it: the pose summary, with the error against the renderer's
# ground truth, is printed; the poses land in build/sample/mt1-hover.poses.csv.
#
# On PATH (tools/put-on-path.sh): as root (or with sudo) a symlink /usr/local/bin/deckhand ->
# build/release/deckhand; otherwise the one `export PATH=...` line to type is printed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
tools/install-deps.sh build plot
# Tests off: their configure needs the test-only packages (AVR toolchain, simavr, OpenCV, qemu);
# tools/test-all.sh installs those and reconfigures the same build directory with tests on.
cmake --preset release -DDECKHAND_TESTS=OFF -DDECKHAND_BENCH=OFF >/dev/null
cmake --build --preset release -j "$(nproc)" --target deckhand
tools/make-sample.sh build/release/deckhand build/sample
build/release/deckhand replay build/sample/mt1-hover.yuyv \
  --camera config/cameras/cam-moire.toml --target config/targets/mt1.toml \
  -c config/samples/mt1-hover.toml --out build/sample/mt1-hover.poses.csv

# deckhand on PATH, as the README's commands call it.
tools/put-on-path.sh build/release/deckhand
