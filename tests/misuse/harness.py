"""Shared pieces of the misuse, thread and memory tests: which FMUs are tested, how a short
reference run of each looks (co-simulation: `short_run`; Model Exchange: `me_short_run`,
`MERun`), and assertion helpers on statuses and log messages.

An FMU is described by a `Profile`; the misuse cases derive their value references from the
model description (first Real input, first Real output, a fixed parameter, ...), so adding the
controller is adding one `Profile` to `PROFILES`.
"""
from __future__ import annotations

import math
import os
import pathlib
from dataclasses import dataclass, field

import fmi2

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = pathlib.Path(os.environ.get("FMU_DIST", ROOT / "dist"))


@dataclass
class Profile:
    name: str
    path: pathlib.Path
    # A valid communication step and the number of steps of the short reference run.
    step: float
    n_steps: int = 100
    # name -> amplitude of a sinusoidal input of the short run
    inputs: dict[str, float] = field(default_factory=dict)
    # fixed Real parameter used in "set after initialization" cases
    fixed_param: str = ""
    # a Boolean parameter (for wrong-type cases), may be ""
    bool_param: str = ""
    # an enumeration/integer parameter, may be ""
    int_param: str = ""
    # physically invalid parameter values: (name, value) rejected at exitInitializationMode
    invalid_params: list[tuple[str, float]] = field(default_factory=list)

    def exists(self) -> bool:
        return self.path.exists()


PLANT = Profile(
    name="VehiclePassenger",
    path=DIST / "VehiclePassenger.fmu",
    step=1e-3,
    inputs={"zr1": 0.01, "zr2": 0.008, "zr3": 0.012, "zr4": 0.005, "F1": 200.0, "F3": -150.0},
    fixed_param="Mb",
    bool_param="seat1.occupied",
    int_param="method",
    invalid_params=[("Mb", -1900.0), ("Kf", -1.0), ("passenger1.mh", 0.0), ("Kt", 0.0),
                    ("passenger2.kp3", -5.0), ("Cf", -1.0), ("Lf", 0.0), ("passenger1.Ihp", -1.0)],
)

# The controller (being written): sample_period 1e-3 assumed as its step until its own
# description is read (see controller_profile()).
CONTROLLER = Profile(
    name="HinfController",
    path=DIST / "HinfController.fmu",
    step=1e-3,
    inputs={"a1": 0.5, "a2": -0.3, "a3": 0.4, "a4": 0.2},
    fixed_param="force_limit",
    int_param="design",
)

PROFILES = [PLANT, CONTROLLER]


def refine(profile: Profile, md: fmi2.ModelDescription) -> Profile:
    """Adjusts a profile to what the model description says (step = sample_period start)."""
    v = md.variables.get("sample_period")
    if v is not None and v.start:
        profile.step = float(v.start)
    if profile.fixed_param and profile.fixed_param not in md.variables:
        fixed = md.names("parameter", "Real", "fixed")
        profile.fixed_param = fixed[0] if fixed else ""
    profile.inputs = {k: a for k, a in profile.inputs.items() if k in md.variables}
    return profile


def input_value(profile: Profile, name: str, k: int) -> float:
    a = profile.inputs[name]
    i = list(profile.inputs).index(name)
    return a * math.sin(2 * math.pi * (1.3 + 0.7 * i) * k * profile.step + i)


def short_run(inst: fmi2.Instance, profile: Profile, phase: int = 0) -> list[float]:
    """setup/enter/exit, n_steps with sinusoidal inputs; returns all Real outputs at the end
    (and asserts every call returned fmi2OK)."""
    assert inst.init() == fmi2.OK, inst.log_text()
    names = list(profile.inputs)
    outs = inst.md.names("output", "Real")
    for k in range(profile.n_steps):
        vals = [input_value(profile, n, k + phase) for n in names]
        assert inst.set_real(names, vals) == fmi2.OK, inst.log_text()
        assert inst.step(k * profile.step, profile.step) == fmi2.OK, inst.log_text()
    s, y = inst.get_real(outs)
    assert s == fmi2.OK, inst.log_text()
    return y


def errors(records, status=fmi2.ERROR):
    return [r for r in records if r.status == status]


