"""Memory checking of the FMUs' shared libraries under valgrind memcheck.

tests/native/fmu_harness.c (compiled here with gcc; libc and libdl only) loads the FMU's
library and resolves the fmi2* functions by name, as an importer does, then runs 1000 (the
controller: 200, see CYCLES) instantiate/setup/enter/exit/10 steps/terminate/free cycles, a
representative subset of the misuse cases, 200 get/serialize/deserialize/set/free FMU-state
cycles, then 101 Model Exchange
instances (event iteration, Euler steps through fmi2GetDerivatives/fmi2SetContinuousStates)
and 101 FMI 3.0 cycles (co-simulation with FMU state, and a Model Exchange instance) through
the fmi3* functions of the same library.

Asserted: the harness' own checks pass, zero memcheck errors, zero bytes "definitely lost".
"possibly lost" and "still reachable" are not errors: Rust's std and the layer keep
once-per-process data (the variable table, the generated XML, the GUID) in statics that are
never dropped; they are "still reachable" while the library is loaded. After dlclose those
statics become "definitely lost" (the library's data segment is gone): a second check
asserts that this amount is the same for 5 and 50 cycles, i.e. a constant per load and not a
leak per instance.

valgrind is required: install it with `apt-get install -y valgrind`.
Set FMU_HARNESS_SO=/path/to/lib.so to check another build of the library (e.g. a release
build with debug info: CARGO_PROFILE_RELEASE_DEBUG=true cargo build --release -p fmu-plant).
"""
import os
import pathlib
import re
import shutil
import subprocess
import sys
import zipfile

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import fmi2  # noqa: E402
import harness as H  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
SRC = ROOT / "tests" / "native" / "fmu_harness.c"
# Instantiation cycles per FMU. A leak per instance shows as "definitely lost" bytes at any
# count, and the dlclose test below checks that what stays is a constant per load; the counts
# only set how often every path runs. The controller's cycle parses its 0.9 MB
# resources/controllers.json (about 4 ms natively, 0.16 s under memcheck: 1000 cycles took
# 166 s of the suite, `pytest tests/python/test_memory.py --durations=0` on the 2-vCPU VM), so
# it runs 200.
CYCLES = {"VehiclePassenger": 1000, "HinfController": 200}
STATE_CYCLES = 200

VALGRIND = ["valgrind", "--tool=memcheck", "--leak-check=full",
            "--errors-for-leak-kinds=definite", "--error-exitcode=99", "--keep-debuginfo=yes"]


@pytest.fixture(scope="module")
def valgrind():
    exe = shutil.which("valgrind")
    if exe is None:
        pytest.fail("valgrind is not installed; install it with: apt-get install -y valgrind")
    return exe


@pytest.fixture(scope="module")
def harness_exe(tmp_path_factory):
    gcc = shutil.which("gcc") or shutil.which("cc")
    if gcc is None:
        pytest.fail("gcc is not installed; install it with: apt-get install -y gcc")
    exe = tmp_path_factory.mktemp("harness") / "fmu_harness"
    r = subprocess.run([gcc, "-O1", "-g", "-std=c99", "-Wall", "-Wextra", "-Werror", "-o", str(exe),
                        str(SRC), "-ldl", "-lm"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return exe


@pytest.fixture(scope="module", params=H.PROFILES, ids=[p.name for p in H.PROFILES])
def target(request, plant_fmu, tmp_path_factory):
    prof = request.param
    path = pathlib.Path(plant_fmu) if prof is H.PLANT else prof.path
    if not path.exists():
        pytest.skip(f"{path} is not built yet")
    d = tmp_path_factory.mktemp(prof.name)
    with zipfile.ZipFile(path) as z:
        z.extractall(d)
    md = fmi2.read_model_description(d / "modelDescription.xml")
    H.refine(prof, md)
    so = os.environ.get("FMU_HARNESS_SO") if prof is H.PLANT else None
    so = so or str(d / "binaries" / "linux64" / f"{md.model_identifier}.so")
    inp = list(prof.inputs)[0] if prof.inputs else md.names("input", "Real")[0]
    args = [so, md.guid, str(md.vr(inp)), str(md.vr(md.names("output", "Real")[0])),
            repr(prof.step)]
    res = (d / "resources").as_uri() if (d / "resources").exists() else None
    # the number of continuous states (FMU_HARNESS_NX): the Derivatives of the ModelStructure
    import xml.etree.ElementTree as ET
    root = ET.parse(d / "modelDescription.xml").getroot()
    nx = len(root.findall("./ModelStructure/Derivatives/Unknown"))
    return args, res, nx, prof.name


def summary(text):
    def num(pattern):
        m = re.search(pattern, text)
        return int(m.group(1).replace(",", "")) if m else None
    errors = num(r"ERROR SUMMARY: ([\d,]+) errors")
    definitely = num(r"definitely lost: ([\d,]+) bytes")
    if definitely is None and "All heap blocks were freed" in text:
        definitely = 0
    lines = [ln.split("== ", 1)[-1] for ln in text.splitlines()
             if re.search(r"(definitely|indirectly|possibly) lost:|still reachable:|ERROR SUMMARY"
                          r"|in use at exit|total heap usage", ln)]
    return errors, definitely, "\n".join(lines)


def run(valgrind, exe, args, res, cycles, states, dlclose=False, leak_errors=True, nx=0):
    env = dict(os.environ)
    env["FMU_HARNESS_NX"] = str(nx)
    env.pop("FMU_HARNESS_DLCLOSE", None)
    if dlclose:
        env["FMU_HARNESS_DLCLOSE"] = "1"
    vg = list(VALGRIND)
    if not leak_errors:
        vg[3] = "--errors-for-leak-kinds=none"
    cmd = vg + [str(exe)] + args + [str(cycles), str(states)] + ([res] if res else [])
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    return r, summary(r.stderr)


def test_valgrind_no_errors_no_definite_leaks(valgrind, harness_exe, target):
    args, res, nx, name = target
    r, (errors, definitely, lines) = run(valgrind, harness_exe, args, res, CYCLES[name], STATE_CYCLES,
                                         nx=nx)
    print(lines)
    assert "harness: 0 checks failed" in r.stderr, r.stderr[-4000:]
    assert errors == 0, r.stderr[-8000:]
    assert definitely == 0, r.stderr[-8000:]
    assert r.returncode == 0, r.stderr[-4000:]


def test_valgrind_unload_loses_a_constant_not_per_instance(valgrind, harness_exe, target):
    args, res, nx, _ = target
    out = []
    for cycles in (5, 50):
        r, (errors, definitely, lines) = run(valgrind, harness_exe, args, res, cycles, 5,
                                             dlclose=True, leak_errors=False, nx=nx)
        print(f"dlclose, {cycles} cycles:\n{lines}")
        assert "harness: 0 checks failed" in r.stderr, r.stderr[-4000:]
        assert errors == 0 and r.returncode == 0, r.stderr[-8000:]
        out.append(definitely)
    assert out[0] == out[1], f"definitely lost after dlclose grows with the cycles: {out}"
    assert out[0] < 1_000_000, out
