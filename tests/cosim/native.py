"""Python side of tests/cosim/loop_driver.c: compiles it (cc -O2), extracts the FMUs and runs
the closed loop through the real FMU binaries at native speed (long and extreme runs; the
Jacobi master and both sequential orders, ORDERS)."""
from __future__ import annotations

import hashlib
import pathlib
import re
import shutil
import subprocess
import tempfile
import zipfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = HERE / "loop_driver.c"
DESIGN_VALUE = {"Passenger": 1, "SeatPosition": 2, "VehicleCoG": 3, "Occupants": 4}
NAMES = ["head1.az", "F1", "F2", "F3", "F4"]
#: loop_driver.c's --order values: the call orders of suspension_tools.cosim run_loop's masters of
#: the same names (jacobi: loop delay 1, the designs' loop; plant-first and controller-first:
#: sequential Gauss-Seidel masters, loop delay 0)
ORDERS = ("jacobi", "plant-first", "controller-first")


#: the headers loop_driver.c includes (tests/include: fmuload.h, fmi2.h, fmi3.h)
HEADERS = HERE.parent / "include"


def compile_driver(out_dir=None):
    # the executable is cached by the hash of its source and of the headers it includes
    src = SOURCE.read_bytes() + b"".join(h.read_bytes() for h in sorted(HEADERS.glob("*.h")))
    tag = hashlib.sha256(src).hexdigest()[:12]
    d = pathlib.Path(out_dir or tempfile.gettempdir())
    exe = d / f"loop_driver-{tag}"
    if not exe.exists():
        tmp = exe.with_name(exe.name + ".tmp")
        subprocess.run(["cc", "-O2", "-std=c99", "-Wall", "-Wextra", "-Werror",
                        "-o", str(tmp), str(SOURCE), "-ldl", "-lm"], check=True)
        tmp.replace(exe)
    return exe


class Extracted:
    """An FMU extracted to a temporary folder: library path, model description path, GUID, output
    value references."""

    def __init__(self, fmu):
        from fmpy import read_model_description
        self.md = read_model_description(str(fmu))
        self.dir = pathlib.Path(tempfile.mkdtemp(prefix="fmu-native-"))
        with zipfile.ZipFile(fmu) as z:
            z.extractall(self.dir)
        mi = self.md.coSimulation.modelIdentifier
        self.lib = self.dir / "binaries" / "linux64" / f"{mi}.so"
        self.description = self.dir / "modelDescription.xml"
        self.guid = self.md.guid
        self.resource_uri = (self.dir / "resources").as_uri()
        self.outputs = [v.valueReference for v in self.md.modelVariables
                        if v.causality == "output" and v.type == "Real"]

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def driver_args(plant_lib, plant_md, plant_guid, ctl_lib, ctl_md, ctl_guid, resource_uri, design, force_limit,
                road_in, n, out, outputs, order="jacobi", fmi3=False):
    """loop_driver.c's command-line arguments after the program (paths as the program sees them;
    ``plant_md``, ``ctl_md`` the FMUs' modelDescription.xml, in which the program looks up the
    value references of the variables it exchanges); ``order`` one of ORDERS (jacobi, the
    default, passes no option); ``fmi3``: through the libraries' FMI 3.0 functions."""
    if order not in ORDERS:
        raise ValueError(f"order {order!r}: one of {ORDERS}")
    opt = (["--fmi3"] if fmi3 else []) + ([] if order == "jacobi" else ["--order", order])
    return opt + [str(plant_lib), str(plant_md), plant_guid, str(ctl_lib), str(ctl_md), ctl_guid, resource_uri,
                  str(DESIGN_VALUE[design]), repr(float(force_limit)), str(road_in), str(n), str(out),
                  ",".join(map(str, outputs))]


def parse_summary(stdout, stderr=""):
    """loop_driver.c's summary line: {steps, status, failed_call, nonfinite_ok, seconds, warnings}
    and, where printed, after_get_status, after_nonfinite_ok and order."""
    m = re.search(r"steps=(\d+) status=(\d+) failed_call=(\S*) nonfinite_ok=(\d+) seconds=([\d.]+)", stdout)
    if m is None:
        raise RuntimeError(f"loop_driver printed no summary: {stdout[-500:]!r} {stderr[-500:]!r}")
    info = {"steps": int(m.group(1)), "status": int(m.group(2)), "failed_call": m.group(3),
            "nonfinite_ok": int(m.group(4)), "seconds": float(m.group(5)), "stderr": stderr[-2000:]}
    m = re.search(r"after_get_status=(-?\d+),(-?\d+) after_nonfinite_ok=(\d+)", stdout)
    if m:
        info["after_get_status"] = (int(m.group(1)), int(m.group(2)))
        info["after_nonfinite_ok"] = int(m.group(3))
    m = re.search(r"order=(\S+)", stdout)
    if m:
        info["order"] = m.group(1)
    m = re.search(r"warnings=(\d+)", stdout)
    info["warnings"] = int(m.group(1)) if m else 0
    return info


def run(plant, controller, road, design="Passenger", force_limit=0.0, exe=None, workdir=None, order="jacobi"):
    """Runs len(road) steps with the master ``order`` (ORDERS). ``plant``/``controller``:
    Extracted. Returns (info, y) with info the driver's summary {steps, status, failed_call,
    nonfinite_ok, seconds, order} and y (steps, 5) the columns NAMES (run_loop's rows of the same
    order: head1.az at t_k, F applied over step k)."""
    exe = exe or compile_driver()
    own = workdir is None
    work = pathlib.Path(workdir or tempfile.mkdtemp(prefix="loop-driver-"))
    road = np.ascontiguousarray(road, dtype=np.float64)
    assert road.ndim == 2 and road.shape[1] == 4
    rin, rout = work / "road.f64", work / "out.f64"
    road.tofile(rin)
    cmd = [str(exe)] + driver_args(plant.lib, plant.description, plant.guid, controller.lib, controller.description,
                                   controller.guid, controller.resource_uri, design, force_limit, rin, len(road),
                                   rout, plant.outputs, order)
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"loop_driver failed ({r.returncode}): {r.stderr.strip()}")
    info = parse_summary(r.stdout, r.stderr)
    y = np.fromfile(rout, dtype=np.float64).reshape(-1, 5)
    rin.unlink()
    rout.unlink()
    if own:
        shutil.rmtree(work, ignore_errors=True)
    return info, y
