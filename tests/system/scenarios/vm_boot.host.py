#!/usr/bin/env python3
"""Host side of vm_boot: the file the VM wrote reached the host through the results disk."""
import sys
from pathlib import Path

out = Path(sys.argv[1])
text = (out / "hello.txt").read_text()
if text != "hello from the VM\n":
    print(f"hello.txt has {text!r}")
    sys.exit(1)
print("hello.txt came back through the results disk")
