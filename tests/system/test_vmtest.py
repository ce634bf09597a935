#!/usr/bin/env python3
"""Self-test of the VM harness's host-side pieces (no VM): the initramfs writer read back by
GNU cpio (an independent reader), scenario directives and their errors, ELF interpreter
detection, and module dependency resolution against the installed Debian kernel."""
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import vmtest  # noqa: E402


class CpioTest(unittest.TestCase):
    def test_gnu_cpio_reads_what_we_write(self):
        with tempfile.TemporaryDirectory() as d:
            arc = Path(d) / "a.cpio"
            c = vmtest.Cpio(arc)
            c.file("bin/tool", b"#!/bin/sh\necho hi\n", 0o755)
            c.file("etc/deep/nested/file.txt", b"x" * 1001)  # odd size: padding
            c.symlink("bin/sh", "busybox")
            c.chardev("dev/console", 5, 1)
            c.close()
            with open(arc, "rb") as f:
                listing = subprocess.run(["cpio", "-itv", "--quiet"], stdin=f,
                                         capture_output=True, text=True, check=True).stdout
            names = [line.split()[-1] if "->" not in line else line.split()[-3]
                     for line in listing.splitlines()]
            for want in ("bin", "bin/tool", "etc/deep/nested/file.txt", "bin/sh", "dev/console"):
                self.assertIn(want, names)
            self.assertIn("-> busybox", listing)
            self.assertRegex(listing, r"crw------- .* 5, +1 .*dev/console")
            out = Path(d) / "x"
            out.mkdir()
            with open(arc, "rb") as f:
                subprocess.run(["cpio", "-id", "--quiet", "--no-absolute-filenames",
                                "bin/tool", "etc/deep/nested/file.txt"],
                               stdin=f, cwd=out, check=True)
            self.assertEqual((out / "etc/deep/nested/file.txt").read_bytes(), b"x" * 1001)
            self.assertTrue(os.access(out / "bin/tool", os.X_OK))


class ScenarioTest(unittest.TestCase):
    def write(self, d, text):
        p = Path(d) / "s.sh"
        p.write_text(text)
        return p

    def test_directives(self):
        with tempfile.TemporaryDirectory() as d:
            s = vmtest.parse_scenario(self.write(
                d, "#!/bin/sh\n# what it does\n#@ timeout: 42\n#@ targets: rt\n"
                   "#@ input: build:x/y.bin\n. /scenarios/lib.sh\n#@ timeout: 1\n"))
            self.assertEqual(s.timeout_s, 42)  # directives after the header are not read
            self.assertEqual(s.targets, ["rt"])
            self.assertEqual(s.inputs, ["build:x/y.bin"])
            self.assertIsNone(s.peer)

    def test_errors_name_file_and_line(self):
        with tempfile.TemporaryDirectory() as d:
            for text, fragment in [("#@ timeout: soon\n", ":1: timeout must be"),
                                   ("#\n#@ targets: arm\n", ":2: targets must be among"),
                                   ("#@ serial1-peer: host/none.py\n", "not found"),
                                   ("#@ timeuot: 5\n", "unknown directive 'timeuot'")]:
                with self.assertRaises(vmtest.HarnessError) as e:
                    vmtest.parse_scenario(self.write(d, text))
                self.assertIn(fragment, str(e.exception))

    def test_every_shipped_scenario_parses(self):
        names = [s.name for s in vmtest.all_scenarios()]
        self.assertIn("vm_boot", names)
        self.assertEqual(len(names), len(set(names)))


class ElfTest(unittest.TestCase):
    def test_static_and_dynamic(self):
        self.assertIsNone(vmtest.elf_interpreter(vmtest.find_busybox()))
        self.assertRegex(vmtest.elf_interpreter(Path("/bin/ls")), r"^/lib.*/ld-linux.*\.so\.\d")
        with tempfile.NamedTemporaryFile() as f:
            f.write(b"#!/bin/sh\n")
            f.flush()
            with self.assertRaises(vmtest.HarnessError):
                vmtest.elf_interpreter(Path(f.name))


class ModulesTest(unittest.TestCase):
    def test_vivid_pulls_in_videodev_from_the_target_kernel(self):
        k = vmtest.resolve_kernel("generic")
        files, missing = vmtest.module_files(k, ["vivid", "no-such-module"])
        self.assertEqual(missing, ["no-such-module"])
        names = [f.name for f in files]
        self.assertIn("videodev.ko", names)
        self.assertEqual(names[-1], "vivid.ko")  # dependencies first
        self.assertTrue(all(str(f).startswith(str(k.modules)) for f in files))


if __name__ == "__main__":
    unittest.main(verbosity=2)
