#!/bin/busybox sh
# PID 1 of the system-test VM (tests/system/vmtest.py puts it at /init of the initramfs).
#
# Runs every scenario listed in /etc/dh/scenarios, one after the other, each in its own work
# directory and with its own timeout, and reports on the serial console between markers that
# vmtest.py parses:
#   @@DH-BOOTED kernel=<release>@@
#   @@DH-BEGIN <name>@@ ... scenario output ... @@DH-END <name> rc=<status>@@
#   @@DH-PEER <name>@@   (the scenario wants its host peer on ttyS1; we wait for "@@GO@@")
#   @@DH-ALL-DONE@@  then the results disk is written: @@DH-DISK rc=<status>@@
# The contract a scenario sees is documented in docs/system-tests.md.

/bin/busybox mkdir -p /proc /sys /dev /tmp /run /usr/bin /usr/sbin /sbin /bin
/bin/busybox --install -s
export PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin
export HOME=/root LD_LIBRARY_PATH=/usr/local/lib

mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/pts /dev/shm /root
mount -t devpts devpts /dev/pts
mount -t tmpfs tmpfs /dev/shm
mount -t tmpfs -o size=75% tmpfs /tmp
mount -t debugfs debugfs /sys/kernel/debug 2>/dev/null
if modprobe configfs 2>/dev/null || [ -d /sys/kernel/config ]; then
  mount -t configfs configfs /sys/kernel/config 2>/dev/null
fi
hostname dh-vm
ip link set lo up 2>/dev/null
# The console is also the harness's input (the "@@GO@@" handshake): do not echo it back.
stty -echo 2>/dev/null

modprobe virtio_pci 2>/dev/null
modprobe virtio_blk 2>/dev/null
mkdir -p /out
kernel=$(uname -r)
cut -d' ' -f1 /proc/modules >/run/dh-base-modules

# Every scenario starts from the same VM: what one leaves behind (processes, loaded modules
# with their devices and interfaces, /dev/v4l links) must not change the next one.
cleanup() {
  for p in /proc/[0-9]*; do
    pid=${p#/proc/}
    [ "$pid" = 1 ] && continue
    [ -e "$p/exe" ] || continue # kernel threads have no executable
    kill -9 "$pid" 2>/dev/null
  done
  wait 2>/dev/null
  # /proc/modules lists the newest first, so users go before what they use; a second pass
  # catches modules that were still referenced during the first.
  for pass in 1 2 3; do
    for m in $(cut -d' ' -f1 /proc/modules); do
      grep -qx "$m" /run/dh-base-modules || rmmod "$m" 2>/dev/null
    done
  done
  left=$(cut -d' ' -f1 /proc/modules | grep -vxF -f /run/dh-base-modules | tr '\n' ' ')
  [ -z "$left" ] || echo "init: could not unload after the scenario: $left"
  rm -rf /dev/v4l
}

echo "@@DH-BOOTED kernel=$kernel@@"

# One scenario per line: "<name> <timeout_s> <wants_peer 0|1>".
while read -r name timeout_s wants_peer; do
  [ -n "$name" ] || continue
  out=/out/$name
  work=/tmp/work/$name
  mkdir -p "$out" "$work"
  dmesg -c >/dev/null 2>&1
  if [ "$wants_peer" = 1 ]; then
    # Bytes an earlier scenario's peer sent after its scenario ended (a streaming device) must
    # not reach this one: drain ttyS1 until it has been quiet for 0.3 s, before the new peer
    # starts (from then on no byte is lost).
    stty -F /dev/ttyS1 raw -echo min 0 time 3 2>/dev/null && timeout 5 cat /dev/ttyS1 >/dev/null
    echo "@@DH-PEER $name@@"
    go=""
    while [ "$go" != "@@GO@@" ]; do
      read -r go </dev/console || break
    done
  fi
  echo "@@DH-BEGIN $name@@"
  # Output goes to a file, not through a pipe: a background process the scenario leaves behind
  # would hold a pipe open and hang us; a file it may keep.
  (
    cd "$work" || exit 125
    export DH_SCENARIO="$name" DH_OUT="$out" DH_WORK="$work" DH_KERNEL="$kernel"
    export DH_FILES="/scenarios/$name.files" DH_INPUTS=/inputs DH_SERIAL1=/dev/ttyS1
    export DH_TIMEOUT_S="$timeout_s"
    exec timeout -s TERM "$timeout_s" sh /scenarios/"$name".sh </dev/null >"$out/log.txt" 2>&1
  )
  rc=$?
  cleanup
  cat "$out/log.txt"
  dmesg -c >"$out/dmesg.txt" 2>&1
  echo "@@DH-END $name rc=$rc@@"
  rm -rf "$work"
done </etc/dh/scenarios

echo "@@DH-ALL-DONE@@"
sync
if [ -b /dev/vda ]; then
  tar -c -f /dev/vda -C /out .
  disk_rc=$?
  sync
else
  disk_rc=127
fi
echo "@@DH-DISK rc=$disk_rc@@"
poweroff -f
