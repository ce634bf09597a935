#!/usr/bin/env python3
"""Host peer: a MicroStrain 3DM-GX1 on the VM's ttyS1, written from PROTOCOLS.md alone.

Independent of deckhand's own encoder (src/imu/gx1_protocol): answers the start-up dialogue
(stop continuous mode `10 00 00`, EEPROM reads `28 hi lo`, start continuous mode `10 00 cmd`)
and then streams 0x31 packets (Euler, acceleration, rate, timer) at RATE_HZ for a vehicle at
rest and level: attitude (0, 0, YAW_DEG), specific force (0, 0, -g), no rotation. Every
GARBAGE_EVERY-th packet is preceded by a burst of garbage rich in header bytes, which the
guest's parser has to skip.

stdin is what the guest writes to ttyS1, stdout goes to it (tests/system: serial1-peer). At the
end of input the peer exits 0 only when the guest performed the dialogue in order: one stop,
the three gain-scale reads (130, 230, 232), one start of 0x31 continuous mode."""
import struct
import sys
import threading
import time

RATE_HZ = 100.0
TICK_S = 6.5536e-3  # the device timer's default period
GYRO_GAIN = 7000
ACCEL_GAIN = 8500
MAG_GAIN = 2000
EEPROM = {130: GYRO_GAIN, 230: ACCEL_GAIN, 232: MAG_GAIN}
YAW_DEG = 10.0
GARBAGE_EVERY = 250
GARBAGE = bytes([0x31, 0x00, 0x31, 0x10, 0x28, 0x31, 0xFF])

out_lock = threading.Lock()
start_time = time.monotonic()
streaming = threading.Event()
quit_event = threading.Event()
commands = []
sent = {"packets": 0, "garbage": 0}


def ticks():
    return int((time.monotonic() - start_time) / TICK_S) & 0xFFFF


def reply(command, words):
    """Header byte, big-endian words, checksum = (header + sum of words) mod 65536."""
    body = struct.pack(">%dH" % len(words), *[w & 0xFFFF for w in words])
    checksum = (command + sum(w & 0xFFFF for w in words)) & 0xFFFF
    return bytes([command]) + body + struct.pack(">H", checksum)


def counts(value, scale):
    return max(-32768, min(32767, round(value * scale)))


def data_packet(index, first_tick):
    """Packet `index` of the stream: its timer is that of a device sampling every 1/RATE_HZ
    (strictly increasing, 1 or 2 ticks apart), whatever the host's scheduling did to the send."""
    euler = [0, 0, counts(YAW_DEG, 65536.0 / 360.0)]
    accel_g = [0.0, 0.0, -1.0]  # specific force at rest, FRD: up is -z
    accel = [counts(a, 32768000.0 / ACCEL_GAIN) for a in accel_g]
    rate = [0, 0, 0]
    tick = (first_tick + int(index / RATE_HZ / TICK_S)) & 0xFFFF
    return reply(0x31, euler + accel + rate + [tick])


def write(data):
    with out_lock:
        sys.stdout.buffer.write(data)
        sys.stdout.buffer.flush()


def streamer():
    period = 1.0 / RATE_HZ
    next_t = time.monotonic()
    index = 0
    first_tick = ticks()
    while not quit_event.is_set():
        if not streaming.wait(0.05):
            next_t = time.monotonic()
            index = 0
            first_tick = ticks()
            continue
        next_t += period
        delay = next_t - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        if not streaming.is_set():
            continue
        if sent["packets"] % GARBAGE_EVERY == GARBAGE_EVERY - 1:
            write(GARBAGE)
            sent["garbage"] += 1
        try:
            write(data_packet(index, first_tick))
        except BrokenPipeError:
            return
        index += 1
        sent["packets"] += 1


def handle(cmd):
    commands.append(cmd)
    if cmd[0] == 0x10:
        if cmd[2] == 0:
            streaming.clear()
            return
        write(reply(0x10, [cmd[2], ticks()]))
        streaming.set()
    elif cmd[0] == 0x28:
        address = (cmd[1] << 8) | cmd[2]
        write(reply(0x28, [EEPROM.get(address, 0), ticks()]))


def main():
    thread = threading.Thread(target=streamer, daemon=True)
    thread.start()
    pending = b""
    while True:
        chunk = sys.stdin.buffer.read1(4096)
        if not chunk:
            break
        pending += chunk
        while pending:
            need = 3 if pending[0] in (0x10, 0x28) else 1
            if len(pending) < need:
                break
            cmd, pending = pending[:need], pending[need:]
            if need == 1:
                print(f"gx1: ignored byte {cmd[0]:#04x}", file=sys.stderr)
                continue
            handle(cmd)
    quit_event.set()
    streaming.set()
    thread.join(timeout=2)
    shown = [c.hex(" ") for c in commands]
    print(f"gx1: commands {shown}; sent {sent['packets']} packets, "
          f"{sent['garbage']} garbage bursts", file=sys.stderr)
    expected = [bytes([0x10, 0, 0]), bytes([0x28, 0, 130]), bytes([0x28, 0, 230]),
                bytes([0x28, 0, 232]), bytes([0x10, 0, 0x31])]
    # The guest may stop streaming when it shuts down; anything else is a protocol error.
    dialogue = commands[:len(expected)]
    rest = commands[len(expected):]
    ok = dialogue == expected and all(c == bytes([0x10, 0, 0]) for c in rest)
    if not ok:
        print(f"gx1: FAIL: expected the dialogue {[c.hex(' ') for c in expected]}",
              file=sys.stderr)
    if sent["packets"] < 100:
        print("gx1: FAIL: fewer than 100 packets streamed", file=sys.stderr)
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
