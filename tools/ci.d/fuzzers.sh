#!/usr/bin/env bash
# Every parser's libFuzzer target for a bounded time (issue 7): 15 s each in CI.
set -euo pipefail
exec "$(dirname "$0")/../run-fuzzers.sh" "${DECKHAND_FUZZ_SECONDS:-15}"
