"""One case of a study through the FMUs: the reproduction's Jacobi loop (suspension_tools.cosim
``run_loop``) on an ISO 8608 road, and its metrics; and the analytic stationary statistics of
the same loop (``loop-statistics``) where they apply.

A worker keeps one :class:`Evaluator` per pair of FMU files (``evaluator``): each FMU is
extracted and loaded once, and its instances are restarted with fmi2Reset for the next case
(``reuse``; measured in README.md here).
"""
from __future__ import annotations

import json
import math
import os
import pathlib
import subprocess
import tempfile
import time
import zipfile

import numpy as np

from ..checkout import ROOT
from ..cosim import run_loop
from ..ridecomfort import iso2631
from ..ridecomfort.iso8608 import road_profile
from .spec import PASSIVE, ROAD_CLASSES

DT = 1e-3
#: Plant outputs a case records (the metrics' signals).
RECORD = ["head1.az", "head2.az", "seat1.az", "cog.az", "zs1", "zs2", "zs3", "zs4"]
#: Metric columns of a case, in the order of the results table.
METRICS = ["head1_wk_rms", "head2_wk_rms", "seat1_wk_rms", "cog_wk_rms", "rms_force_n",
           "peak_force_n", "stroke_rms_max_m", "analytic_head1_wk_rms", "analytic_head2_wk_rms",
           "analytic_rms_force_n", "seconds", "warnings"]
#: The analytic loop statistics (cargo build --release -p fmu-controller).
LOOP_STATISTICS = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "loop-statistics"


def analytic_cases(binary, resources, cases):
    """[(head-1 Wk RMS, head-2 Wk RMS, RMS force)] of the analytic stationary statistics of each
    case's loop (``loop-statistics``, fmu-controller/src/bin/loop-statistics.rs: the plant at
    the case's parameters, the ISO 8608 road with the designs' low-frequency cut-off at the
    case's class and speed, the shipped controller, the discrete Lyapunov equation). NaN where
    they do not apply: controller parameters set (saturation, another sample period or loop
    delay), an unstable loop, a configuration the plant refuses."""
    nan3 = (math.nan, math.nan, math.nan)
    ask = [i for i, c in enumerate(cases) if not c["controller"]]
    out = [nan3] * len(cases)
    if not ask:
        return out
    with tempfile.TemporaryDirectory(prefix="study-analytic-") as d:
        inp, res = pathlib.Path(d) / "in.json", pathlib.Path(d) / "out.json"
        inp.write_text(json.dumps({"resources": str(resources), "cases": [
            {"design": None if cases[i]["design"] == PASSIVE else cases[i]["design"],
             "params": cases[i]["params"], "speed": cases[i]["speed_kmh"] / 3.6,
             "gd_n0": ROAD_CLASSES[cases[i]["road_class"]]} for i in ask]}))
        r = subprocess.run([str(binary), str(inp), str(res)], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"loop-statistics failed: {r.stderr.strip()}")
        for i, st in zip(ask, json.loads(res.read_text())["cases"]):
            w = st.get("weighted_rms")
            if w:
                out[i] = (w["head1.az"], w["head2.az"], st["rms_force_n"])
    return out


def metrics(names, y, discard):
    """The metrics of a loop record (``run_loop``'s names and samples) after ``discard`` s."""
    col = {n: i for i, n in enumerate(names)}
    n0 = int(round(discard / DT))
    fs = 1.0 / DT
    F = y[n0:, [col[f"F{i}"] for i in range(1, 5)]]
    wk = {s: float(iso2631.weighted_rms(y[:, col[f"{s}.az"]], fs, "Wk", discard=discard))
          for s in ("head1", "head2", "seat1", "cog")}
    stroke = [float(iso2631.rms(y[n0:, col[f"zs{i}"]])) for i in range(1, 5)]
    return {"head1_wk_rms": wk["head1"], "head2_wk_rms": wk["head2"], "seat1_wk_rms": wk["seat1"],
            "cog_wk_rms": wk["cog"], "rms_force_n": float(np.sqrt(np.mean(F ** 2))),
            "peak_force_n": float(np.abs(F).max()), "stroke_rms_max_m": max(stroke)}


