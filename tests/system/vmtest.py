#!/usr/bin/env python3
"""System tests in a real Linux kernel under qemu-system-x86_64 (docs/system-tests.md).

  vmtest.py list  --target generic                      scenarios that run on a target
  vmtest.py boot  --target generic --build-dir B --results R [--only NAME ...]
  vmtest.py check --results R --scenario NAME           one ctest result per scenario
  vmtest.py run   --target generic --build-dir B [--only NAME ...]   boot + check all

`boot` builds an initramfs (busybox-static, the static deckhand from the build tree, the
scenarios, the modules of Debian's packaged kernel for the target with their dependencies, and
host tools with their shared libraries), boots it once, runs every scenario in it and collects
per-scenario exit statuses from the serial console and files from a virtio results disk. A host
peer process can be attached to the VM's second serial port for the scenario that asks for it.
`check` turns one scenario's result into a pass/fail with its log, so ctest reports every
scenario separately while the VM boots once per target.

Only the Python standard library is used; the initramfs is written without cpio(1) or root.
"""
from __future__ import annotations

import argparse
import gzip
import json
import os
import re
import selectors
import shutil
import signal
import socket
import stat
import struct
import subprocess
import sys
import tarfile
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE_DIR = HERE.parent.parent
SCENARIO_DIR = HERE / "scenarios"
TARGETS = {
    # target name -> Debian meta package whose dependency names the kernel release
    "generic": "linux-image-amd64",
    "rt": "linux-image-rt-amd64",
}
BOOT_TIMEOUT_S = 180  # kernel + init up to @@DH-BOOTED (TCG, no KVM: typically 3-10 s)
SCENARIO_GRACE_S = 30  # beyond the in-VM timeout before the host gives up on the VM
DEFAULT_TIMEOUT_S = 60
MARKER = re.compile(r"@@DH-(BOOTED|BEGIN|END|PEER|ALL-DONE|DISK)\s*(.*?)@@")


class HarnessError(Exception):
    """A problem with the host side (missing qemu, kernel, binary): reported, exit status 2."""


# ---- scenarios --------------------------------------------------------------------------------


@dataclass
class Scenario:
    name: str
    path: Path
    timeout_s: int = DEFAULT_TIMEOUT_S
    targets: list[str] = field(default_factory=lambda: list(TARGETS))
    peer: str | None = None  # host peer program (relative to tests/system) on ttyS1
    inputs: list[str] = field(default_factory=list)
    host_check: Path | None = None

    @property
    def files_dir(self) -> Path:
        return self.path.with_suffix(".files")


def parse_scenario(path: Path) -> Scenario:
    """Reads the `#@ key: value` directives of a scenario's leading comment block."""
    s = Scenario(name=path.stem, path=path)
    for lineno, line in enumerate(path.read_text().splitlines(), 1):
        if not line.startswith("#"):
            if line.strip():
                break
            continue
        m = re.match(r"#@\s*([a-z0-9-]+)\s*:\s*(.*?)\s*$", line)
        if not m:
            continue
        key, value = m.groups()
        where = f"{path}:{lineno}"
        if key == "timeout":
            if not value.isdigit() or not 1 <= int(value) <= 1800:
                raise HarnessError(f"{where}: timeout must be 1..1800 seconds, got '{value}'")
            s.timeout_s = int(value)
        elif key == "targets":
            names = value.split()
            bad = [n for n in names if n not in TARGETS]
            if bad or not names:
                raise HarnessError(f"{where}: targets must be among {' '.join(TARGETS)}, "
                                   f"got '{value}'")
            s.targets = names
        elif key == "serial1-peer":
            s.peer = value
            if not (HERE / value).is_file():
                raise HarnessError(f"{where}: serial1-peer {value} not found in {HERE}")
        elif key == "input":
            s.inputs.append(value)
        else:
            raise HarnessError(f"{where}: unknown directive '{key}' "
                               "(timeout, targets, serial1-peer, input)")
    host = path.with_name(path.stem + ".host.py")
    s.host_check = host if host.is_file() else None
    return s


def all_scenarios() -> list[Scenario]:
    return [parse_scenario(p) for p in sorted(SCENARIO_DIR.glob("*.sh"))]


