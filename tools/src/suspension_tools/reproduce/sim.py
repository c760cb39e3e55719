"""Where the FMUs, design files and the monolithic Rust loop are, the roads, and the runs.

Two engines drive the same discrete 1 ms loop (Jacobi exchange):
* ``fmpy_run``: the two FMUs stepped through fmpy (suspension_tools.cosim), the product as a
  user runs it; used for the paper-length 10 s records (and, with ``order``/``latency``, for
  the same records under the other master orderings).
* ``binary_run``: ``target/release/closed-loop`` (fmu-controller/src/bin/closed-loop.rs),
  the monolithic Rust simulation of the same loop, bit-compatible with fmpy to 1e-9 (see
  tests/python/test_closed_loop.py); used for long records, many seeds and impulse responses.
"""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import tempfile
import zipfile

import numpy as np

from ..checkout import ROOT
from ..ridecomfort.iso8608 import road_profile

DT = 1e-3
ROAD_CLASS = "C"  # paper §4.2
SPEED = 16.6  # m/s (60 km/h), paper §4.2

#: (key in results/design files, FMU enumeration name, label)
DESIGNS = [("cog", "VehicleCoG", "Vehicle CoG"), ("seat", "SeatPosition", "Seat Position"),
           ("passenger", "Passenger", "Passenger"), ("occupants", "Occupants", "Occupants")]
#: The paper's three designs: the claims of its section 4.5 compare these.
PAPER = DESIGNS[:3]
RUNS = [("passive", None, "Passive")] + DESIGNS
LABEL = {k: lab for k, _, lab in RUNS}
FMU_NAME = {k: n for k, n, _ in RUNS}

#: Table 4 of the paper as corrected in vehicle-model/MODEL.md (k_p3 [N/m], c_p3 [N s/m] of passenger 1).
SUBJECTS = {"nominal": (96000.0, 1120.0), "subject1": (132000.0, 1150.0),
            "subject2": (57600.0, 960.0), "subject3": (96000.0, 2550.0)}

#: The 7 signals of the design records' stats, in their order.
SIGNALS = ["cog", "seat1", "body1", "head1", "seat2", "body2", "head2"]


class ReproduceError(RuntimeError):
    """A clear, user-facing error (printed without a traceback by the CLI)."""