class Evaluator:
    """Runs cases through one plant and one controller FMU file (loaded once)."""

    def __init__(self, plant_fmu, controller_fmu, reuse=True):
        self.plant_fmu, self.controller_fmu = str(plant_fmu), str(controller_fmu)
        self.reuse = reuse
        self.instances = {}
        self._resources = None
        # the FMUs' log of the current case (kept by reused instances: cleared, not replaced)
        self.log = []

    def run(self, case):
        """The metrics of one case (a row without its key); an FMU error or a non-finite result
        is recorded in ``error`` with NaN metrics, not raised. The FMUs' warnings (a tyre that
        lifts off, a controller synthesized at initialization) are counted in ``warnings``,
        the first one kept in ``first_warning``."""
        t0 = time.perf_counter()
        row = {m: math.nan for m in METRICS}
        row["error"] = ""
        del self.log[:]
        try:
            road = road_profile(case["road_class"], case["speed_kmh"] / 3.6, case["duration"], DT,
                                case["seed"], tracks=4)[1]
            design = None if case["design"] == PASSIVE else case["design"]
            names, y = run_loop(self.plant_fmu, self.controller_fmu, road, design, dt=DT,
                                record=RECORD, plant_params=case["params"] or None,
                                controller_params=case["controller"] or None,
                                instances=self.instances if self.reuse else None,
                                plant_log=self.log, controller_log=self.log)
            if not np.all(np.isfinite(y)):
                raise FloatingPointError("the loop produced non-finite values")
            row.update(metrics(names, y, case["discard"]))
        except Exception as e:  # noqa: BLE001 - every failure of a case is its result
            row.update({m: math.nan for m in METRICS})
            row["error"] = f"{type(e).__name__}: {e}"[:500]
            self.instances = {}  # an instance in the error state is not reused
        row["seconds"] = time.perf_counter() - t0
        warned = [m for status, _, m in self.log if status >= 1]
        row["warnings"] = len(warned)
        row["first_warning"] = warned[0][:300] if warned else ""
        return row


    def resources(self):
        """The controller FMU's resources/ folder (extracted once), for loop-statistics."""
        if self._resources is None:
            d = pathlib.Path(tempfile.mkdtemp(prefix="study-res-"))
            with zipfile.ZipFile(self.controller_fmu) as z:
                z.extractall(d, [n for n in z.namelist() if n.startswith("resources/")])
            self._resources = d / "resources"
        return self._resources

    def run_all(self, cases):
        """[row] of the cases: each simulated, then the analytic statistics of all in one call."""
        rows = [self.run(c) for c in cases]
        try:
            for row, (h1, h2, f) in zip(rows, analytic_cases(LOOP_STATISTICS, self.resources(), cases)):
                row["analytic_head1_wk_rms"], row["analytic_head2_wk_rms"], row["analytic_rms_force_n"] = h1, h2, f
        except (OSError, RuntimeError, ValueError) as e:
            for row in rows:
                row["error"] = row["error"] or f"analytic statistics: {e}"[:500]
        return rows


_EVALUATORS = {}


def evaluator(plant_fmu, controller_fmu, reuse=True):
    """This process's Evaluator of the FMU pair (created on first use: each worker process loads
    the FMUs once)."""
    key = (str(plant_fmu), str(controller_fmu), reuse)
    if key not in _EVALUATORS:
        _EVALUATORS[key] = Evaluator(plant_fmu, controller_fmu, reuse)
    return _EVALUATORS[key]


def run_cases(cases, plant_fmu, controller_fmu, reuse=True):
    """The task a worker runs: [(key, case)] -> [row] (each row: key, metrics, error)."""
    ev = evaluator(plant_fmu, controller_fmu, reuse)
    rows = ev.run_all([case for _, case in cases])
    return [{"key": key, **row} for (key, _), row in zip(cases, rows)]