def scenarios_for(target: str, only: list[str] | None) -> list[Scenario]:
    chosen = [s for s in all_scenarios() if target in s.targets]
    if only:
        names = {s.name for s in chosen}
        unknown = [n for n in only if n not in names]
        if unknown:
            raise HarnessError(f"no scenario {', '.join(unknown)} for target {target}")
        chosen = [s for s in chosen if s.name in only]
    return chosen


# ---- kernel, binaries -------------------------------------------------------------------------


@dataclass
class Kernel:
    release: str
    image: Path
    modules: Path


def resolve_kernel(target: str) -> Kernel:
    meta = TARGETS[target]
    release = None
    try:
        deps = subprocess.run(["dpkg-query", "-W", "-f=${Depends}", meta], capture_output=True,
                              text=True, check=True).stdout
        m = re.search(r"linux-image-(\S+)", deps)
        release = m.group(1) if m else None
    except (OSError, subprocess.CalledProcessError):
        pass
    if release is None:
        raise HarnessError(f"kernel for target '{target}': Debian package {meta} is not installed "
                           "(tools/install-deps.sh system)")
    image = Path(f"/boot/vmlinuz-{release}")
    modules = Path(f"/lib/modules/{release}")
    for p in (image, modules):
        if not p.exists():
            raise HarnessError(f"kernel {release} for target '{target}': {p} is missing")
    if not os.access(image, os.R_OK):
        raise HarnessError(f"{image} is not readable by this user")
    return Kernel(release, image, modules)


def elf_interpreter(path: Path) -> str | None:
    """PT_INTERP of an ELF file, or None for a static executable. Raises on non-ELF."""
    with open(path, "rb") as f:
        ident = f.read(16)
        if ident[:4] != b"\x7fELF":
            raise HarnessError(f"{path} is not an ELF executable")
        is64 = ident[4] == 2
        end = "<" if ident[5] == 1 else ">"
        f.seek(0)
        hdr = f.read(64)
        if is64:
            phoff, = struct.unpack_from(end + "Q", hdr, 32)
            phentsize, phnum = struct.unpack_from(end + "HH", hdr, 54)
        else:
            phoff, = struct.unpack_from(end + "I", hdr, 28)
            phentsize, phnum = struct.unpack_from(end + "HH", hdr, 42)
        for i in range(phnum):
            f.seek(phoff + i * phentsize)
            ph = f.read(phentsize)
            p_type, = struct.unpack_from(end + "I", ph, 0)
            if p_type == 3:  # PT_INTERP
                if is64:
                    off, = struct.unpack_from(end + "Q", ph, 8)
                    size, = struct.unpack_from(end + "Q", ph, 32)
                else:
                    off, = struct.unpack_from(end + "I", ph, 4)
                    size, = struct.unpack_from(end + "I", ph, 16)
                f.seek(off)
                return f.read(size).rstrip(b"\0").decode()
    return None


def shared_libraries(binary: Path) -> list[Path]:
    """Absolute paths of the loader and every shared library `binary` needs (from ldd)."""
    out = subprocess.run(["ldd", str(binary)], capture_output=True, text=True).stdout
    libs = []
    for line in out.splitlines():
        m = re.search(r"=>\s*(/\S+)", line) or re.match(r"\s*(/\S+)", line)
        if m:
            libs.append(Path(m.group(1)))
    return libs


# ---- initramfs --------------------------------------------------------------------------------


