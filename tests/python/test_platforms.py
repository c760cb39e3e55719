"""Every binary of the FMUs in dist/ on its own platform (docs/platforms.md): linux64
natively, win64 under Wine, aarch64-linux under qemu-aarch64 (tests/platforms/run.py).

* `packaging check` passes for both archives and lists their platforms (its static checks:
  ELF/PE format and architecture of each folder, every fmi2* export, only system libraries
  imported, no GLIBC_ symbol version above 2.17); fmpy validates them and its
  supported_platforms() lists linux64 and win64 (fmpy 0.3.32 has no name for aarch64-linux).
* the description each binary returns at run time (fmi2csModelDescription) equals the
  archive's modelDescription.xml byte for byte, on each platform.
* the closed loop (tests/cosim/loop_driver.c compiled for the platform), 10 s of an ISO 8608
  class C road, every design: win64 and aarch64-linux agree with linux64 within
  LOOP_RTOL[platform] (measured differences: see the constant).
* the FMI 3.0 archives (dist/fmi3/) carry the same bytes for each platform in its FMI 3.0
  folder (x86_64-linux, x86_64-windows, aarch64-linux), and on each platform the closed loop
  through the binaries' FMI 3.0 functions (loop_driver.c --fmi3) equals the FMI 2.0 loop bit
  for bit (2 s, the Passenger and Occupants designs).
* the controller finds its resources from every URI form an importer may pass: on Windows
  file:///Z:/..., file:/Z:/... and a percent-encoded path with a space; on Linux the same
  forms without the drive.

Platforms whose binary an archive does not carry are skipped, unless FMU_PLATFORMS_REQUIRED=1
(set by scripts/test-platforms.sh and CI), which turns a missing binary into a failure."""
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
from platforms import run as plat  # noqa: E402
from suspension_tools.cosim import DESIGNS  # noqa: E402
from suspension_tools.ridecomfort.iso8608 import road_profile  # noqa: E402



REQUIRED = os.environ.get("FMU_PLATFORMS_REQUIRED") == "1"
STEPS = 10_001  # 10 s of 1 ms steps
# Agreement with linux64 over the 10 s closed loop, as max |y - y_linux64| / max |y_linux64| of
# each signal (head1.az, F1..F4). Measured with `FMU_PLATFORMS_REQUIRED=1 pytest -s
# tests/python/test_platforms.py` on the build machine (2-vCPU AMD EPYC VM, 24 GiB): win64
# under Wine 8.0 bit-identical for all three designs (0); aarch64-linux under qemu 7.2 differs
# from step 2 on: another rounding of the same arithmetic (cause not traced: libm or the
# initialization's matrix functions), which the loop amplifies most in head1.az. How much
# depends on the build, not on the host: two builds of the same numerics gave at most 2.6e-13
# and 1.33e-12 (head1.az; the forces below 2e-13 in both), the second the same on an Intel
# Xeon and an AMD EPYC host. The bound 1e-10 is above that spread and well below the relative
# rounding of single precision (6e-8).
LOOP_RTOL = {"win64": 0.0, "aarch64-linux": 1e-10}


def _carries(fmu, platform):
    import zipfile
    with zipfile.ZipFile(fmu) as z:
        return any(n.startswith(f"binaries/{platform}/") for n in z.namelist())


def _require(fmus, platform):
    missing = plat.missing_tools(platform)
    absent = [f.name for f in fmus if not _carries(f, platform)]
    why = (f"tools missing: {', '.join(missing)}" if missing else "") + \
          (f" archives without binaries/{platform}: {', '.join(absent)}" if absent else "")
    if why:
        if REQUIRED:
            pytest.fail(why + " (FMU_PLATFORMS_REQUIRED=1)")
        pytest.skip(why + " (bash scripts/build.sh --all-platforms builds every platform)")


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("platforms")


@pytest.fixture(scope="module")
def extracted(plant_fmu, controller_fmu, work):
    e = plat.Extracted(plant_fmu, work / "plant"), plat.Extracted(controller_fmu, work / "controller")
    yield e
    for x in e:
        x.cleanup()


