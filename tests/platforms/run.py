"""Runs the FMU binaries of every platform on that platform from this x86-64 Linux machine:
linux64 natively, win64 under Wine (wine64, Debian), aarch64-linux under qemu user mode
(qemu-aarch64 -L /usr/aarch64-linux-gnu, Debian qemu-user and libc6-dev-arm64-cross).

The masters are C programs compiled for the platform: tests/cosim/loop_driver.c (the closed
loop) and tests/platforms/describe.c (the embedded model description), with cc, mingw-w64
(x86_64-w64-mingw32-gcc, linked statically) or aarch64-linux-gnu-gcc.

Wine 8.0 lacks bcryptprimitives.dll (Windows 10 and newer have it), from which Rust's std
imports ProcessPrng: the test environment puts a stub (tests/platforms/bcryptprimitives_stub.c,
RtlGenRandom underneath) next to the masters; it is never shipped in an FMU."""
from __future__ import annotations

import hashlib
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import zipfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
if str(ROOT / "tests") not in sys.path:
    sys.path.insert(0, str(ROOT / "tests"))
from cosim.native import driver_args, parse_summary  # noqa: E402
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
LOOP = ROOT / "tests" / "cosim" / "loop_driver.c"
DESCRIBE = HERE / "describe.c"
STUB = HERE / "bcryptprimitives_stub.c"
PLATFORMS = ("linux64", "win64", "aarch64-linux")
EXT = {"linux64": "so", "win64": "dll", "aarch64-linux": "so"}
CFLAGS = ["-O2", "-std=c99", "-Wall", "-Wextra", "-Werror"]
CC = {
    "linux64": (["cc"], ["-ldl", "-lm"], ""),
    "win64": (["x86_64-w64-mingw32-gcc", "-static"], ["-lm", "-lpthread"], ".exe"),
    "aarch64-linux": (["aarch64-linux-gnu-gcc"], ["-ldl", "-lm"], ""),
}
AARCH64_SYSROOT = "/usr/aarch64-linux-gnu"


def wine_loader() -> str | None:
    """The wine64 loader of Debian's wine64 package (there is no `wine` command)."""
    for p in ("/usr/lib/wine/wine64", shutil.which("wine64") or ""):
        if p and os.access(p, os.X_OK):
            return p
    try:
        files = subprocess.run(["dpkg", "-L", "wine64"], capture_output=True, text=True).stdout.split()
    except OSError:
        return None
    return next((f for f in files if f.endswith("/wine64") and os.access(f, os.X_OK)), None)


def missing_tools(platform: str) -> list[str]:
    need = {"linux64": ["cc"], "win64": ["x86_64-w64-mingw32-gcc"],
            "aarch64-linux": ["aarch64-linux-gnu-gcc", "qemu-aarch64"]}[platform]
    out = [t for t in need if shutil.which(t) is None]
    if platform == "win64" and wine_loader() is None:
        out.append("wine64")
    if platform == "aarch64-linux" and not pathlib.Path(AARCH64_SYSROOT, "lib").is_dir():
        out.append(AARCH64_SYSROOT)
    return out


def host_path(platform: str, p: pathlib.Path) -> str:
    """A path as the platform's program sees it (Wine maps drive Z: to /)."""
    p = pathlib.Path(p).resolve()
    return "Z:" + str(p).replace("/", "\\") if platform == "win64" else str(p)


def resource_uri(platform: str, p: pathlib.Path) -> str:
    """The file URI of a folder as an FMI importer on the platform passes it:
    file:///Z:/... on Windows (under Wine), file:///... on Linux."""
    uri = pathlib.Path(p).resolve().as_uri()
    return "file:///Z:" + uri[len("file://"):] if platform == "win64" else uri


def compile_c(platform: str, source: pathlib.Path, out_dir: pathlib.Path) -> pathlib.Path:
    cc, libs, suffix = CC[platform]
    headers = b"".join(h.read_bytes() for h in sorted((ROOT / "tests/include").glob("*.h")))
    tag = hashlib.sha256(source.read_bytes() + headers).hexdigest()[:12]
    exe = out_dir / f"{source.stem}-{platform}-{tag}{suffix}"
    if not exe.exists():
        subprocess.run([*cc, *CFLAGS, "-o", str(exe), str(source), *libs], check=True)
    if platform == "win64":
        stub = out_dir / "bcryptprimitives.dll"
        if not stub.exists():
            subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-Wall", "-Wextra", "-Werror", "-shared", "-o",
                            str(stub), str(STUB), "-ladvapi32"], check=True)
    return exe