class Cpio:
    """Writes a newc cpio archive (what the kernel unpacks as initramfs), gzip-compressed.

    Entries are written in sorted order with fixed owner and mtime, so the same inputs give the
    same image."""

    def __init__(self, path: Path):
        self._out = open(path, "wb")
        self._ino = 1000
        self._seen: set[str] = set()

    def _entry(self, name: str, mode: int, data: bytes = b"", rdev: tuple[int, int] = (0, 0)):
        self._ino += 1
        fields = [self._ino, mode, 0, 0, 1, 0, len(data), 0, 0, rdev[0], rdev[1],
                  len(name) + 1, 0]
        hdr = b"070701" + b"".join(b"%08X" % v for v in fields)
        self._out.write(hdr + name.encode() + b"\0")
        self._pad(len(hdr) + len(name) + 1)
        self._out.write(data)
        self._pad(len(data))

    def _pad(self, n: int):
        self._out.write(b"\0" * ((4 - n % 4) % 4))

    def _parents(self, name: str):
        parts = name.split("/")[:-1]
        for i in range(1, len(parts) + 1):
            self.dir("/".join(parts[:i]))

    def dir(self, name: str):
        name = name.strip("/")
        if name and name not in self._seen:
            self._parents(name)
            self._seen.add(name)
            self._entry(name, stat.S_IFDIR | 0o755)

    def file(self, name: str, data: bytes, mode: int = 0o644):
        name = name.strip("/")
        self._parents(name)
        self._seen.add(name)
        self._entry(name, stat.S_IFREG | mode, data)

    def symlink(self, name: str, target: str):
        name = name.strip("/")
        self._parents(name)
        self._seen.add(name)
        self._entry(name, stat.S_IFLNK | 0o777, target.encode())

    def chardev(self, name: str, major: int, minor: int, mode: int = 0o600):
        name = name.strip("/")
        self._parents(name)
        self._seen.add(name)
        self._entry(name, stat.S_IFCHR | mode, rdev=(major, minor))

    def tree(self, dest: str, src: Path):
        for p in sorted(src.rglob("*")):
            rel = f"{dest}/{p.relative_to(src)}"
            if p.is_symlink():
                self.symlink(rel, os.readlink(p))
            elif p.is_dir():
                self.dir(rel)
            else:
                self.file(rel, p.read_bytes(), p.stat().st_mode & 0o777)

    def close(self):
        self._entry("TRAILER!!!", 0)
        self._out.close()


def without_debug_info(binary: Path, stage: Path) -> bytes:
    """The binary minus DWARF (RelWithDebInfo: 14 MiB -> 2.5 MiB): the firmware copies the
    initramfs into the VM at emulated speed, so every MiB costs boot time."""
    strip = shutil.which("strip")
    if strip is None:
        return binary.read_bytes()
    stage.mkdir(parents=True, exist_ok=True)
    out = stage / (binary.name + ".stripped")
    subprocess.run([strip, "--strip-debug", "-o", str(out), str(binary)], check=True)
    data = out.read_bytes()
    out.unlink()
    return data


def find_busybox() -> Path:
    for p in (Path("/bin/busybox"), Path("/usr/bin/busybox")):
        if p.is_file():
            if elf_interpreter(p) is not None:
                raise HarnessError(f"{p} is dynamically linked: install busybox-static")
            return p
    raise HarnessError("busybox not found: install busybox-static")


def module_files(kernel: Kernel, names: list[str]) -> tuple[list[Path], list[str]]:
    files: list[Path] = []
    missing: list[str] = []
    for name in names:
        r = subprocess.run(["modprobe", "-S", kernel.release, "--show-depends", name],
                           capture_output=True, text=True)
        if r.returncode != 0:
            missing.append(name)
            continue
        for line in r.stdout.splitlines():
            parts = line.split()
            if len(parts) >= 2 and parts[0] == "insmod":
                p = Path(parts[1])
                if p not in files:
                    files.append(p)
    return files, missing


def read_list(path: Path) -> list[str]:
    items = []
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            items.append(line)
    return items