def assert_logged(inst: fmi2.Instance, mark: int, status: int, *needles: str):
    """A record since `mark` with this status (category logStatusError for Error/Fatal,
    logStatusWarning for Warning/Discard) names every needle."""
    cat = "logStatusError" if status in (fmi2.ERROR, fmi2.FATAL) else "logStatusWarning"
    recs = [r for r in inst.since(mark) if r.status == status and r.category == cat]
    assert recs, f"no {fmi2.STATUS_NAMES[status]} message logged; log:\n{inst.log_text()}"
    ok = [r for r in recs if all(n in r.message for n in needles)]
    assert ok, f"no message names {needles}:\n" + "\n".join(map(str, recs))
    return ok[0]


def me_short_run(inst: fmi2.Instance, profile: Profile, phase: int = 0, substeps: int = 4) -> list[float]:
    """The Model Exchange counterpart of `short_run` (an instance created with fmuType 0):
    setup/enter/exit, the event iteration at the start time, continuous-time mode, then
    `MERun.advance` over profile.n_steps periods. Returns all Real outputs followed by the
    continuous states at the end, and asserts fmi2OK for every call."""
    OK = fmi2.OK
    assert inst.init() == OK, inst.log_text()
    s, info = inst.event_iteration()
    assert s == OK, inst.log_text()
    assert inst.enter_continuous_time_mode() == OK, inst.log_text()
    run = MERun(inst, profile, info, substeps)
    return run.advance(0, profile.n_steps, phase)


class MERun:
    """Forward-Euler integration of an ME instance in continuous-time mode: each period of
    profile.step in `substeps` steps through fmi2SetTime/fmi2SetContinuousStates/
    fmi2GetDerivatives/fmi2CompletedIntegratorStep, the sinusoidal inputs of `short_run` set
    at the start of each period, every time event handled at its time (fmi2EnterEventMode,
    fmi2NewDiscreteStates until no new discrete states are needed,
    fmi2EnterContinuousTimeMode). Asserts fmi2OK for every call."""

    def __init__(self, inst: fmi2.Instance, profile: Profile, info, substeps: int = 4):
        self.inst, self.profile, self.info, self.substeps = inst, profile, info, substeps
        self.nx = len(inst.md.states)
        s, self.x = inst.get_continuous_states(self.nx)
        assert s == fmi2.OK, inst.log_text()
        self.t = None  # set by the first advance

    def save(self):
        """The integrator's own state (to go with an FMU state)."""
        return self.t, list(self.x), self.info

    def restore(self, saved):
        self.t, self.x, self.info = saved[0], list(saved[1]), saved[2]

    def advance(self, k0: int, n: int, phase: int = 0) -> list[float]:
        """Periods k0 .. k0+n-1 (period k starts at k*profile.step); returns all Real outputs
        followed by the continuous states at the end."""
        OK = fmi2.OK
        inst, profile, nx = self.inst, self.profile, self.nx
        names = list(profile.inputs)
        outs = inst.md.names("output", "Real")
        h = profile.step / self.substeps
        tol = 1e-9 * h
        t = k0 * profile.step if self.t is None else self.t
        x, info = self.x, self.info
        for k in range(k0, k0 + n):
            assert inst.set_real(names, [input_value(profile, m, k + phase) for m in names]) == OK, inst.log_text()
            for j in range(self.substeps):
                t_end = k * profile.step + (j + 1) * h
                while t < t_end - tol:
                    te = info.nextEventTime if info.nextEventTimeDefined else math.inf
                    t_next = te if te <= t_end + tol else t_end
                    if nx:
                        s, dx = inst.get_derivatives(nx)
                        assert s == OK, inst.log_text()
                        x = [xi + (t_next - t) * di for xi, di in zip(x, dx)]
                    assert inst.set_time(t_next) == OK, inst.log_text()
                    if nx:
                        assert inst.set_continuous_states(x) == OK, inst.log_text()
                    s, step_event, terminate = inst.completed_integrator_step()
                    assert s == OK and not terminate, inst.log_text()
                    t = t_next
                    if step_event or te <= t_next + tol:
                        assert inst.enter_event_mode() == OK, inst.log_text()
                        s, info = inst.event_iteration()
                        assert s == OK, inst.log_text()
                        assert inst.enter_continuous_time_mode() == OK, inst.log_text()
                        if info.valuesOfContinuousStatesChanged:
                            s, x = inst.get_continuous_states(nx)
                            assert s == OK, inst.log_text()
        self.t, self.x, self.info = t, x, info
        s, y = inst.get_real(outs)
        assert s == OK, inst.log_text()
        s, xs = inst.get_continuous_states(nx)
        assert s == OK, inst.log_text()
        return y + xs
