#!/bin/sh
# System scenario: the GPIO PPM emitter (GPIO character device v2 uAPI) against the kernel's
# gpio-sim driver, inside the qemu VM of tests/system. The host has no gpiochip; this is where
# GpioChipLine's ioctls meet a real kernel.
#
# Usage (in the guest, as root): gpio_ppm.sh [DECKHAND]   (default: deckhand on PATH)
# Needs CONFIG_GPIO_SIM (module gpio-sim) and configfs. Exit 0 = pass; any failure says why.
set -eu
DECKHAND=${1:-deckhand}
CFG=/sys/kernel/config/gpio-sim
NAME=deckhand-ppm
fail() { echo "gpio_ppm: FAIL: $*" >&2; exit 1; }

modprobe gpio-sim 2>/dev/null || [ -d "$CFG" ] || fail "no gpio-sim (modprobe gpio-sim failed)"
[ -d /sys/kernel/config ] || fail "no configfs"
mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config
[ -d "$CFG" ] || fail "$CFG missing after modprobe"

cleanup() {
  [ -e "$CFG/$NAME/live" ] && echo 0 > "$CFG/$NAME/live" || true
  rmdir "$CFG/$NAME/bank0" 2>/dev/null || true
  rmdir "$CFG/$NAME" 2>/dev/null || true
}
trap cleanup EXIT
mkdir "$CFG/$NAME" "$CFG/$NAME/bank0"
echo 4 > "$CFG/$NAME/bank0/num_lines"
echo 1 > "$CFG/$NAME/live"
chip=$(cat "$CFG/$NAME/bank0/chip_name")
dev=$(cat "$CFG/$NAME/dev_name")
value=/sys/devices/platform/$dev/$chip/sim_gpio2/value
[ -c "/dev/$chip" ] || fail "/dev/$chip missing"
[ -r "$value" ] || fail "$value missing"

# 3 s of PPM on line 2; sample the simulated line meanwhile: both levels must show up.
summary=$(mktemp)
"$DECKHAND" ppm --channels 1500,1500,1000,1500,1200,1800,1500,1500 --emitter gpio \
  --device "/dev/$chip" --gpio-line 2 --duration 3 2> "$summary" &
pid=$!
seen0=0
seen1=0
while kill -0 "$pid" 2>/dev/null; do
  case $(cat "$value") in
    0) seen0=1 ;;
    1) seen1=1 ;;
  esac
done
wait "$pid" || { cat "$summary" >&2; fail "deckhand ppm --emitter gpio exited non-zero"; }
cat "$summary"
grep -q "edge error:" "$summary" || fail "no edge-error summary"
grep -q " 0 errors" "$summary" || fail "line set errors reported"
[ "$seen0" = 1 ] && [ "$seen1" = 1 ] || fail "line never toggled (seen0=$seen0 seen1=$seen1)"
# Wrong line offset on the same chip: a clear error, exit 1.
if "$DECKHAND" ppm --channels 1500,1500,1000,1500 --emitter gpio --device "/dev/$chip" \
     --gpio-line 9 --duration 0.1 2> "$summary"; then
  fail "line 9 of a 4-line chip was accepted"
fi
grep -q "line 9" "$summary" || fail "error does not name the line: $(cat "$summary")"
rm -f "$summary"
echo "gpio_ppm: PASS ($chip)"
