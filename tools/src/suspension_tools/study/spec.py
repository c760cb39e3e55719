"""Study specs: a TOML file that expands into cases, checked completely before any work starts.

    [study]
    name = "population"            # output folder name (studies/out/<name>)
    designs = ["Passive", "Passenger", "SeatPosition", "VehicleCoG", "Occupants"]
    road_classes = ["C"]           # ISO 8608 classes A..H
    speeds_kmh = [60.0]
    seeds = [1]                    # road seeds (the four tracks' random phases)
    duration = 10.0                # s simulated per case
    discard = 1.0                  # s of start-up left out of every metric
    samples = 200                  # draws of the random parameters (1 if there are none)
    seed = 2026                    # seed of those draws

    [parameters."passenger1.kp3"]  # any parameter of VehiclePassenger.fmu
    distribution = "normal"        # normal | lognormal | uniform | values | grid
    mean = 96000.0
    std = 15000.0

    [controller]                   # optional parameters of HinfController.fmu
    force_limit = 0.0

Random parameters (normal, lognormal, uniform) are drawn ``samples`` times with one generator
(numpy PCG64, ``seed``): draw i of every random parameter makes population member i. ``values``
and ``grid`` parameters multiply the cases (every combination). The cases are designs × road
classes × speeds × seeds × grid combinations × population members.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import pathlib
import tomllib
from dataclasses import dataclass, field

import numpy as np

from ..ridecomfort import iso8608

#: ISO 8608 classes and their geometric-mean G_d(n0) [m^3].
ROAD_CLASSES = {c: iso8608.gd_n0(c) for c in iso8608.CLASSES}
PASSIVE = "Passive"
#: The plant's checks at initialization (vehicle-model/src/params.rs), applied to every drawn
#: value before a case runs: masses, inertias, springs, lengths and tracks > 0; dampers, Hr,
#: Hp and g >= 0; seat positions (seatN.px/py/pz) any finite value.
POSITIVE_UNITS = {"kg", "kg.m2", "N/m", "N.m/rad", "m"}
NON_NEGATIVE_UNITS = {"N.s/m", "N.m.s/rad"}
NON_NEGATIVE_NAMES = {"Hr", "Hp", "g"}
STUDY_KEYS = {"name", "designs", "road_classes", "speeds_kmh", "seeds", "duration", "discard",
              "samples", "seed"}
DISTRIBUTIONS = {"normal": {"mean", "std"}, "lognormal": {"mean", "std"},
                 "uniform": {"low", "high"}, "values": {"values"}, "grid": {"start", "stop", "num"}}
#: Optional bounds of a normal draw (values outside are drawn again, up to 100 times).
TRUNCATION = {"low", "high"}


class StudyError(ValueError):
    """A spec problem, reported before any case runs (printed without a traceback)."""


@dataclass
class Variables:
    """What the two FMUs accept: plant parameters with their units, the controller's
    parameters and its design names (read from their modelDescription.xml)."""
    plant: dict
    controller: dict
    designs: list

    @classmethod
    def of(cls, plant_fmu, controller_fmu):
        from fmpy import read_model_description
        p = read_model_description(str(plant_fmu))
        c = read_model_description(str(controller_fmu))
        plant = {v.name: v for v in p.modelVariables if v.causality == "parameter"}
        ctl = {v.name: v for v in c.modelVariables if v.causality == "parameter"}
        designs = [it.name for it in ctl["design"].declaredType.items]
        return cls(plant, ctl, designs)


@dataclass
class Study:
    name: str
    designs: list
    road_classes: list
    speeds_kmh: list
    seeds: list
    duration: float
    discard: float
    samples: int
    seed: int
    random: dict = field(default_factory=dict)   # name -> np.ndarray of `samples` draws
    grid: dict = field(default_factory=dict)     # name -> list of values
    controller: dict = field(default_factory=dict)
    source: str = ""

    def varied(self):
        """The names of the varied plant parameters (random first, then grid)."""
        return list(self.random) + list(self.grid)

    def cases(self):
        """Every case as a dict: design, road_class, speed_kmh, seed, duration, discard,
        member (population index), controller (dict) and params (plant parameter -> value)."""
        grid_names = list(self.grid)
        combos = list(itertools.product(*(self.grid[n] for n in grid_names))) or [()]
        members = range(self.samples if self.random else 1)
        out = []
        for design, cls, v, s, combo, i in itertools.product(
                self.designs, self.road_classes, self.speeds_kmh, self.seeds, combos, members):
            params = {n: float(self.random[n][i]) for n in self.random}
            params.update({n: float(x) for n, x in zip(grid_names, combo)})
            out.append({"design": design, "road_class": cls, "speed_kmh": float(v), "seed": int(s),
                        "duration": self.duration, "discard": self.discard, "member": int(i),
                        "controller": dict(self.controller), "params": params})
        return out


def case_key(case, checksums):
    """The case's identity: SHA-256 (16 hex digits) of its definition and the FMUs' checksums,
    so that rebuilt FMUs make new cases and a rerun finds the finished ones."""
    text = json.dumps({"case": case, "fmus": checksums}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _number(where, v, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise StudyError(f"{where}: {v!r} is not a finite number")
    if integer and int(v) != v:
        raise StudyError(f"{where}: {v!r} is not a whole number")
    return int(v) if integer else float(v)


def _list(where, v, each):
    if not isinstance(v, list):
        v = [v]
    if not v:
        raise StudyError(f"{where}: the list is empty")
    return [each(f"{where}[{i}]", x) for i, x in enumerate(v)]


def _draw(name, d, n, rng):
    kind = d.get("distribution")
    if kind not in DISTRIBUTIONS:
        raise StudyError(f"parameters.{name}: distribution {kind!r}: one of {sorted(DISTRIBUTIONS)}")
    allowed = DISTRIBUTIONS[kind] | {"distribution"} | (TRUNCATION if kind == "normal" else set())
    extra = set(d) - allowed
    missing = DISTRIBUTIONS[kind] - set(d)
    if extra:
        raise StudyError(f"parameters.{name}: unknown key(s) {sorted(extra)} for {kind} "
                         f"(it takes {sorted(allowed - {'distribution'})})")
    if missing:
        raise StudyError(f"parameters.{name}: {kind} needs {sorted(missing)}")
    num = {k: _number(f"parameters.{name}.{k}", d[k]) for k in d if k not in ("distribution", "values")}
    where = f"parameters.{name}"
    if kind == "values":
        return "grid", _list(f"{where}.values", d["values"], _number)
    if kind == "grid":
        cnt = _number(f"{where}.num", d["num"], integer=True)
        if cnt < 1:
            raise StudyError(f"{where}: num = {cnt}: an empty range (num must be >= 1)")
        if cnt > 1 and num["stop"] == num["start"]:
            raise StudyError(f"{where}: start = stop = {num['start']} with num = {cnt}: an empty range")
        return "grid", [float(x) for x in np.linspace(num["start"], num["stop"], cnt)]
    if kind == "uniform":
        if not num["high"] > num["low"]:
            raise StudyError(f"{where}: uniform low = {num['low']} >= high = {num['high']}: an empty range")
        return "random", rng.uniform(num["low"], num["high"], n)
    if num["std"] < 0:
        raise StudyError(f"{where}: std = {num['std']} < 0")
    if kind == "lognormal":
        if num["mean"] <= 0:
            raise StudyError(f"{where}: lognormal mean = {num['mean']} must be > 0")
        s2 = math.log1p((num["std"] / num["mean"]) ** 2)
        return "random", rng.lognormal(math.log(num["mean"]) - s2 / 2, math.sqrt(s2), n)
    lo, hi = num.get("low", -math.inf), num.get("high", math.inf)
    if not hi > lo:
        raise StudyError(f"{where}: normal truncated to low = {lo} >= high = {hi}: an empty range")
    x = rng.normal(num["mean"], num["std"], n)
    for _ in range(100):
        bad = (x < lo) | (x > hi)
        if not bad.any():
            break
        x[bad] = rng.normal(num["mean"], num["std"], int(bad.sum()))
    else:
        raise StudyError(f"{where}: normal({num['mean']}, {num['std']}) rarely falls in [{lo}, {hi}]")
    return "random", x


def _check_value(name, unit, x):
    bad = None
    if name.startswith("seat"):
        pass
    elif name in NON_NEGATIVE_NAMES or unit in NON_NEGATIVE_UNITS:
        bad = None if x >= 0 else "must be >= 0"
    elif unit in POSITIVE_UNITS and not x > 0:
        bad = "must be > 0"
    if bad:
        raise StudyError(f"parameters.{name}: the value {x:g} {unit} {bad} (narrow the distribution, "
                         f"truncate a normal one with low/high, or use lognormal)")


def parse(text, variables, source="<spec>"):
    """The Study of a TOML text, checked against the FMUs' variables. Raises StudyError."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise StudyError(f"{source}: not valid TOML: {e}")
    unknown = set(doc) - {"study", "parameters", "controller"}
    if unknown:
        raise StudyError(f"{source}: unknown table(s) {sorted(unknown)} (study, parameters, controller)")
    st = doc.get("study")
    if not isinstance(st, dict):
        raise StudyError(f"{source}: no [study] table")
    extra = set(st) - STUDY_KEYS
    if extra:
        raise StudyError(f"study: unknown key(s) {sorted(extra)} (known: {sorted(STUDY_KEYS)})")
    name = st.get("name")
    if not isinstance(name, str) or not name or not all(c.isalnum() or c in "-_" for c in name):
        raise StudyError(f"study.name: {name!r}: a non-empty name of letters, digits, - and _")
    known = [PASSIVE] + variables.designs

    def design(where, d):
        if d not in known:
            raise StudyError(f"{where}: unknown design {d!r} (one of {known})")
        return d

    def road(where, c):
        if c not in ROAD_CLASSES:
            raise StudyError(f"{where}: unknown road class {c!r} (ISO 8608: {''.join(ROAD_CLASSES)})")
        return c

    def speed(where, v):
        v = _number(where, v)
        if v <= 0:
            raise StudyError(f"{where}: speed {v} km/h must be > 0")
        return v

    designs = _list("study.designs", st.get("designs", [PASSIVE] + variables.designs), design)
    classes = _list("study.road_classes", st.get("road_classes", ["C"]), road)
    speeds = _list("study.speeds_kmh", st.get("speeds_kmh", [60.0]), speed)
    seeds = _list("study.seeds", st.get("seeds", [1]), lambda w, s: _number(w, s, integer=True))
    duration = _number("study.duration", st.get("duration", 10.0))
    discard = _number("study.discard", st.get("discard", 1.0))
    if not 0 <= discard < duration:
        raise StudyError(f"study: discard = {discard} s must lie in [0, duration = {duration} s)")
    if duration - discard < 1.0:
        raise StudyError(f"study: {duration - discard} s evaluated per case; at least 1 s is needed")
    samples = _number("study.samples", st.get("samples", 1), integer=True)
    if samples < 1:
        raise StudyError(f"study.samples = {samples}: an empty population (must be >= 1)")
    seed = _number("study.seed", st.get("seed", 0), integer=True)
    study = Study(name, designs, classes, speeds, seeds, duration, discard, samples, seed, source=source)
    rng = np.random.Generator(np.random.PCG64(seed))
    params = doc.get("parameters", {})
    if not isinstance(params, dict):
        raise StudyError("parameters: must be a table of [parameters.\"<name>\"] tables")
    for pname in sorted(params):
        d = params[pname]
        var = variables.plant.get(pname)
        if var is None:
            close = [n for n in variables.plant if n.split(".")[-1] == pname.split(".")[-1]][:5]
            raise StudyError(f"parameters.{pname}: VehiclePassenger.fmu has no parameter {pname!r}"
                             + (f" (did you mean one of {close}?)" if close else ""))
        if var.type != "Real":
            raise StudyError(f"parameters.{pname}: a {var.type} parameter; only Real parameters vary")
        if not isinstance(d, dict):
            raise StudyError(f"parameters.{pname}: must be a table with a distribution")
        kind, values = _draw(pname, d, samples, rng)
        for x in values:
            _check_value(pname, var.unit, float(x))
        (study.random if kind == "random" else study.grid)[pname] = values
    ctl = doc.get("controller", {})
    for cname, v in ctl.items():
        var = variables.controller.get(cname)
        if var is None or cname == "design":
            raise StudyError(f"controller.{cname}: HinfController.fmu has no such parameter "
                             f"(set designs in [study]; known: {sorted(set(variables.controller) - {'design'})})")
        if var.type == "Boolean":
            if not isinstance(v, bool):
                raise StudyError(f"controller.{cname}: {v!r} is not true or false")
        else:
            v = _number(f"controller.{cname}", v, integer=var.type == "Integer")
        study.controller[cname] = v
    return study


def load(path, variables):
    """The Study of a spec file (StudyError if it cannot be read or is not valid)."""
    path = pathlib.Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise StudyError(f"cannot read the spec {path}: {e}")
    return parse(text, variables, source=str(path))