class Paths:
    def __init__(self, dist=None, target=None):
        self.dist = pathlib.Path(dist or os.environ.get("FMU_DIST", ROOT / "dist"))
        self.target = pathlib.Path(target or os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
        self.plant = self.dist / "VehiclePassenger.fmu"
        self.controller = self.dist / "HinfController.fmu"
        self.designs = self.dist / "designs"
        self.closed_loop = self.target / "release" / "closed-loop"
        self._res = None

    def check(self, need_binary=True):
        missing = [p for p in (self.plant, self.controller) if not p.exists()]
        missing += [self.designs / f"{k}.json" for k, _, _ in DESIGNS
                    if not (self.designs / f"{k}.json").exists()]
        if missing:
            raise ReproduceError("missing: " + ", ".join(map(str, missing)) +
                                 "\n  build the FMUs and design files first: bash scripts/build.sh")
        if need_binary and not self.closed_loop.exists():
            raise ReproduceError(f"missing: {self.closed_loop}\n  build it first: "
                                 "cargo build --release -p fmu-controller --bin closed-loop "
                                 "(or bash scripts/build.sh)")

    def resources(self):
        """The resources/ folder of the extracted controller FMU (for closed-loop)."""
        if self._res is None:
            d = pathlib.Path(tempfile.mkdtemp(prefix="reproduce-res-"))
            with zipfile.ZipFile(self.controller) as z:
                for n in z.namelist():
                    if n.startswith("resources/"):
                        z.extract(n, d)
            self._res = d / "resources"
        return self._res

    def tradeoff_file(self):
        """The Occupants design's head-1/head-2 trade-off (suspension-designs --tradeoff),
        None if the build did not write it."""
        p = self.designs / "occupants_tradeoff.json"
        if not p.exists():
            return None
        try:
            return json.loads(p.read_text())
        except (OSError, ValueError) as e:
            raise ReproduceError(f"cannot read {p}: {e}")

    def design_file(self, key):
        try:
            return json.loads((self.designs / f"{key}.json").read_text())
        except (OSError, ValueError) as e:
            raise ReproduceError(f"cannot read design file {self.designs / (key + '.json')}: {e}")


# ---------------------------------------------------------------------------------------------
# roads

def paper_road(duration, seed):
    """The paper's road: ISO 8608 class C at 16.6 m/s, four independent tracks, 1 ms samples
    (ridecomfort.iso8608 defaults: spatial band 0.011 cycle/m .. Nyquist)."""
    _, z = road_profile(ROAD_CLASS, SPEED, duration, DT, seed, tracks=4)
    return z


def matched_road(duration, seed, cutoff_cycles_per_m, gd_n0=256e-6, speed=SPEED):
    """The road model of the analytic statistics of the design records: ISO 8608 white road
    velocity (G_d(n0) (n0/n)^2) through the design's first-order low-frequency cut-off,
    G(n) = G_d(n0) n0^2 / (n^2 + n_c^2) (suspension-designs, Road::Iso). Random phases,
    exact amplitudes on the record's frequency grid (same generator as ``paper_road``, every
    bin above 0 kept, then the cut-off applied exactly in the frequency domain)."""
    cls = {16e-6 * 4 ** k: c for k, c in enumerate("ABCDEFGH")}.get(gd_n0)
    if cls is None:
        raise ReproduceError(f"road G_d(n0) = {gd_n0} is not an ISO 8608 class mean")
    _, z = road_profile(cls, speed, duration, DT, seed, tracks=4, n_min=1e-12)
    n = z.shape[0]
    nk = np.fft.rfftfreq(n, d=speed * DT)
    fac = nk / np.sqrt(nk ** 2 + cutoff_cycles_per_m ** 2)
    return np.fft.irfft(np.fft.rfft(z, axis=0) * fac[:, None], n=n, axis=0)


# ---------------------------------------------------------------------------------------------
# runs

class Record:
    """A simulated record: ``y[name]`` column access, ``F`` (N, 4) forces, ``fs``."""

    def __init__(self, names, y, dt=DT):
        self.names, self.y, self.dt = list(names), np.asarray(y), dt
        self.idx = {n: i for i, n in enumerate(self.names)}
        self.fs = 1.0 / dt

    def __getitem__(self, name):
        return self.y[:, self.idx[name]]

    @property
    def F(self):
        return self.y[:, [self.idx[f"F{i}"] for i in range(1, 5)]]

    @property
    def t(self):
        return np.arange(self.y.shape[0]) * self.dt  # recorded at each communication point


def fmpy_run(paths, road, key, kp3=None, cp3=None, order="jacobi", latency=0):
    """The loop through fmpy (suspension_tools.cosim run_loop): ``order`` and ``latency`` as
    there (jacobi with no latency: the designs' loop, one sample of loop delay)."""
    from ..cosim import run_loop
    params = {}
    if kp3 is not None:
        params["passenger1.kp3"] = kp3
    if cp3 is not None:
        params["passenger1.cp3"] = cp3
    names, y = run_loop(str(paths.plant), str(paths.controller), road, FMU_NAME[key], dt=DT,
                        order=order, plant_params=params or None, latency=latency)
    return Record(names, y)


def _binary_cmd(paths, road, key, kp3, cp3, workdir, tag):
    inp = pathlib.Path(workdir) / f"{tag}.in.json"
    out = pathlib.Path(workdir) / f"{tag}.out.json"
    spec = {"resources": str(paths.resources()), "design": FMU_NAME[key], "dt": DT,
            "road": np.asarray(road).tolist()}
    if kp3 is not None:
        spec["passenger1_kp3"] = float(kp3)
    if cp3 is not None:
        spec["passenger1_cp3"] = float(cp3)
    inp.write_text(json.dumps(spec))
    return [str(paths.closed_loop), str(inp), str(out)], inp, out


def simulate(paths, jobs, engine="binary", parallel=2):
    """Runs (road, key, kp3, cp3) jobs with the closed-loop binary or with fmpy (same loop)."""
    if engine == "binary":
        return binary_runs(paths, jobs, parallel)
    if engine == "fmpy":
        return [fmpy_run(paths, road, key, kp3, cp3) for road, key, kp3, cp3 in jobs]
    raise ReproduceError(f"unknown engine {engine!r} (binary or fmpy)")


def binary_runs(paths, jobs, parallel=2):
    """Runs the monolithic loop for each job (road, key, kp3, cp3); ``parallel`` processes at a
    time. Returns the list of Records in job order."""
    work = tempfile.mkdtemp(prefix="reproduce-cl-")
    out = [None] * len(jobs)
    pending = list(enumerate(jobs))
    running = []
    while pending or running:
        while pending and len(running) < parallel:
            i, (road, key, kp3, cp3) = pending.pop(0)
            cmd, inp, outp = _binary_cmd(paths, road, key, kp3, cp3, work, f"job{i}")
            running.append((i, subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True), inp, outp))
        i, p, inp, outp = running.pop(0)
        _, err = p.communicate()
        if p.returncode != 0:
            raise ReproduceError(f"closed-loop failed ({p.returncode}): {err.strip()}")
        d = json.loads(outp.read_text())
        inp.unlink()
        outp.unlink()
        out[i] = Record(d["names"], np.array(d["y"]))
    return out