def build_initramfs(dest: Path, kernel: Kernel, target: str, deckhand: Path,
                    scenarios: list[Scenario], extra_tools: list[Path], stage: Path) -> dict:
    """Writes the gzip'd cpio to `dest`; returns what went in (for the log)."""
    info: dict = {"kernel": kernel.release, "tools": [], "missing_tools": [], "modules": [],
                  "missing_modules": []}
    cpio = Cpio(dest)
    for d in ("proc", "sys", "dev", "tmp", "run", "root", "etc/dh", "inputs", "usr/local/lib"):
        cpio.dir(d)
    cpio.chardev("dev/console", 5, 1)
    cpio.chardev("dev/null", 1, 3, 0o666)
    cpio.file("bin/busybox", find_busybox().read_bytes(), 0o755)
    cpio.file("init", (HERE / "init.sh").read_bytes(), 0o755)
    cpio.file("usr/bin/deckhand", without_debug_info(deckhand, stage), 0o755)
    cpio.file("etc/passwd", b"root:x:0:0:root:/root:/bin/sh\n")
    cpio.file("etc/group", b"root:x:0:\nvideo:x:44:\n")
    cpio.file("etc/dh/target", (target + "\n").encode())
    cpio.tree("etc/deckhand", SOURCE_DIR / "config")

    # Host tools and their shared libraries, each library at the path ldd resolved it to.
    libs: set[Path] = set()
    tools = [(n, shutil.which(n)) for n in read_list(HERE / "tools.txt")]
    tools += [(p.name, str(p)) for p in extra_tools]
    for name, where in tools:
        if where is None:
            info["missing_tools"].append(name)
            continue
        path = Path(where).resolve()
        cpio.file(f"usr/local/bin/{name}", path.read_bytes(), 0o755)
        info["tools"].append(name)
        libs.update(shared_libraries(path))
    for lib in sorted(libs):
        cpio.file(str(lib), lib.resolve().read_bytes(), 0o755)
    cpio.file("etc/dh/missing-tools", "".join(n + "\n" for n in info["missing_tools"]).encode())

    # Kernel modules of the *target* kernel, plus a modules.dep made by depmod for that subset.
    mods, missing = module_files(kernel, read_list(HERE / "modules.txt"))
    info["missing_modules"] = missing
    modroot = stage / "lib" / "modules" / kernel.release
    if modroot.exists():
        shutil.rmtree(modroot)
    modroot.mkdir(parents=True)
    for m in mods:
        rel = m.relative_to(kernel.modules)
        (modroot / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(m, modroot / rel)
        info["modules"].append(m.stem)
    for f in ("modules.order", "modules.builtin", "modules.builtin.modinfo"):
        if (kernel.modules / f).exists():
            shutil.copyfile(kernel.modules / f, modroot / f)
    r = subprocess.run(["depmod", "-b", str(stage), kernel.release], capture_output=True,
                       text=True)
    if r.returncode != 0:
        raise HarnessError(f"depmod for {kernel.release} failed: {r.stderr.strip()}")
    cpio.tree(f"lib/modules/{kernel.release}", modroot)
    cpio.file("etc/dh/missing-modules", "".join(n + "\n" for n in missing).encode())

    cpio.file("scenarios/lib.sh", (HERE / "lib.sh").read_bytes())
    listing = []
    for s in scenarios:
        cpio.file(f"scenarios/{s.name}.sh", s.path.read_bytes(), 0o755)
        if s.files_dir.is_dir():
            cpio.tree(f"scenarios/{s.name}.files", s.files_dir)
        listing.append(f"{s.name} {s.timeout_s} {1 if s.peer else 0}\n")
    cpio.file("etc/dh/scenarios", "".join(listing).encode())
    cpio.close()
    return info


def resolve_inputs(s: Scenario, build_dir: Path) -> tuple[list[Path], str | None]:
    """`#@ input: build:PATH` (build tree) or `#@ input: PATH` (source tree) → files in /inputs."""
    found = []
    for spec in s.inputs:
        p = build_dir / spec[6:] if spec.startswith("build:") else SOURCE_DIR / spec
        if not p.is_file():
            return [], f"input {spec} not found at {p} (build it first)"
        found.append(p)
    return found, None


# ---- booting ----------------------------------------------------------------------------------


class Peer:
    """The host program attached to the VM's ttyS1 for one scenario (bytes on stdin/stdout)."""

    def __init__(self, scenario: Scenario, results: Path, env: dict):
        prog = HERE / scenario.peer
        cmd = [sys.executable, str(prog)] if prog.suffix == ".py" else [str(prog)]
        self.log = open(results / f"{scenario.name}.peer.log", "wb")
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=self.log, env=env, cwd=results)
        os.set_blocking(self.proc.stdout.fileno(), False)

    def finish(self, wait_s: float = 10.0) -> int:
        """Closes its input (scenario over) and returns its exit status."""
        try:
            self.proc.stdin.close()
        except BrokenPipeError:
            pass
        try:
            rc = self.proc.wait(wait_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            self.log.write(b"\nvmtest: peer did not exit within 10 s of end of input: killed\n")
            rc = -9
        self.log.close()
        return rc


def use_kvm() -> bool:
    """KVM only when asked for (DECKHAND_VM_ACCEL=kvm) or when it can work (auto).

    A /dev/kvm the process may open is not enough: one machine of this kind had the node but a
    CPU without vmx/svm, and qemu -accel kvm then hung at boot without a byte on the console.
    The default is TCG, which every scenario's timeouts and docs/system-tests.md's figures assume.
    """
    mode = os.environ.get("DECKHAND_VM_ACCEL", "tcg")
    if mode not in ("tcg", "kvm", "auto"):
        raise HarnessError(f"DECKHAND_VM_ACCEL={mode}: expected tcg, kvm or auto")
    if mode != "auto":
        return mode == "kvm"
    if not os.access("/dev/kvm", os.R_OK | os.W_OK):
        return False
    try:
        flags = Path("/proc/cpuinfo").read_text()
    except OSError:
        return False
    return re.search(r"^flags\s*:.*\b(vmx|svm)\b", flags, re.MULTILINE) is not None


def qemu_command(kernel: Kernel, initrd: Path, disk: Path, sock: Path, memory_mib: int,
                 smp: int) -> list[str]:
    qemu = shutil.which("qemu-system-x86_64")
    if qemu is None:
        raise HarnessError("qemu-system-x86_64 not found: install qemu-system-x86")
    accel = ["-accel", "kvm", "-cpu", "host"] if use_kvm() else ["-accel", "tcg", "-cpu", "max"]
    return [qemu, *accel, "-m", str(memory_mib), "-smp", str(smp), "-nodefaults",
            "-display", "none", "-vga", "none", "-no-reboot",
            "-kernel", str(kernel.image), "-initrd", str(initrd),
            "-append", "console=ttyS0 panic=-1 loglevel=3 quiet",
            "-serial", "stdio",
            "-chardev", f"socket,id=serial1,path={sock},server=on,wait=on",
            "-serial", "chardev:serial1",
            "-drive", f"file={disk},format=raw,if=virtio,cache=unsafe"]


@dataclass
class Result:
    name: str
    status: str = "not-run"  # passed | failed | not-run
    rc: int | None = None
    elapsed_s: float | None = None
    peer_rc: int | None = None
    reason: str = ""


def boot(target: str, build_dir: Path, results: Path, only: list[str] | None,
         memory_mib: int, smp: int, disk_mib: int, deckhand: Path | None,
         extra_tools: list[Path]) -> int:
    if results.exists():
        shutil.rmtree(results)
    results.mkdir(parents=True)
    scenarios = scenarios_for(target, only)
    res = {s.name: Result(s.name) for s in scenarios}
    summary_path = results / "summary.json"

    def write_summary(vm: dict):
        summary_path.write_text(json.dumps(
            {"target": target, "vm": vm, "scenarios": [vars(r) for r in res.values()]},
            indent=2) + "\n")

    deckhand = deckhand or build_dir / "deckhand"
    if not deckhand.is_file():
        raise HarnessError(f"{deckhand} not found: build the deckhand target of this build tree")
    interp = elf_interpreter(deckhand)
    if interp is not None:
        raise HarnessError(f"{deckhand} is dynamically linked (interpreter {interp}); the VM "
                           "runs the static flavour (DECKHAND_STATIC=ON, no sanitizer)")
    kernel = resolve_kernel(target)

    runnable = []
    inputs: list[Path] = []
    for s in scenarios:
        files, err = resolve_inputs(s, build_dir)
        if err:
            res[s.name].status, res[s.name].reason = "failed", err
        else:
            runnable.append(s)
            inputs += files
    initrd = results / "initramfs.cpio"
    info = build_initramfs(initrd, kernel, target, deckhand, runnable, extra_tools,
                           results / "stage")
    if inputs:  # appended as a second cpio member: the kernel unpacks them one after the other
        extra = results / "inputs.cpio"
        c = Cpio(extra)
        for p in inputs:
            c.file(f"inputs/{p.name}", p.read_bytes())
        c.close()
        with open(initrd, "ab") as out:
            out.write(extra.read_bytes())
    print(f"vmtest: {target}: kernel {kernel.release}, {len(runnable)} scenarios, "
          f"initramfs {initrd.stat().st_size // 1024} KiB")
    if info["missing_modules"]:
        print(f"vmtest: modules the kernel lacks: {' '.join(info['missing_modules'])}")
    if info["missing_tools"]:
        print(f"vmtest: host tools not installed: {' '.join(info['missing_tools'])}")

    disk = results / "results-disk.img"
    with open(disk, "wb") as f:
        f.truncate(disk_mib * 1024 * 1024)
    sockdir = Path(tempfile.mkdtemp(prefix="dh-vm-"))
    sock = sockdir / "serial1"
    cmd = qemu_command(kernel, initrd, disk, sock, memory_mib, smp)
    (results / "qemu-command.txt").write_text(" ".join(cmd) + "\n")
    vm = {"kernel": kernel.release, "booted": False, "completed": False, "disk_rc": None,
          "qemu_rc": None, "boot_s": None, "total_s": None, "error": ""}
    by_name = {s.name: s for s in runnable}
    console = open(results / "console.log", "wb")
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT)
    serial1 = None
    try:
        deadline = time.monotonic() + 10
        while serial1 is None:
            try:
                serial1 = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
                serial1.connect(str(sock))
            except OSError:
                serial1.close()
                serial1 = None
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise HarnessError(f"qemu did not open {sock}: "
                                       f"{proc.stdout.read().decode(errors='replace')}")
                time.sleep(0.05)
        serial1.setblocking(False)
        os.set_blocking(proc.stdout.fileno(), False)
        sel = selectors.DefaultSelector()
        sel.register(proc.stdout, selectors.EVENT_READ, "console")
        sel.register(serial1, selectors.EVENT_READ, "serial1")
        peer: Peer | None = None
        current: str | None = None
        began = 0.0
        pending = b""
        deadline = t0 + BOOT_TIMEOUT_S
        discarded = 0
        eof = False
        while not eof:
            if time.monotonic() > deadline:
                what = f"scenario {current}" if current else "boot"
                vm["error"] = f"host timeout waiting for the VM during {what}"
                if current:
                    res[current].status, res[current].reason = "failed", vm["error"]
                break
            for key, _ in sel.select(timeout=0.5):
                if key.data == "console":
                    try:
                        chunk = os.read(proc.stdout.fileno(), 65536)
                    except BlockingIOError:
                        continue
                    if not chunk:
                        eof = True
                        break
                    console.write(chunk)
                    pending += chunk
                    *lines, pending = pending.split(b"\n")
                    for raw in lines:
                        m = MARKER.search(raw.decode(errors="replace"))
                        if not m:
                            continue
                        kind, arg = m.groups()
                        now = time.monotonic()
                        if kind == "BOOTED":
                            vm["booted"], vm["boot_s"] = True, round(now - t0, 2)
                            deadline = now + SCENARIO_GRACE_S
                        elif kind == "PEER":
                            s = by_name[arg]
                            env = dict(os.environ, DH_SCENARIO=s.name,
                                       DH_RESULTS=str(results))
                            peer = Peer(s, results, env)
                            sel.register(peer.proc.stdout, selectors.EVENT_READ, "peer")
                            proc.stdin.write(b"@@GO@@\n")
                            proc.stdin.flush()
                        elif kind == "BEGIN":
                            current, began = arg, now
                            deadline = now + by_name[arg].timeout_s + SCENARIO_GRACE_S
                            print(f"vmtest: {target}: {arg} ...", flush=True)
                        elif kind == "END":
                            name, rc = arg.split(" rc=")
                            r = res[name]
                            r.rc, r.elapsed_s = int(rc), round(now - began, 2)
                            if peer is not None:
                                sel.unregister(peer.proc.stdout)
                                r.peer_rc = peer.finish()
                                peer = None
                            r.status = "passed" if r.rc == 0 and r.peer_rc in (None, 0) \
                                else "failed"
                            if r.rc != 0:
                                r.reason = (f"timed out after {by_name[name].timeout_s} s"
                                            if r.rc == 143 else f"exit status {r.rc}")
                            if r.peer_rc not in (None, 0):
                                r.reason += f"{'; ' if r.reason else ''}host peer exit " \
                                            f"status {r.peer_rc}"
                            print(f"vmtest: {target}: {name} {r.status} ({r.elapsed_s} s)"
                                  f"{': ' + r.reason if r.reason else ''}", flush=True)
                            current = None
                            deadline = now + SCENARIO_GRACE_S
                        elif kind == "ALL-DONE":
                            vm["completed"] = True
                            deadline = now + SCENARIO_GRACE_S + disk_mib / 8
                        elif kind == "DISK":
                            vm["disk_rc"] = int(arg.split("=")[1])
                elif key.data == "serial1":
                    try:
                        data = serial1.recv(65536)
                    except BlockingIOError:
                        continue
                    except ConnectionResetError:
                        # QEMU closed the socket with bytes of ours unread (a peer that
                        # streamed until its scenario ended): the end of the line, like EOF.
                        data = b""
                    if not data:
                        sel.unregister(serial1)
                        continue
                    if peer is not None:
                        try:
                            peer.proc.stdin.write(data)
                            peer.proc.stdin.flush()
                        except BrokenPipeError:
                            pass
                    else:
                        discarded += len(data)
                elif key.data == "peer":
                    try:
                        data = os.read(peer.proc.stdout.fileno(), 65536) if peer else b""
                    except BlockingIOError:
                        continue
                    if data:
                        serial1.setblocking(True)
                        serial1.sendall(data)
                        serial1.setblocking(False)
                    elif peer is not None:
                        sel.unregister(peer.proc.stdout)
        if peer is not None:
            peer.finish(1)
        vm["serial1_discarded_bytes"] = discarded
    finally:
        if proc.poll() is None:
            try:
                proc.wait(15 if vm["completed"] else 0.1)
            except subprocess.TimeoutExpired:
                pass
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        vm["qemu_rc"] = proc.returncode
        vm["total_s"] = round(time.monotonic() - t0, 2)
        console.close()
        if serial1 is not None:
            serial1.close()
        shutil.rmtree(sockdir, ignore_errors=True)

    out = results / "out"
    out.mkdir()
    if vm["disk_rc"] == 0:
        extract_results_disk(disk, out)
    disk.unlink()
    for r in res.values():
        if r.status == "not-run" and not r.reason:
            r.reason = "the VM stopped before this scenario finished" if vm["booted"] \
                else "the VM did not boot"
    if not vm["booted"] and not vm["error"]:
        vm["error"] = f"the VM did not boot (qemu exit status {vm['qemu_rc']})"
    elif not vm["completed"] and not vm["error"]:
        vm["error"] = "the VM stopped before running every scenario (kernel panic?)"
    elif vm["completed"] and vm["disk_rc"] != 0:
        vm["error"] = f"writing the results disk failed (status {vm['disk_rc']})"
    write_summary(vm)
    passed = sum(r.status == "passed" for r in res.values())
    print(f"vmtest: {target}: {passed}/{len(res)} scenarios passed; boot {vm['boot_s']} s, "
          f"total {vm['total_s']} s; console log {results / 'console.log'}")
    if vm["error"]:
        print(f"vmtest: {target}: {vm['error']}")
        tail = (results / "console.log").read_bytes()[-3000:].decode(errors="replace")
        print("---- console (last lines) ----\n" + tail)
        return 1
    return 0


