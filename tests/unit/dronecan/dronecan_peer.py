#!/usr/bin/python3
"""Independent DroneCAN peer for the codec tests, written from the specification (not from the
C++ code): reads and writes can-utils log files (candump -L) through python-can's
CanutilsLogReader / CanutilsLogWriter.

  dronecan_peer.py decode LOG      one line per completed transfer on stdout:
      node_status src=N tid=T uptime=U health=H mode=M sub_mode=S vendor=V
      range src=N tid=T usec=U sensor_id=I roll=R pitch=P yaw=Y defined=D fov=F type=T reading=K range=X
  dronecan_peer.py encode-range LOG SRC TID RANGE_M SENSOR_ID     writes one Measurement transfer
"""
import struct
import sys

import can

SIG = {341: 0x0F0868D0C1A7C6F1, 1050: 0x68FFFE70FC771952}  # published (PROTOCOLS.md)


def crc16(data, crc=0xFFFF):
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def transfer_crc(sig, payload):
    return crc16(payload, crc16(sig.to_bytes(8, "little")))


def bits_of(payload):
    return "".join(format(b, "08b") for b in payload)


def take(bits, pos, n, signed=False):
    """DSDL v0 scalar: n bits MSB-first; bytes of the value little-endian, partial last byte in
    the top bits of its byte."""
    chunk = bits[pos:pos + n]
    full, rest = divmod(n, 8)
    value = 0
    for i in range(full):
        value |= int(chunk[8 * i:8 * i + 8], 2) << (8 * i)
    if rest:
        value |= int(chunk[8 * full:], 2) << (8 * full)
    if signed and value & (1 << (n - 1)):
        value -= 1 << n
    return value, pos + n


def half(u):
    return struct.unpack("<e", struct.pack("<H", u))[0]


def decode(path):
    sessions = {}
    for msg in can.CanutilsLogReader(path):
        if not msg.is_extended_id or msg.is_error_frame:
            continue
        type_id = (msg.arbitration_id >> 8) & 0xFFFF
        src = msg.arbitration_id & 0x7F
        if msg.arbitration_id & 0x80 or type_id not in SIG:
            continue
        data = bytes(msg.data)
        tail = data[-1]
        start, end, toggle, tid = tail & 0x80, tail & 0x40, bool(tail & 0x20), tail & 0x1F
        key = (type_id, src)
        if start and end:
            payload = data[:-1]
        elif start:
            sessions[key] = {"tid": tid, "toggle": True, "crc": data[0] | data[1] << 8,
                             "buf": bytearray(data[2:-1])}
            continue
        else:
            s = sessions.get(key)
            if s is None or s["tid"] != tid or s["toggle"] != toggle:
                sessions.pop(key, None)
                continue
            s["buf"] += data[:-1]
            s["toggle"] = not toggle
            if not end:
                continue
            sessions.pop(key)
            payload = bytes(s["buf"])
            if transfer_crc(SIG[type_id], payload) != s["crc"]:
                print(f"bad_crc src={src} tid={tid}")
                continue
        bits = bits_of(payload)
        if type_id == 341:
            uptime, p = take(bits, 0, 32)
            health, p = take(bits, p, 2)
            mode, p = take(bits, p, 3)
            sub, p = take(bits, p, 3)
            vendor, p = take(bits, p, 16)
            print(f"node_status src={src} tid={tid} uptime={uptime} health={health} mode={mode} "
                  f"sub_mode={sub} vendor={vendor}")
        else:
            usec, p = take(bits, 0, 56)
            sid, p = take(bits, p, 8)
            r, p = take(bits, p, 5, True)
            pi, p = take(bits, p, 5, True)
            y, p = take(bits, p, 5, True)
            d, p = take(bits, p, 1)
            fov, p = take(bits, p, 16)
            st, p = take(bits, p, 5)
            rt, p = take(bits, p, 3)
            rng, p = take(bits, p, 16)
            print(f"range src={src} tid={tid} usec={usec} sensor_id={sid} roll={r} pitch={pi} "
                  f"yaw={y} defined={d} fov={half(fov):.6g} type={st} reading={rt} "
                  f"range={half(rng):.6g}")


def put(fields):
    """fields: (value, nbits); returns bytes, same convention as take()."""
    bits = ""
    for value, n in fields:
        value &= (1 << n) - 1
        le = value.to_bytes((n + 7) // 8, "little")
        full, rest = divmod(n, 8)
        for i in range(full):
            bits += format(le[i], "08b")
        if rest:
            bits += format(le[full], "0%db" % rest)
    bits += "0" * (-len(bits) % 8)
    return bytes(int(bits[i:i + 8], 2) for i in range(0, len(bits), 8))


def encode_range(path, src, tid, range_m, sensor_id):
    h = lambda x: struct.unpack("<H", struct.pack("<e", x))[0]
    payload = put([(123456789, 56), (sensor_id, 8), (0, 5), (-6, 5), (0, 5), (1, 1),
                   (h(0.05), 16), (2, 5), (1, 3), (h(range_m), 16)])
    stream = transfer_crc(SIG[1050], payload).to_bytes(2, "little") + payload
    can_id = (20 << 24) | (1050 << 8) | src
    writer = can.CanutilsLogWriter(path, channel="vcan0")
    chunks = [stream[i:i + 7] for i in range(0, len(stream), 7)]
    for k, c in enumerate(chunks):
        tail = (0x80 if k == 0 else 0) | (0x40 if k == len(chunks) - 1 else 0) | \
               (0x20 if k % 2 else 0) | tid
        writer.on_message_received(can.Message(timestamp=1000.0 + k * 0.001, arbitration_id=can_id,
                                               is_extended_id=True, data=c + bytes([tail])))
    writer.stop()


if __name__ == "__main__":
    if sys.argv[1] == "decode":
        decode(sys.argv[2])
    elif sys.argv[1] == "encode-range":
        encode_range(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5]),
                     int(sys.argv[6]))
    else:
        sys.exit("usage: dronecan_peer.py decode LOG | encode-range LOG SRC TID RANGE SENSOR")