def command(platform: str, exe: pathlib.Path) -> tuple[list[str], dict, str]:
    """(argv prefix, environment, working directory) that run `exe` on its platform."""
    env = dict(os.environ)
    if platform == "win64":
        prefix = TARGET / "wineprefix"
        prefix.mkdir(parents=True, exist_ok=True)
        env.update(WINEPREFIX=str(prefix), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
        # the working directory holds the bcryptprimitives.dll stub (searched after the
        # DLL's own folder and the system folders)
        return [wine_loader(), str(exe)], env, str(exe.parent)
    if platform == "aarch64-linux":
        return ["qemu-aarch64", "-L", AARCH64_SYSROOT, str(exe)], env, str(exe.parent)
    return [str(exe)], env, str(exe.parent)


class Extracted:
    """An FMU extracted to a temporary folder, with its library for each platform."""

    def __init__(self, fmu, into=None):
        from fmpy import read_model_description
        self.md = read_model_description(str(fmu))
        self.dir = pathlib.Path(into or tempfile.mkdtemp(prefix="fmu-platforms-"))
        with zipfile.ZipFile(fmu) as z:
            z.extractall(self.dir)
            self.xml = z.read("modelDescription.xml")
        self.id = self.md.coSimulation.modelIdentifier
        self.guid = self.md.guid
        self.resources = self.dir / "resources"
        self.description = self.dir / "modelDescription.xml"
        self.outputs = [v.valueReference for v in self.md.modelVariables
                        if v.causality == "output" and v.type == "Real"]

    def lib(self, platform: str) -> pathlib.Path:
        return self.dir / "binaries" / platform / f"{self.id}.{EXT[platform]}"

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def describe(platform: str, exe: pathlib.Path, lib: pathlib.Path,
             work: pathlib.Path) -> tuple[bytes, bytes, str]:
    """The bytes fmi2csModelDescription() returns on the platform, those of the data export
    fmi2csEmbeddedModelDescription (up to its NUL), and the program's line."""
    out, embedded = work / f"describe-{platform}.xml", work / f"embedded-{platform}.xml"
    argv, env, cwd = command(platform, exe)
    r = subprocess.run([*argv, host_path(platform, lib), host_path(platform, out), host_path(platform, embedded)],
                       capture_output=True, text=True, env=env, cwd=cwd, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"describe on {platform} failed ({r.returncode}): {r.stderr.strip()[-2000:]}")
    return out.read_bytes(), embedded.read_bytes(), r.stdout.strip()


def run_loop(platform: str, exe: pathlib.Path, plant: Extracted, ctl: Extracted, road, design="Passenger",
             force_limit=0.0, uri=None, work=None, fmi3=False):
    """Runs the closed loop (loop_driver.c) on the platform over len(road) steps of 1 ms, through
    the FMI 2.0 functions or (``fmi3``) the FMI 3.0 ones of the same libraries.
    Returns (info, y): the driver's summary and y (steps, 5) = head1.az, F1..F4."""
    work = pathlib.Path(work or tempfile.mkdtemp(prefix="loop-platforms-"))
    road = np.ascontiguousarray(road, dtype=np.float64)
    rin, rout = work / f"road-{platform}.f64", work / f"out-{platform}.f64"
    road.tofile(rin)
    argv, env, cwd = command(platform, exe)
    args = driver_args(host_path(platform, plant.lib(platform)), host_path(platform, plant.description), plant.guid,
                       host_path(platform, ctl.lib(platform)), host_path(platform, ctl.description), ctl.guid,
                       uri or resource_uri(platform, ctl.resources), design, force_limit,
                       host_path(platform, rin), len(road), host_path(platform, rout), plant.outputs,
                       fmi3=fmi3)
    r = subprocess.run([*argv, *args], capture_output=True, text=True, env=env, cwd=cwd, timeout=1800)
    if r.returncode != 0:
        raise RuntimeError(f"loop_driver on {platform} failed ({r.returncode}): {r.stderr.strip()[-2000:]}")
    info = parse_summary(r.stdout, r.stderr)
    y = np.fromfile(rout, dtype=np.float64).reshape(-1, 5)
    rin.unlink()
    rout.unlink()
    return info, y
