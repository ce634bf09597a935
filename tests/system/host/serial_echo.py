#!/usr/bin/env python3
"""Host peer for the vm_serial1 scenario: proves the VM's ttyS1 reaches a host program.

Reads lines from the VM (stdin = bytes the guest wrote to ttyS1), answers each "ping N" with
"pong N" reversed-case as a transformation the guest can check, and on end of input (scenario
over) exits 0 only if it saw exactly the pings 1..5 in order."""
import sys

seen = []
buf = b""
while True:
    chunk = sys.stdin.buffer.read1(4096)
    if not chunk:
        break
    buf += chunk
    while b"\n" in buf:
        line, buf = buf.split(b"\n", 1)
        line = line.strip(b"\r")
        if not line.startswith(b"ping "):
            print(f"ignored {line!r}", file=sys.stderr)
            continue
        n = int(line[5:])
        seen.append(n)
        sys.stdout.buffer.write(b"pong %d\n" % (n * 7))
        sys.stdout.buffer.flush()
print(f"pings seen: {seen}", file=sys.stderr)
sys.exit(0 if seen == [1, 2, 3, 4, 5] else 1)
