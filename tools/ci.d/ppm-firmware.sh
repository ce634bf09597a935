#!/usr/bin/env bash
# Builds the PPM encoder firmware on its own (as a user flashing it would) and checks it fits an
# ATmega328P with a 2 KiB bootloader: 30 KiB of flash, and .data + .bss leaving ≥ 1 KiB of the
# 2 KiB RAM for the stack.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$root/build/firmware/ppm-encoder
make -s -C "$root/firmware/ppm-encoder" BUILD="$out" >/dev/null
read -r text data bss _ < <(avr-size "$out/ppm-encoder.elf" | tail -1)
echo "ppm-encoder: text $text, data $data, bss $bss bytes"
[ "$((text + data))" -le 30720 ] || { echo "ppm-encoder: flash image too large" >&2; exit 1; }
[ "$((data + bss))" -le 1024 ] || { echo "ppm-encoder: static RAM over 1 KiB" >&2; exit 1; }
[ -s "$out/ppm-encoder.hex" ] || { echo "ppm-encoder: no HEX file" >&2; exit 1; }
