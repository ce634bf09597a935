#!/usr/bin/env bash
# Quick start: install the build dependencies, build the release deckhand, run it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
tools/install-deps.sh build
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target deckhand
build/release/deckhand version --self-check