def extract_results_disk(disk: Path, out: Path):
    """The VM wrote a tar archive straight onto the raw disk; unpack it, refusing odd paths."""
    with tarfile.open(disk, "r:") as tar:
        for member in tar.getmembers():
            name = os.path.normpath(member.name)
            if name.startswith(("/", "..")) or not (member.isfile() or member.isdir()):
                continue
            if member.isdir():
                (out / name).mkdir(parents=True, exist_ok=True)
            else:
                (out / name).parent.mkdir(parents=True, exist_ok=True)
                with tar.extractfile(member) as src, open(out / name, "wb") as dst:
                    shutil.copyfileobj(src, dst)


# ---- checking ---------------------------------------------------------------------------------


def console_section(results: Path, name: str) -> str:
    text = (results / "console.log").read_bytes().decode(errors="replace")
    m = re.search(rf"@@DH-BEGIN {re.escape(name)}@@\r?\n(.*?)(@@DH-END {re.escape(name)} |\Z)",
                  text, re.S)
    return m.group(1) if m else ""


def check(results: Path, name: str, build_dir: Path | None) -> int:
    summary_path = results / "summary.json"
    if not summary_path.is_file():
        print(f"vmtest: no {summary_path}: the boot test of this target did not run")
        return 1
    summary = json.loads(summary_path.read_text())
    entry = next((e for e in summary["scenarios"] if e["name"] == name), None)
    if entry is None:
        print(f"vmtest: scenario {name} was not part of the {summary['target']} boot")
        return 1
    r = Result(**entry)
    outdir = results / "out" / name
    log = outdir / "log.txt"
    text = log.read_text(errors="replace") if log.is_file() else console_section(results, name)
    print(f"==== {name} on {summary['target']} ({summary['vm']['kernel']}): {r.status}"
          f"{' - ' + r.reason if r.reason else ''}")
    print(text.rstrip())
    peer_log = results / f"{name}.peer.log"
    if peer_log.is_file() and (r.status != "passed" or peer_log.stat().st_size):
        print(f"==== host peer log (exit status {r.peer_rc})")
        print(peer_log.read_text(errors="replace").rstrip())
    if r.status != "passed":
        dmesg = outdir / "dmesg.txt"
        if dmesg.is_file() and dmesg.stat().st_size:
            print("==== kernel log during the scenario")
            print(dmesg.read_text(errors="replace").rstrip())
        return 1
    s = parse_scenario(SCENARIO_DIR / f"{name}.sh")
    if s.host_check:
        print(f"==== host check {s.host_check.name}")
        env = dict(os.environ, DH_OUT=str(outdir), DH_SOURCE_DIR=str(SOURCE_DIR))
        if build_dir:
            env["DH_BUILD_DIR"] = str(build_dir)
        rc = subprocess.run([sys.executable, str(s.host_check), str(outdir)], env=env).returncode
        if rc != 0:
            print(f"vmtest: host check {s.host_check.name} failed (exit status {rc})")
            return 1
    return 0


