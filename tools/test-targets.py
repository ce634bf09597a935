#!/usr/bin/env python3
"""The project's executables that a configured build tree's tests run, read from its
CTestTestfile.cmake files (ctest -N cannot say: it omits the command of a test whose program
is not built yet). A test counts unless one of its labels is excluded; an executable counts
when it is a test's command or appears in its arguments (e.g. -DDECKHAND=.../deckhand).

  tools/test-targets.py BUILD_DIR EXCLUDED_LABEL... < executable target names
prints the target names (basenames), one per line, always including deckhand."""
import os
import re
import sys

build, excluded = sys.argv[1], set(sys.argv[2:])
exes = {os.path.basename(line.strip()) for line in sys.stdin if line.strip()}
tests, labels = {}, {}
for root, _, files in os.walk(build):
    if "CTestTestfile.cmake" not in files:
        continue
    text = open(os.path.join(root, "CTestTestfile.cmake"), encoding="utf-8").read()
    for m in re.finditer(r'add_test\(\[=\[(.+?)\]=\] (.*)\)\s*$', text, re.M):
        tests[m.group(1)] = re.findall(r'"((?:[^"\\]|\\.)*)"', m.group(2))
    for m in re.finditer(r'set_tests_properties\(\[=\[(.+?)\]=\] PROPERTIES (.*)\)\s*$', text, re.M):
        lm = re.search(r'LABELS "([^"]*)"', m.group(2))
        if lm:
            labels[m.group(1)] = set(lm.group(1).split(";"))
names = {"deckhand"}
for name, args in tests.items():
    if labels.get(name, set()) & excluded:
        continue
    for arg in args:
        for part in arg.split("="):
            if os.path.basename(part) in exes:
                names.add(os.path.basename(part))
print("\n".join(sorted(names)))