@pytest.fixture(scope="module")
def road():
    _, r = road_profile("C", speed=16.6, duration=10.0, dt=1e-3, seed=5)
    assert len(r) == STEPS
    return r


_drivers = {}


def driver(platform, work, source=plat.LOOP):
    key = (platform, source)
    if key not in _drivers:
        _drivers[key] = plat.compile_c(platform, source, work)
    return _drivers[key]


_reference = {}


def reference(design, extracted, road, work):
    """The linux64 run of a design (native), the yardstick of the other platforms."""
    if design not in _reference:
        info, y = plat.run_loop("linux64", driver("linux64", work), *extracted, road, design, work=work)
        assert (info["steps"], info["status"], info["nonfinite_ok"]) == (STEPS, 0, 0), info
        _reference[design] = y
    return _reference[design]


def test_packaging_check_reads_every_platform(plant_fmu, controller_fmu):
    exe = plat.TARGET / "release" / "packaging"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "packaging"], check=True)
    for fmu in (plant_fmu, controller_fmu):
        r = subprocess.run([str(exe), "check", str(fmu)], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        line = next(x for x in r.stdout.splitlines() if x.startswith("platforms:"))
        found = line.split()[1:]
        carried = [p for p in plat.PLATFORMS if _carries(fmu, p)]
        assert found == carried, line
        if REQUIRED:
            assert found == list(plat.PLATFORMS), line
            # every binary's embedded description compared statically (scripts/build.sh)
            assert "carries no embedded model description" not in r.stdout, r.stdout


def test_packaging_check_compares_each_embedded_description(plant_fmu, controller_fmu, tmp_path):
    """An archive whose modelDescription.xml is not the one its binaries were built with fails
    `packaging check` for every binary, read from the file (foreign platforms included)."""
    import zipfile
    exe = plat.TARGET / "release" / "packaging"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "packaging"], check=True)
    for fmu in (plant_fmu, controller_fmu):
        edited = tmp_path / pathlib.Path(fmu).name
        with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(edited, "w", zipfile.ZIP_DEFLATED) as dst:
            for info in src.infolist():
                data = src.read(info)
                if info.filename == "modelDescription.xml":
                    data = data.replace(b'description="', b'description="(edited) ', 1)
                dst.writestr(info, data)
        r = subprocess.run([str(exe), "check", "--no-load", str(edited)], capture_output=True, text=True)
        assert r.returncode == 1, r.stdout + r.stderr
        with zipfile.ZipFile(fmu) as z:
            binaries = [n for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")]
        assert binaries
        for b in binaries:
            assert f"error: {b}: its embedded model description differs from the archive's" in r.stdout, \
                r.stdout


def test_fmpy_validates_and_lists_the_platforms(plant_fmu, controller_fmu):
    from fmpy import supported_platforms
    from fmpy.validation import validate_fmu
    for fmu in (plant_fmu, controller_fmu):
        assert validate_fmu(str(fmu)) == []
        sp = supported_platforms(str(fmu))
        assert "linux64" in sp, sp
        assert ("win64" in sp) == _carries(fmu, "win64"), sp


@pytest.mark.parametrize("platform", plat.PLATFORMS)
def test_embedded_description_equals_the_archive(platform, plant_fmu, controller_fmu, extracted, work):
    _require((plant_fmu, controller_fmu), platform)
    exe = driver(platform, work, plat.DESCRIBE)
    for e in extracted:
        xml, embedded, line = plat.describe(platform, exe, e.lib(platform), work)
        assert "version=2.0 types=default" in line, line
        assert xml == e.xml, f"{e.id} on {platform}: the binary's description differs from the archive's"
        # the bytes `packaging check` compares without loading the binary are those it generates
        assert embedded == xml, f"{e.id} on {platform}: the embedded description is not the generated one"


@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("platform", ["win64", "aarch64-linux"])
def test_closed_loop_agrees_with_linux64(platform, design, plant_fmu, controller_fmu, extracted, road, work):
    _require((plant_fmu, controller_fmu), platform)
    ref = reference(design, extracted, road, work)
    info, y = plat.run_loop(platform, driver(platform, work), *extracted, road, design, work=work)
    assert (info["steps"], info["status"], info["nonfinite_ok"]) == (STEPS, 0, 0), info
    scale = np.abs(ref).max(axis=0)
    rel = np.abs(y - ref).max(axis=0) / scale
    first = int(np.argmax(np.any(y != ref, axis=1))) if np.any(y != ref) else None
    print(f"\n{platform} {design}: {info['seconds']:.2f} s for {STEPS} steps; max |diff|/max|ref| per column "
          f"(head1.az, F1..F4) {np.array2string(rel, precision=3)}; first differing step {first}")
    assert np.all(rel <= LOOP_RTOL[platform]), rel


def _uri_forms(platform, resources: pathlib.Path, spaced: pathlib.Path):
    """(name, URI) of each form of a resource-folder URI on the platform."""
    plain = plat.resource_uri(platform, resources)          # file:///Z:/... or file:///...
    short = "file:" + plain[len("file://"):]                # file:/Z:/... or file:/...
    enc = plat.resource_uri(platform, spaced)               # ...res%20dir/resources
    assert "%20" in enc
    return [("file:///", plain), ("file:/", short), ("percent-encoded", enc)]


@pytest.mark.parametrize("platform", ["win64", "linux64"])
def test_resource_uri_forms(platform, plant_fmu, controller_fmu, extracted, road, work):
    _require((plant_fmu, controller_fmu), platform)
    plant, ctl = extracted
    spaced = work / "res dir" / "resources"
    if not spaced.exists():
        shutil.copytree(ctl.resources, spaced)
    n = 200
    exe = driver(platform, work)
    ref = reference("Passenger", extracted, road, work)[:n]
    for name, uri in _uri_forms(platform, ctl.resources, spaced):
        info, y = plat.run_loop(platform, exe, plant, ctl, road[:n], "Passenger", uri=uri, work=work)
        assert (info["steps"], info["status"]) == (n, 0), (name, uri, info)
        # the same binaries as the loop test: bit-identical to linux64 (win64 measured 0)
        assert np.array_equal(y, ref), (name, uri)
    # and a folder that does not exist is refused (the forms above were really read)
    bad = plat.resource_uri(platform, work / "absent" / "resources")
    with pytest.raises(RuntimeError, match="fmi2Instantiate returned NULL|status"):
        info, _ = plat.run_loop(platform, exe, plant, ctl, road[:n], "Passenger", uri=bad, work=work)
        assert info["status"] == 0, info


FMI3_FOLDER = {"linux64": "x86_64-linux", "win64": "x86_64-windows", "aarch64-linux": "aarch64-linux"}


@pytest.mark.parametrize("design", ["Passenger", "Occupants"])
@pytest.mark.parametrize("platform", plat.PLATFORMS)
def test_fmi3_functions_give_the_fmi2_loop(platform, design, plant_fmu, controller_fmu, extracted, road, work):
    import zipfile
    _require((plant_fmu, controller_fmu), platform)
    for fmu, e in zip((plant_fmu, controller_fmu), extracted):
        fmi3 = pathlib.Path(fmu).parent / "fmi3" / pathlib.Path(fmu).name
        with zipfile.ZipFile(fmi3) as z:
            shipped = z.read(f"binaries/{FMI3_FOLDER[platform]}/{e.id}.{plat.EXT[platform]}")
        assert shipped == e.lib(platform).read_bytes(), f"{fmi3}: not the FMI 2.0 archive's {platform} binary"
    short = road[:2001]
    runs = {}
    for fmi3 in (False, True):
        info, y = plat.run_loop(platform, driver(platform, work), *extracted, short, design, work=work, fmi3=fmi3)
        assert (info["steps"], info["status"], info["nonfinite_ok"]) == (len(short), 0, 0), info
        runs[fmi3] = y
    assert np.abs(runs[False][:, 1:]).max() > 10.0, "the controller commands a force"
    assert np.array_equal(runs[True], runs[False]), np.abs(runs[True] - runs[False]).max()