# ---- command line -----------------------------------------------------------------------------


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p_list = sub.add_parser("list", help="scenarios of a target: name and timeout")
    p_list.add_argument("--target", choices=TARGETS, required=True)
    for name in ("boot", "run"):
        p = sub.add_parser(name)
        p.add_argument("--target", choices=TARGETS, required=True)
        p.add_argument("--build-dir", type=Path, required=True)
        p.add_argument("--deckhand", type=Path, help="default: BUILD_DIR/deckhand")
        p.add_argument("--tool", type=Path, action="append", default=[],
                       help="extra program for /usr/local/bin (copied with its libraries)")
        p.add_argument("--only", nargs="+")
        p.add_argument("--memory-mib", type=int, default=512)
        p.add_argument("--smp", type=int, default=1)
        p.add_argument("--disk-mib", type=int, default=256)
        if name == "boot":
            p.add_argument("--results", type=Path, required=True)
        else:
            p.add_argument("--results", type=Path)
    p_check = sub.add_parser("check")
    p_check.add_argument("--results", type=Path, required=True)
    p_check.add_argument("--scenario", required=True)
    p_check.add_argument("--build-dir", type=Path)
    a = ap.parse_args()
    try:
        if a.cmd == "list":
            for s in scenarios_for(a.target, None):
                print(f"{s.name}\t{s.timeout_s}")
            return 0
        if a.cmd == "check":
            return check(a.results, a.scenario, a.build_dir)
        results = a.results or a.build_dir / "tests" / "system" / a.target
        tools = []
        for t in a.tool:
            if not t.is_file():
                raise HarnessError(f"--tool {t}: no such file")
            tools.append(t)
        rc = boot(a.target, a.build_dir, results, a.only, a.memory_mib, a.smp, a.disk_mib,
                  a.deckhand, tools)
        if a.cmd == "run":
            for s in scenarios_for(a.target, a.only):
                rc |= check(results, s.name, a.build_dir)
        return rc
    except HarnessError as e:
        print(f"vmtest: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
