#!/usr/bin/env bash
# Fails unless BINARY is a fully static ELF: `file` says "statically linked" and there is no
# PT_INTERP (no dynamic loader). Works for every architecture's ELF from the host.
set -euo pipefail
bin=${1:?usage: check-static.sh BINARY}
[ -f "$bin" ] || { echo "check-static: $bin: no such file" >&2; exit 2; }
desc=$(file -b "$bin")
if ! grep -q "statically linked" <<<"$desc"; then
  echo "check-static: $bin is not statically linked: $desc" >&2
  exit 1
fi
if readelf -lW "$bin" | grep -q "INTERP"; then
  echo "check-static: $bin has a PT_INTERP program header" >&2
  exit 1
fi
if readelf -dW "$bin" 2>/dev/null | grep -q "NEEDED"; then
  echo "check-static: $bin needs shared libraries" >&2
  exit 1
fi
echo "check-static: $bin: $desc"
