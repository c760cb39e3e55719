"""Misuse of the FMI 2.0 C API through a raw ctypes binding (tests/misuse/fmi2.py), on every
FMU of tests/misuse/harness.py's PROFILES (the plant and the controller), through both of
their interfaces: co-simulation (fmuType 1) and Model Exchange (fmuType 0).

Every case calls the library directly, asserts the returned status and that a log message
(category logStatusError/logStatusWarning) names the problem: the function, the variable or
value reference, the state. After every case the instance is reset with fmi2Reset and must
reproduce a fresh instance's short run bit for bit: 100 steps with sinusoidal inputs for a
co-simulation instance (harness.short_run), 100 periods of forward-Euler integration with
every time event handled for a Model Exchange instance (harness.me_short_run).

Also here: 8 instances on 8 Python threads against the same runs done serially.
The table of cases is in tests/misuse/README.md.
"""
import ctypes as C
import math
import pathlib
import random
import subprocess
import sys
import threading

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import fmi2  # noqa: E402
import harness  # noqa: E402
from fmi2 import DISCARD, ERROR, OK, WARNING  # noqa: E402
from harness import (CONTROLLER, PLANT, PROFILES, MERun, assert_logged, errors,  # noqa: E402
                     me_short_run, short_run)

NAN, INF = float("nan"), float("inf")


class Ctx:
    """One FMU under test: its extracted binary, profile and reference run."""

    def __init__(self, prof, fmu):
        self.prof, self.fmu, self.md, self.lib = prof, fmu, fmu.md, fmu.lib
        self.instances = []
        md = self.md
        self.inp = md.names("input", "Real")[0]
        self.out = md.names("output", "Real")[0]
        self.fixed = prof.fixed_param
        self.boolp = prof.bool_param or next(iter(md.names("parameter", "Boolean")), "")
        self.intp = prof.int_param or next(iter(md.names("parameter", "Enumeration")
                                                + md.names("parameter", "Integer")), "")
        ref_inst = self.new()
        self.ref = short_run(ref_inst, prof)
        ref_inst.free()
        self.nx = len(md.states)
        self._ref_me = None

    @property
    def ref_me(self):
        """The ME short run of a fresh Model Exchange instance (made on first use)."""
        if self._ref_me is None:
            i = self.new_me()
            assert i.c, i.log_text()
            self._ref_me = me_short_run(i, self.prof)
            i.free()
        return self._ref_me

    def new(self, **kw) -> fmi2.Instance:
        kw.setdefault("name", f"{self.prof.name}-{len(self.instances)}")
        i = self.fmu.instantiate(**kw)
        self.instances.append(i)
        return i

    def new_me(self, **kw) -> fmi2.Instance:
        """An instance of the Model Exchange interface (fmuType 0)."""
        kw.setdefault("fmu_type", fmi2.MODEL_EXCHANGE)
        return self.new(**kw)

    def ready(self, **kw) -> fmi2.Instance:
        """An instance in stepComplete (after initialization, one step)."""
        i = self.new(**kw)
        assert i.init() == OK, i.log_text()
        assert i.step(0.0, self.prof.step) == OK, i.log_text()
        return i

    def free_all(self):
        for i in self.instances:
            i.free()


@pytest.fixture(scope="module", params=PROFILES, ids=[p.name for p in PROFILES])
def ctx(request, plant_fmu, tmp_path_factory):
    prof = request.param
    if prof is PLANT:
        prof.path = pathlib.Path(plant_fmu)
    elif not prof.exists():
        pytest.skip(f"{prof.path} is not built yet")
    fmu = fmi2.FMU(prof.path, tmp_path_factory.mktemp(prof.name))
    harness.refine(prof, fmu.md)
    c = Ctx(prof, fmu)
    yield c
    c.free_all()


def recovers(ctx, inst):
    """fmi2Reset brings the instance back: a short run equals the fresh instance's."""
    m = inst.mark()
    assert inst.reset() == OK, inst.log_text()
    y = short_run(inst, ctx.prof)
    assert y == ctx.ref, "after fmi2Reset the run differs from a fresh instance's"
    assert all(math.isfinite(v) for v in y) and any(v != 0 for v in y)
    assert not errors(inst.since(m)), inst.log_text()


def call(inst, f, *args, expect=ERROR, names=()):
    """Calls `f(*args)`, asserts the status and (for Error/Discard) a message naming `names`."""
    m = inst.mark()
    s = f(*args)
    s = s[0] if isinstance(s, tuple) else s
    assert s == expect, f"expected {fmi2.STATUS_NAMES[expect]}, got {s}; log:\n{inst.log_text()}"
    if expect in (ERROR, DISCARD):
        return assert_logged(inst, m, expect, *names)
    assert not errors(inst.since(m)), inst.log_text()
    return None


CASES = []


def case(category, only=None):
    def deco(f):
        CASES.append(pytest.param(f, only, id=f"{category}:{f.__name__}"))
        return f
    return deco


@pytest.mark.parametrize("fn,only", CASES)
def test_misuse(ctx, fn, only):
    if only and ctx.prof.name != only:
        pytest.skip(f"{only} only")
    inst = fn(ctx)
    if inst is not None:
        recovers(ctx, inst)


P = C.POINTER
NULL = None


def u32s(*v):
    return (C.c_uint32 * len(v))(*v)


def f64s(*v):
    return (C.c_double * len(v))(*v)


def i32s(*v):
    return (C.c_int * len(v))(*v)


# ---------------------------------------------------------------------------------------------
# NULL component: the FMU cannot know a logger, so it must return fmi2Error without crashing
# and without logging anything (to anyone), and other instances are unaffected.

NULL_COMPONENT_CALLS = {
    "fmi2SetupExperiment": lambda L: L.SetupExperiment(NULL, 0, 0.0, 0.0, 0, 0.0),
    "fmi2EnterInitializationMode": lambda L: L.EnterInitializationMode(NULL),
    "fmi2ExitInitializationMode": lambda L: L.ExitInitializationMode(NULL),
    "fmi2Terminate": lambda L: L.Terminate(NULL),
    "fmi2Reset": lambda L: L.Reset(NULL),
    "fmi2DoStep": lambda L: L.DoStep(NULL, 0.0, 1e-3, 1),
    "fmi2GetReal": lambda L: L.GetReal(NULL, u32s(0), 1, f64s(0)),
    "fmi2SetReal": lambda L: L.SetReal(NULL, u32s(0), 1, f64s(0)),
    "fmi2GetBoolean": lambda L: L.GetBoolean(NULL, u32s(0), 1, i32s(0)),
    "fmi2SetDebugLogging": lambda L: L.SetDebugLogging(NULL, 1, 0, NULL),
    "fmi2GetFMUstate": lambda L: L.GetFMUstate(NULL, C.byref(C.c_void_p())),
    "fmi2DeSerializeFMUstate": lambda L: L.DeSerializeFMUstate(NULL, b"x", 1,
                                                               C.byref(C.c_void_p())),
    "fmi2GetRealStatus": lambda L: L.GetRealStatus(NULL, 2, f64s(0)),
    "fmi2CancelStep": lambda L: L.CancelStep(NULL),
    "fmi2EnterEventMode": lambda L: L.EnterEventMode(NULL),
    "fmi2NewDiscreteStates": lambda L: L.NewDiscreteStates(NULL, C.byref(fmi2.EventInfo())),
    "fmi2EnterContinuousTimeMode": lambda L: L.EnterContinuousTimeMode(NULL),
    "fmi2CompletedIntegratorStep": lambda L: L.CompletedIntegratorStep(
        NULL, 1, C.byref(C.c_int()), C.byref(C.c_int())),
    "fmi2SetTime": lambda L: L.SetTime(NULL, 0.0),
    "fmi2SetContinuousStates": lambda L: L.SetContinuousStates(NULL, (C.c_double * 62)(), 62),
    "fmi2GetContinuousStates": lambda L: L.GetContinuousStates(NULL, (C.c_double * 62)(), 62),
    "fmi2GetDerivatives": lambda L: L.GetDerivatives(NULL, (C.c_double * 62)(), 62),
    "fmi2GetNominalsOfContinuousStates": lambda L: L.GetNominalsOfContinuousStates(
        NULL, (C.c_double * 62)(), 62),
    "fmi2GetEventIndicators": lambda L: L.GetEventIndicators(NULL, (C.c_double * 1)(), 0),
}


@pytest.mark.parametrize("fname", list(NULL_COMPONENT_CALLS))
def test_null_component(ctx, fname):
    live = ctx.ready()
    before = sum(len(fmi2.logs_of(k)) for k in list(fmi2._LOGS))
    assert NULL_COMPONENT_CALLS[fname](ctx.lib) == ERROR
    ctx.lib.FreeInstance(NULL)  # a no-op, must not crash
    after = sum(len(fmi2.logs_of(k)) for k in list(fmi2._LOGS))
    assert after == before, "a call with a NULL component logged to some instance"
    assert live.step(ctx.prof.step, ctx.prof.step) == OK, live.log_text()
    recovers(ctx, live)


# ---------------------------------------------------------------------------------------------
# NULL arrays with a nonzero length

@case("null-array")
def get_real_vr_null(c):
    i = c.ready()
    call(i, c.lib.GetReal, i.c, NULL, 2, f64s(0, 0), names=("fmi2GetReal", "vr is NULL", "2"))
    return i


@case("null-array")
def get_real_value_null(c):
    i = c.ready()
    call(i, c.lib.GetReal, i.c, u32s(c.md.vr(c.out)), 1, NULL,
         names=("fmi2GetReal", "value is NULL"))
    return i


@case("null-array")
def set_real_vr_null(c):
    i = c.ready()
    call(i, c.lib.SetReal, i.c, NULL, 3, f64s(0, 0, 0), names=("fmi2SetReal", "vr is NULL", "3"))
    return i


@case("null-array")
def set_real_value_null(c):
    i = c.ready()
    call(i, c.lib.SetReal, i.c, u32s(c.md.vr(c.inp)), 1, NULL,
         names=("fmi2SetReal", "value is NULL"))
    return i


@case("null-array")
def get_integer_value_null(c):
    i = c.ready()
    call(i, c.lib.GetInteger, i.c, u32s(0), 1, NULL, names=("fmi2GetInteger", "value is NULL"))
    return i


@case("null-array")
def set_integer_vr_null(c):
    i = c.new()
    call(i, c.lib.SetInteger, i.c, NULL, 1, i32s(1), names=("fmi2SetInteger", "vr is NULL"))
    return i


@case("null-array")
def get_boolean_value_null(c):
    i = c.ready()
    call(i, c.lib.GetBoolean, i.c, u32s(0), 1, NULL, names=("fmi2GetBoolean", "value is NULL"))
    return i


@case("null-array")
def set_boolean_value_null(c):
    i = c.new()
    call(i, c.lib.SetBoolean, i.c, u32s(0), 1, NULL, names=("fmi2SetBoolean", "value is NULL"))
    return i


@case("null-array")
def get_string_value_null(c):
    i = c.ready()
    call(i, c.lib.GetString, i.c, u32s(0), 1, NULL, names=("fmi2GetString", "value is NULL"))
    return i


@case("null-array")
def set_string_value_null(c):
    i = c.new()
    call(i, c.lib.SetString, i.c, u32s(0), 1, NULL, names=("fmi2SetString", "value is NULL"))
    return i


@case("null-array")
def set_debug_logging_categories_null(c):
    i = c.new()
    call(i, c.lib.SetDebugLogging, i.c, 1, 2, NULL,
         names=("fmi2SetDebugLogging", "categories is NULL", "2"))
    return i


@case("null-array")
def directional_derivative_dvunknown_null(c):
    i = c.ready()
    call(i, c.lib.GetDirectionalDerivative, i.c, u32s(c.md.vr(c.out)), 1, u32s(c.md.vr(c.inp)), 1,
         f64s(1.0), NULL, names=("fmi2GetDirectionalDerivative", "dvUnknown is NULL"))
    return i


@case("null-array")
def deserialize_buffer_null(c):
    i = c.ready()
    call(i, c.lib.DeSerializeFMUstate, i.c, NULL, 16, C.byref(C.c_void_p()),
         names=("fmi2DeSerializeFMUstate", "serializedState is NULL", "16"))
    return i


@case("null-array")
def get_fmu_state_pointer_null(c):
    i = c.ready()
    call(i, c.lib.GetFMUstate, i.c, NULL, names=("fmi2GetFMUstate", "FMUstate pointer is NULL"))
    return i


@case("null-array")
def serialized_size_pointer_null(c):
    i = c.ready()
    st, s = i.get_state()
    assert st == OK
    call(i, c.lib.SerializedFMUstateSize, i.c, s, NULL,
         names=("fmi2SerializedFMUstateSize", "size pointer is NULL"))
    assert i.free_state(s) == (OK, None)
    return i


@case("null-array")
def set_fmu_state_null(c):
    i = c.ready()
    call(i, c.lib.SetFMUstate, i.c, NULL, names=("fmi2SetFMUstate", "FMUstate is NULL"))
    return i


@case("null-array")
def null_arrays_with_length_zero_are_fine(c):
    i = c.ready()
    call(i, c.lib.GetReal, i.c, NULL, 0, NULL, expect=OK)
    call(i, c.lib.SetReal, i.c, NULL, 0, NULL, expect=OK)
    call(i, c.lib.GetBoolean, i.c, NULL, 0, NULL, expect=OK)
    call(i, c.lib.GetString, i.c, NULL, 0, NULL, expect=OK)
    call(i, c.lib.SetDebugLogging, i.c, 0, 0, NULL, expect=OK)
    call(i, c.lib.FreeFMUstate, i.c, NULL, expect=OK)
    assert i.step(c.prof.step, c.prof.step) == OK
    return i


# ---------------------------------------------------------------------------------------------
# Unknown value references

BIG = 999_999


@case("unknown-vr")
def get_real_unknown(c):
    i = c.ready()
    call(i, i.get_real, [BIG], names=("fmi2GetReal", f"unknown value reference {BIG}"))
    return i


@case("unknown-vr")
def get_real_unknown_after_a_known_one(c):
    i = c.ready()
    call(i, i.get_real, [c.out, BIG + 1], names=("fmi2GetReal", f"value reference {BIG + 1}"))
    return i


@case("unknown-vr")
def set_real_max_u32(c):
    i = c.ready()
    call(i, i.set_real, [0xFFFFFFFF], [1.0], names=("fmi2SetReal", "value reference 4294967295"))
    return i


@case("unknown-vr")
def get_integer_unknown(c):
    i = c.ready()
    call(i, i.get_integer, [BIG], names=("fmi2GetInteger", f"unknown value reference {BIG}"))
    return i


@case("unknown-vr")
def set_integer_unknown(c):
    i = c.new()
    call(i, i.set_integer, [BIG], [1], names=("fmi2SetInteger", f"unknown value reference {BIG}"))
    return i


@case("unknown-vr")
def get_boolean_unknown(c):
    i = c.ready()
    call(i, i.get_boolean, [BIG], names=("fmi2GetBoolean", f"unknown value reference {BIG}"))
    return i


@case("unknown-vr")
def set_boolean_unknown(c):
    i = c.new()
    call(i, i.set_boolean, [BIG], [True], names=("fmi2SetBoolean", f"value reference {BIG}"))
    return i


@case("unknown-vr")
def get_string_unknown(c):
    i = c.ready()
    call(i, i.get_string, [BIG], names=("fmi2GetString", f"unknown value reference {BIG}"))
    return i


@case("unknown-vr")
def set_string_unknown(c):
    i = c.new()
    call(i, i.set_string, [BIG], ["x"], names=("fmi2SetString", f"unknown value reference {BIG}"))
    return i


@case("unknown-vr", only="VehiclePassenger")
def directional_derivative_unknown(c):
    i = c.ready()
    call(i, c.lib.GetDirectionalDerivative, i.c, u32s(c.md.vr(c.out)), 1, u32s(BIG), 1,
         f64s(1.0), f64s(0.0), names=("fmi2GetDirectionalDerivative", f"value reference {BIG}"))
    return i


# ---------------------------------------------------------------------------------------------
# Wrong types

def _vr_text(c, name):
    return f"'{name}' (value reference {c.md.vr(name)})"


@case("wrong-type")
def get_integer_on_real(c):
    i = c.ready()
    call(i, i.get_integer, [c.fixed], names=("fmi2GetInteger", _vr_text(c, c.fixed), "Real, not Integer"))
    return i


@case("wrong-type")
def get_real_on_boolean(c):
    if not c.boolp:
        pytest.skip("no Boolean variable")
    i = c.ready()
    call(i, i.get_real, [c.boolp], names=("fmi2GetReal", _vr_text(c, c.boolp), "Boolean, not Real"))
    return i


@case("wrong-type")
def get_boolean_on_real(c):
    i = c.ready()
    call(i, i.get_boolean, [c.inp], names=("fmi2GetBoolean", _vr_text(c, c.inp), "Real, not Boolean"))
    return i


@case("wrong-type")
def get_real_on_enumeration(c):
    if not c.intp:
        pytest.skip("no Integer/Enumeration parameter")
    i = c.ready()
    call(i, i.get_real, [c.intp], names=("fmi2GetReal", _vr_text(c, c.intp), "Integer, not Real"))
    return i


@case("wrong-type")
def set_real_on_enumeration(c):
    if not c.intp:
        pytest.skip("no Integer/Enumeration parameter")
    i = c.new()
    call(i, i.set_real, [c.intp], [2.0], names=("fmi2SetReal", _vr_text(c, c.intp), "not Real"))
    return i


@case("wrong-type")
def set_integer_on_boolean(c):
    if not c.boolp:
        pytest.skip("no Boolean variable")
    i = c.new()
    call(i, i.set_integer, [c.boolp], [1], names=("fmi2SetInteger", _vr_text(c, c.boolp), "not Integer"))
    return i


@case("wrong-type")
def set_boolean_on_real(c):
    i = c.new()
    call(i, i.set_boolean, [c.fixed], [True], names=("fmi2SetBoolean", _vr_text(c, c.fixed), "not Boolean"))
    return i


@case("wrong-type")
def get_string_on_real(c):
    i = c.ready()
    call(i, i.get_string, [c.out], names=("fmi2GetString", _vr_text(c, c.out), "not String"))
    return i


@case("wrong-type")
def set_string_on_real(c):
    i = c.new()
    call(i, i.set_string, [c.inp], ["1.0"], names=("fmi2SetString", _vr_text(c, c.inp), "not String"))
    return i


# ---------------------------------------------------------------------------------------------
# The FMI 2.0 co-simulation state machine

def _in_init(c):
    i = c.new()
    assert i.setup() == OK and i.enter() == OK, i.log_text()
    return i


@case("state")
def do_step_before_initialization(c):
    i = c.new()
    call(i, i.step, 0.0, c.prof.step, names=("fmi2DoStep", "not allowed in state 'instantiated'"))
    return i


@case("state")
def do_step_in_initialization_mode(c):
    i = _in_init(c)
    call(i, i.step, 0.0, c.prof.step, names=("fmi2DoStep", "'initializationMode'"))
    return i


@case("state")
def enter_initialization_twice(c):
    i = _in_init(c)
    call(i, i.enter, names=("fmi2EnterInitializationMode", "'initializationMode'"))
    return i


@case("state")
def exit_initialization_before_enter(c):
    i = c.new()
    assert i.setup() == OK
    call(i, i.exit, names=("fmi2ExitInitializationMode", "'instantiated'"))
    return i


@case("state")
def exit_initialization_twice(c):
    i = c.ready()
    call(i, i.exit, names=("fmi2ExitInitializationMode", "'stepComplete'"))
    return i


@case("state")
def set_fixed_parameter_after_initialization(c):
    i = c.ready()
    call(i, i.set_real, [c.fixed], [1.0], names=("fmi2SetReal", f"'{c.fixed}'", "Fixed", "'stepComplete'"))
    return i


@case("state")
def set_boolean_parameter_after_initialization(c):
    if not c.boolp:
        pytest.skip("no Boolean parameter")
    i = c.ready()
    call(i, i.set_boolean, [c.boolp], [False], names=("fmi2SetBoolean", f"'{c.boolp}'", "'stepComplete'"))
    return i


@case("state")
def set_enumeration_parameter_after_initialization(c):
    if not c.intp:
        pytest.skip("no Enumeration parameter")
    i = c.ready()
    call(i, i.set_integer, [c.intp], [1], names=("fmi2SetInteger", f"'{c.intp}'", "'stepComplete'"))
    return i


@case("state")
def setup_experiment_after_enter(c):
    i = _in_init(c)
    call(i, i.setup, names=("fmi2SetupExperiment", "'initializationMode'"))
    return i


@case("state")
def setup_experiment_after_exit(c):
    i = c.ready()
    call(i, i.setup, names=("fmi2SetupExperiment", "'stepComplete'"))
    return i


@case("state")
def set_output_after_initialization(c):
    i = c.ready()
    call(i, i.set_real, [c.out], [1.0], names=("fmi2SetReal", f"'{c.out}'", "Output", "cannot be set"))
    return i


@case("state")
def set_output_when_instantiated(c):
    i = c.new()
    call(i, i.set_real, [c.out], [1.0], names=("fmi2SetReal", f"'{c.out}'", "'instantiated'"))
    return i


@case("state")
def terminate_when_instantiated(c):
    i = c.new()
    call(i, i.terminate, names=("fmi2Terminate", "'instantiated'"))
    return i


@case("state")
def terminate_in_initialization_mode(c):
    i = _in_init(c)
    call(i, i.terminate, names=("fmi2Terminate", "'initializationMode'"))
    return i


@case("state")
def get_real_when_instantiated(c):
    i = c.new()
    call(i, i.get_real, [c.out], names=("fmi2GetReal", "'instantiated'"))
    return i


@case("state")
def get_real_status_when_instantiated(c):
    i = c.new()
    call(i, c.lib.GetRealStatus, i.c, 2, f64s(0), names=("fmi2GetRealStatus", "'instantiated'"))
    return i


AFTER = {
    "fmi2DoStep": lambda c, i: i.step(c.prof.step, c.prof.step),
    "fmi2SetReal(input)": lambda c, i: i.set_real([c.inp], [0.0]),
    "fmi2SetReal(parameter)": lambda c, i: i.set_real([c.fixed], [1.0]),
    "fmi2SetInteger": lambda c, i: i.set_integer([c.intp or 0], [1]),
    "fmi2SetBoolean": lambda c, i: i.set_boolean([c.boolp or 0], [True]),
    "fmi2EnterInitializationMode": lambda c, i: i.enter(),
    "fmi2ExitInitializationMode": lambda c, i: i.exit(),
    "fmi2SetupExperiment": lambda c, i: i.setup(),
    "fmi2Terminate": lambda c, i: i.terminate(),
}


def _terminated(c):
    i = c.ready()
    assert i.terminate() == OK, i.log_text()
    return i


def _errored(c):
    i = c.ready()
    assert i.get_real([BIG])[0] == ERROR
    return i


for _fname in AFTER:
    def _after_terminate(c, _fname=_fname):
        i = _terminated(c)
        call(i, AFTER[_fname], c, i, names=(_fname.split("(")[0], "'terminated'"))
        return i

    def _after_error(c, _fname=_fname):
        i = _errored(c)
        call(i, AFTER[_fname], c, i, names=(_fname.split("(")[0], "not allowed in state 'error'"))
        return i

    _after_terminate.__name__ = f"{_fname}_after_terminate"
    _after_error.__name__ = f"{_fname}_after_error"
    case("after-terminate")(_after_terminate)
    case("after-error")(_after_error)


def _allowed(c, i):
    """What the standard allows after terminate and in the error state: get, FMU state,
    logging; then reset (checked by the runner)."""
    call(i, i.get_real, [c.out, c.inp], expect=OK)
    st, s = i.get_state()
    assert st == OK, i.log_text()
    st, buf = i.serialize(s)
    assert st == OK and buf
    assert i.free_state(s) == (OK, None)
    call(i, i.set_debug_logging, False, ["logStatusError"], expect=OK)


@case("after-terminate")
def get_state_logging_allowed_after_terminate(c):
    i = _terminated(c)
    _allowed(c, i)
    call(i, c.lib.GetRealStatus, i.c, 2, f64s(0), expect=OK)
    return i


@case("after-error")
def get_state_logging_allowed_after_error(c):
    i = _errored(c)
    _allowed(c, i)
    return i


@case("after-error")
def set_fmu_state_leaves_the_error_state(c):
    """FMI 2.0: after fmi2Error, restart from a state stored before (canGetAndSetFMUstate)."""
    i = c.ready()
    st, s = i.get_state()
    assert st == OK
    assert i.step(99.0, c.prof.step) == ERROR
    call(i, i.set_state, s, expect=OK)
    call(i, i.step, c.prof.step, c.prof.step, expect=OK)
    assert i.free_state(s)[0] == OK
    return i


@case("state", only="VehiclePassenger")
def huge_inputs_discard_then_step_failed(c):
    i = c.ready()
    ins = c.md.names("input", "Real")
    assert i.set_real(ins, [1e308] * len(ins)) == OK
    call(i, i.step, c.prof.step, c.prof.step, expect=DISCARD, names=("fmi2DoStep", "no longer finite"))
    t = f64s(NAN)
    call(i, c.lib.GetRealStatus, i.c, 2, t, expect=OK)
    assert t[0] == c.prof.step  # fmi2LastSuccessfulTime: before the discarded step
    call(i, i.step, 2 * c.prof.step, c.prof.step, names=("fmi2DoStep", "'stepFailed'"))
    return i


@case("state", only="VehiclePassenger")
def terminate_after_discard(c):
    i = c.ready()
    ins = c.md.names("input", "Real")
    assert i.set_real(ins, [1e308] * len(ins)) == OK
    call(i, i.step, c.prof.step, c.prof.step, expect=DISCARD, names=("fmi2DoStep",))
    call(i, i.terminate, expect=OK)
    return i


UNSUPPORTED = {
    "fmi2CancelStep": lambda L, i: L.CancelStep(i.c),
    "fmi2GetStatus": lambda L, i: L.GetStatus(i.c, 0, i32s(0)),
    "fmi2GetIntegerStatus": lambda L, i: L.GetIntegerStatus(i.c, 0, i32s(0)),
    "fmi2GetStringStatus": lambda L, i: L.GetStringStatus(i.c, 1, (C.c_char_p * 1)()),
    "fmi2GetRealStatus": lambda L, i: L.GetRealStatus(i.c, 0, f64s(0)),
    "fmi2GetBooleanStatus": lambda L, i: L.GetBooleanStatus(i.c, 0, i32s(0)),
    "fmi2SetRealInputDerivatives": lambda L, i: L.SetRealInputDerivatives(i.c, u32s(0), 1, i32s(1), f64s(0)),
    "fmi2GetRealOutputDerivatives": lambda L, i: L.GetRealOutputDerivatives(i.c, u32s(0), 1, i32s(1), f64s(0)),
}

for _fname in UNSUPPORTED:
    def _unsupported(c, _fname=_fname):
        i = c.ready()
        call(i, UNSUPPORTED[_fname], c.lib, i, names=(_fname,))
        return i
    _unsupported.__name__ = f"unsupported_{_fname}"
    case("unsupported")(_unsupported)


@case("logging")
def unknown_log_category(c):
    i = c.new()
    call(i, i.set_debug_logging, True, ["logNope"], names=("fmi2SetDebugLogging", "'logNope'"))
    return i


@case("logging")
def null_log_category(c):
    i = c.new()
    call(i, i.set_debug_logging, True, [None], names=("fmi2SetDebugLogging", "category is NULL"))
    return i


@case("logging")
def format_specifiers_are_not_interpreted(c):
    i = c.new()
    evil = "%s%s%n%x%p%%"
    call(i, i.set_debug_logging, True, [evil], names=(f"'{evil}'",))
    return i


# ---------------------------------------------------------------------------------------------
# fmi2Instantiate

def _instantiate_fails(c, needles, **kw):
    i = c.new(**kw)
    assert not i.c, "fmi2Instantiate must return NULL"
    assert_logged(i, 0, ERROR, "fmi2Instantiate", *needles)
    return None


@case("instantiate")
def wrong_guid(c):
    return _instantiate_fails(c, ("GUID '{wrong}' does not match", c.md.guid), guid="{wrong}")


@case("instantiate")
def model_exchange_type(c):
    """fmuType 0 gives a Model Exchange instance (its own cases are test_misuse_me's): it is
    not NULL, logs no error, and refuses the co-simulation function fmi2DoStep."""
    i = c.new_me()
    assert i.c, i.log_text()
    assert not errors(i.log), i.log_text()
    assert i.init() == OK, i.log_text()
    call(i, i.step, 0.0, c.prof.step, names=("fmi2DoStep",))
    i.free()
    return None


@case("instantiate")
def invalid_fmu_type(c):
    return _instantiate_fails(c, ("fmuType 2",), fmu_type=2)


@case("instantiate")
def null_guid(c):
    return _instantiate_fails(c, ("fmuGUID is NULL",), guid=None)


@case("instantiate")
def null_instance_name(c):
    return _instantiate_fails(c, ("instanceName",), name=None)


@case("instantiate")
def empty_instance_name(c):
    return _instantiate_fails(c, ("instanceName",), name="")


@case("instantiate")
def null_callbacks_struct(c):
    assert not c.lib.Instantiate(b"x", 1, c.md.guid.encode(), NULL, NULL, 0, 0)
    return None


@case("instantiate")
def null_logger(c):
    i = c.new(logger=False)
    assert i.c
    assert i.step(0.0, 1.0) == ERROR  # the error goes nowhere, without crashing
    assert i.get_real([BIG])[0] == ERROR
    assert i.log == []
    return i


@case("instantiate")
def null_logger_and_wrong_guid(c):
    i = c.new(logger=False, guid="{wrong}")
    assert not i.c
    return None


@case("instantiate", only="VehiclePassenger")
def null_resource_location_silent_without_debug_logging(c):
    i = c.new(resources=None)
    assert i.c and i.log == []
    return i


BAD_URIS = [None, "", "not a uri", "http://example.com/resources", "file://remote/x",
            "file:///x%2", "file:relative"]


for _k, _uri in enumerate(BAD_URIS):
    def _bad_uri(c, _uri=_uri):
        i = c.new(resources=_uri, logging_on=True)
        assert i.c, i.log_text()
        assert not [r for r in i.log if r.status != OK], i.log_text()
        recs = [r for r in i.log if r.category == "logEvents" and "fmuResourceLocation" in r.message]
        assert recs, f"not logged at debug level: {i.log_text()}"
        if _uri:
            assert _uri in recs[0].message
        assert i.set_debug_logging(False) == OK
        return i
    _bad_uri.__name__ = f"resource_location_{_k}_{(_uri or 'NULL').replace(' ', '_')}"
    case("instantiate", only="VehiclePassenger")(_bad_uri)


@case("instantiate", only="VehiclePassenger")
def nonexistent_resource_directory(c):
    i = c.new(resources="file:///nonexistent/resources", logging_on=True)
    assert i.c and not errors(i.log), i.log_text()
    return i


@case("instantiate")
def same_instance_name_twice(c):
    a, b = c.new(name="twin"), c.new(name="twin")
    assert a.c and b.c and a.c != b.c
    assert short_run(a, c.prof) == c.ref
    return b


# ---------------------------------------------------------------------------------------------
# fmi2DoStep arguments

for _h in [-1e-3, 0.0, -0.0, NAN, INF, -INF]:
    def _bad_h(c, _h=_h):
        i = c.ready()
        call(i, i.step, c.prof.step, _h,
             names=("fmi2DoStep", "communicationStepSize", "must be positive and finite"))
        return i
    _bad_h.__name__ = f"step_size_{_h!r}".replace("-", "minus_").replace(".", "_")
    case("doStep")(_bad_h)


for _t in [NAN, INF, -INF]:
    def _bad_t(c, _t=_t):
        i = c.ready()
        call(i, i.step, _t, c.prof.step, names=("fmi2DoStep", "currentCommunicationPoint"))
        return i
    _bad_t.__name__ = f"communication_point_{_t!r}".replace("-", "minus_")
    case("doStep")(_bad_t)


@case("doStep")
def communication_point_skips_time(c):
    i = c.ready()
    h = c.prof.step
    call(i, i.step, 3 * h, h, names=("fmi2DoStep", "does not continue", "skip nor repeat"))
    return i


@case("doStep")
def communication_point_repeats_time(c):
    i = c.ready()
    call(i, i.step, 0.0, c.prof.step, names=("fmi2DoStep", "currentCommunicationPoint 0", "does not continue"))
    return i


@case("doStep")
def communication_point_goes_back(c):
    i = c.ready()
    call(i, i.step, -1.0, c.prof.step, names=("fmi2DoStep", "does not continue"))
    return i


@case("doStep")
def accumulated_round_off_is_accepted(c):
    i = c.ready()
    t = c.prof.step
    for _ in range(50):
        call(i, i.step, t, c.prof.step, expect=OK)
        t += c.prof.step  # floating-point sum, not k*h
    return i


@case("doStep")
def step_past_stop_time(c):
    i = c.new()
    h = c.prof.step
    assert i.setup(stop=5 * h) == OK and i.enter() == OK and i.exit() == OK
    for k in range(5):
        assert i.step(k * h, h) == OK, i.log_text()
    call(i, i.step, 5 * h, h, names=("fmi2DoStep", "stopTime"))
    return i


@case("doStep")
def setup_experiment_bad_times(c):
    i = c.new()
    call(i, i.setup, 1.0, 0.5, names=("fmi2SetupExperiment", "stopTime 0.5"))
    assert i.reset() == OK
    call(i, i.setup, NAN, names=("fmi2SetupExperiment", "startTime NaN"))
    assert i.reset() == OK
    call(i, i.setup, 0.0, None, -1e-6, names=("fmi2SetupExperiment", "tolerance"))
    return i


# ---------------------------------------------------------------------------------------------
# Non-finite values

@case("non-finite")
def nan_input(c):
    i = c.ready()
    call(i, i.set_real, [c.inp], [NAN], names=("fmi2SetReal", f"'{c.inp}'", "NaN", "not finite"))
    return i


@case("non-finite")
def inf_input(c):
    i = c.ready()
    name = c.md.names("input", "Real")[-1]
    call(i, i.set_real, [name], [INF], names=("fmi2SetReal", f"'{name}'", "inf", "not finite"))
    return i


@case("non-finite")
def minus_inf_input_after_valid_ones(c):
    i = c.ready()
    ins = c.md.names("input", "Real")
    call(i, i.set_real, ins, [0.0] * (len(ins) - 1) + [-INF], names=(f"'{ins[-1]}'", "-inf"))
    return i


@case("non-finite")
def nan_input_in_initialization_mode(c):
    i = _in_init(c)
    call(i, i.set_real, [c.inp], [NAN], names=("fmi2SetReal", f"'{c.inp}'", "not finite"))
    return i


@case("non-finite")
def nan_parameter(c):
    i = c.new()
    call(i, i.set_real, [c.fixed], [NAN], names=("fmi2SetReal", f"'{c.fixed}'", "not finite"))
    return i


@case("non-finite", only="VehiclePassenger")
def nan_seat_position(c):
    # A non-finite real never reaches the model: fmi2SetReal rejects it (the same check as
    # exitInitializationMode's, which sees it through a crafted FMU state, see fmu-state).
    i = _in_init(c)
    call(i, i.set_real, ["seat1.px"], [NAN], names=("fmi2SetReal", "'seat1.px'", "not finite"))
    return i


@case("non-finite", only="VehiclePassenger")
def rk4_step_zero(c):
    i = c.new()
    call(i, i.set_real, ["rk4_step"], [0.0], names=("fmi2SetReal", "'rk4_step'", "must lie in [1e-9, 1]"))
    return i


@case("non-finite", only="VehiclePassenger")
def rk4_step_negative(c):
    i = c.new()
    call(i, i.set_real, ["rk4_step"], [-1e-3], names=("fmi2SetReal", "'rk4_step'", "must lie in [1e-9, 1]"))
    return i


for _m in ["zero", "n+1", "minus1"]:
    def _bad_enum(c, _m=_m):
        if not c.intp or c.md.variables[c.intp].type != "Enumeration":
            pytest.skip("no enumeration parameter")
        n = c.md.enum_items[c.md.variables[c.intp].declared_type]
        m = {"zero": 0, "n+1": n + 1, "minus1": -1}[_m]
        i = c.new()
        call(i, i.set_integer, [c.intp], [m],
             names=("fmi2SetInteger", f"value {m}", f"'{c.intp}'", f"1..={n}"))
        return i
    _bad_enum.__name__ = f"enumeration_out_of_range_{_m}"
    case("non-finite")(_bad_enum)


# ---------------------------------------------------------------------------------------------
# Physically invalid parameters: accepted by fmi2SetReal, rejected at exitInitializationMode
# with the parameter's name.

for _name, _value in PLANT.invalid_params:
    def _invalid(c, _name=_name, _value=_value):
        i = _in_init(c)
        assert i.set_real([_name], [_value]) == OK, i.log_text()
        call(i, i.exit, names=("fmi2ExitInitializationMode", f"parameter {_name} =", "must be"))
        return i
    _invalid.__name__ = f"invalid_{_name}_{_value}".replace(".", "_").replace("-", "minus")
    case("invalid-param", only="VehiclePassenger")(_invalid)


@case("invalid-param", only="VehiclePassenger")
def invalid_parameter_set_before_enter(c):
    i = c.new()
    assert i.set_real(["Mb"], [-1.0]) == OK
    assert i.setup() == OK and i.enter() == OK
    call(i, i.exit, names=("fmi2ExitInitializationMode", "Mb"))
    return i


# ---------------------------------------------------------------------------------------------
# FMU state (de)serialization

def _valid_buffer(c, steps=3):
    i = c.ready()
    for k in range(1, steps):
        assert i.step(k * c.prof.step, c.prof.step) == OK
    st, s = i.get_state()
    assert st == OK
    st, buf = i.serialize(s)
    assert st == OK
    assert i.free_state(s)[0] == OK
    return i, buf


def _rejects(c, buf, *needles):
    i = c.ready()
    m = i.mark()
    st, s = i.deserialize(buf)
    assert st == ERROR, i.log_text()
    assert s is None, "a rejected buffer must not create an FMUstate"
    assert_logged(i, m, ERROR, "fmi2DeSerializeFMUstate", *needles)
    return i


for _cut in ["empty", 1, 8, 12, 30, "half", "minus8", "minus1"]:
    def _truncated(c, _cut=_cut):
        _, buf = _valid_buffer(c)
        n = {"empty": 0, "half": len(buf) // 2, "minus8": len(buf) - 8,
             "minus1": len(buf) - 1}.get(_cut, _cut)
        i = _rejects(c, buf[:n] if n else b"\0")
        if n == 0:
            m = i.mark()
            assert i.reset() == OK
            st, _ = i.deserialize(b"", 0)
            assert st == ERROR and errors(i.since(m))
        msg = errors(i.log)[-1].message
        assert any(w in msg for w in ("bad magic", "checksum", "truncated")), msg
        return i
    _truncated.__name__ = f"truncated_{_cut}"
    case("fmu-state")(_truncated)


for _seed in range(3):
    def _random(c, _seed=_seed):
        rnd = random.Random(_seed)
        return _rejects(c, bytes(rnd.randrange(256) for _ in range(rnd.randrange(1, 4000))),
                        "bad magic")
    _random.__name__ = f"random_bytes_{_seed}"
    case("fmu-state")(_random)


@case("fmu-state")
def random_bytes_with_magic(c):
    rnd = random.Random(7)
    return _rejects(c, b"FMI2CSst" + bytes(rnd.randrange(256) for _ in range(1500)), "checksum")


@case("fmu-state")
def one_flipped_bit(c):
    _, buf = _valid_buffer(c)
    b = bytearray(buf)
    b[len(b) // 2] ^= 0x10
    return _rejects(c, bytes(b), "checksum mismatch")


def _crafted(c, **changes):
    _, buf = _valid_buffer(c)
    h = fmi2.parse_state(buf)
    for k, v in changes.items():
        setattr(h, k, v)
    return fmi2.build_state(h)


@case("fmu-state")
def other_fmu_identifier(c):
    other = "HinfController" if c.prof is PLANT else "VehiclePassenger"
    return _rejects(c, _crafted(c, model_identifier=other), f"belongs to FMU '{other}'",
                    f"not '{c.md.model_identifier}'")


@case("fmu-state")
def other_guid(c):
    return _rejects(c, _crafted(c, guid="{00000000-0000-0000-0000-000000000000}"),
                    "another version", "{00000000-0000-0000-0000-000000000000}")


@case("fmu-state")
def other_format_version(c):
    _, buf = _valid_buffer(c)
    fmt = fmi2.parse_state(buf).fmt + 1
    return _rejects(c, _crafted(c, fmt=fmt), f"format {fmt}")


@case("fmu-state")
def other_model_state_version(c):
    return _rejects(c, _crafted(c, model_version=99), "version 99")


@case("fmu-state")
def invalid_machine_state(c):
    return _rejects(c, _crafted(c, machine_state=42), "invalid machine state")


@case("fmu-state")
def fatal_machine_state(c):
    # A state can only be saved in a non-fatal state; a buffer claiming 'fatal' must not put
    # the instance where not even fmi2Reset works.
    return _rejects(c, _crafted(c, machine_state=6), "machine state")


@case("fmu-state")
def non_finite_time(c):
    return _rejects(c, _crafted(c, time=NAN), "time")


@case("fmu-state")
def trailing_bytes_in_payload(c):
    _, buf = _valid_buffer(c)
    h = fmi2.parse_state(buf)
    return _rejects(c, _crafted(c, payload=h.payload + b"\0\0\0"), "trailing bytes")


@case("fmu-state")
def truncated_payload_with_valid_checksum(c):
    _, buf = _valid_buffer(c)
    h = fmi2.parse_state(buf)
    i = _rejects(c, _crafted(c, payload=h.payload[:len(h.payload) // 2]))
    return i


@case("fmu-state", only="VehiclePassenger")
def payload_with_invalid_method(c):
    _, buf = _valid_buffer(c)
    h = fmi2.parse_state(buf)
    p = bytearray(h.payload)
    n_reals = int.from_bytes(p[:8], "little")
    off = 8 + 8 * n_reals + 4  # reals, 4 occupied flags, then the u32 method
    p[off:off + 4] = (7).to_bytes(4, "little")
    return _rejects(c, _crafted(c, payload=bytes(p)), "invalid method 7")


@case("fmu-state", only="VehiclePassenger")
def crafted_nan_seat_position_rejected_at_exit(c):
    # A state saved when instantiated, with seat1.px = NaN written into it: SetFMUstate takes it
    # (the plant is not built yet), exitInitializationMode must reject it by name.
    i = c.new()
    st, s = i.get_state()
    st, buf = i.serialize(s)
    i.free_state(s)
    h = fmi2.parse_state(buf)
    reals = [v for v in c.md.names("parameter", "Real") if v != "rk4_step"]
    k = reals.index("seat1.px")
    p = bytearray(h.payload)
    p[8 + 8 * k:16 + 8 * k] = (b"\x00\x00\x00\x00\x00\x00\xf8\x7f")  # NaN
    h.payload = bytes(p)
    st, s = i.deserialize(fmi2.build_state(h))
    assert st == OK, i.log_text()
    call(i, i.set_state, s, expect=OK)
    assert i.free_state(s)[0] == OK
    assert i.setup() == OK and i.enter() == OK
    call(i, i.exit, names=("fmi2ExitInitializationMode", "seat1.px", "must be finite"))
    return i


@case("fmu-state")
def serialize_into_too_small_buffer(c):
    i = c.ready()
    st, s = i.get_state()
    n = C.c_size_t()
    assert c.lib.SerializedFMUstateSize(i.c, s, C.byref(n)) == OK
    buf = C.create_string_buffer(n.value)
    call(i, c.lib.SerializeFMUstate, i.c, s, buf, n.value - 1,
         names=("fmi2SerializeFMUstate", f"{n.value - 1} bytes is too small"))
    assert i.free_state(s)[0] == OK
    return i


@case("fmu-state")
def state_round_trip_reproduces_the_run(c):
    i = c.new()
    assert i.init() == OK
    st, s = i.get_state()
    st, buf = i.serialize(s)
    assert i.free_state(s)[0] == OK
    j = c.new()
    st, s2 = j.deserialize(buf)
    assert st == OK and s2
    assert j.set_state(s2) == OK
    assert j.free_state(s2)[0] == OK
    # j is now initialized like i: step both with the same inputs
    names = list(c.prof.inputs)
    for k in range(20):
        v = [harness.input_value(c.prof, n, k) for n in names]
        for x in (i, j):
            assert x.set_real(names, v) == OK and x.step(k * c.prof.step, c.prof.step) == OK
    outs = c.md.names("output", "Real")
    assert i.get_real(outs) == j.get_real(outs)
    return j


@pytest.mark.parametrize("other", [p for p in PROFILES], ids=[p.name for p in PROFILES])
def test_state_of_another_fmu_is_rejected(ctx, other, tmp_path):
    """A real serialized state of the other FMU (needs both FMUs)."""
    if other.name == ctx.prof.name:
        pytest.skip("same FMU")
    if not other.exists():
        pytest.skip(f"{other.path} is not built yet")
    ofmu = fmi2.FMU(other.path, tmp_path / "other")
    o = ofmu.instantiate()
    st, s = o.get_state()
    st, buf = o.serialize(s)
    o.free_state(s)
    o.free()
    i = _rejects(ctx, buf, f"belongs to FMU '{ofmu.md.model_identifier}'")
    recovers(ctx, i)


# ---------------------------------------------------------------------------------------------
# Known issue (not in the layer): rk4 sub-steps are unbounded. Run in a subprocess so that a
# hang costs a bounded time.

HANG = """
import sys; sys.path.insert(0, {misuse!r})
import fmi2
f = fmi2.FMU({path!r})
i = f.instantiate()
assert i.setup() == 0 and i.enter() == 0
assert i.set_integer(["method"], [2]) == 0
s = i.set_real(["rk4_step"], [1e-300])
if s == 0:
    s = i.exit()
if s == 0:
    s = i.step(0.0, 1e-3)
print("status", s)
"""


def test_tiny_rk4_step_does_not_hang(ctx):
    """rk4_step = 1e-300 is rejected (it would ask for ~1e297 sub-steps per doStep)."""
    if ctx.prof is not PLANT:
        pytest.skip("plant only")
    code = HANG.format(misuse=str(pathlib.Path(fmi2.__file__).parent), path=str(ctx.prof.path))
    try:
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=3)
    except subprocess.TimeoutExpired:
        pytest.fail("fmi2DoStep with rk4_step=1e-300 did not return within 3 s")
    assert "status 3" in r.stdout, r.stdout + r.stderr


# ---------------------------------------------------------------------------------------------
# Controller-specific cases (skipped until dist/HinfController.fmu exists)

@pytest.fixture
def controller(tmp_path):
    if not CONTROLLER.exists():
        pytest.skip(f"{CONTROLLER.path} is not built yet")
    fmu = fmi2.FMU(CONTROLLER.path, tmp_path / "ctrl")
    harness.refine(CONTROLLER, fmu.md)
    yield fmu
    fmu.cleanup()


def _controller_fails_without_good_resources(fmu, uri):
    i = fmu.instantiate(resources=uri)
    if not i.c:
        assert_logged(i, 0, ERROR, "fmi2Instantiate")
        return i, "instantiate"
    st = i.init()
    assert st == ERROR, f"expected fmi2Error, got {st}: {i.log_text()}"
    assert errors(i.log), i.log_text()
    return i, "init"


def test_controller_missing_resource_file(controller, tmp_path):
    empty = tmp_path / "empty-resources"
    empty.mkdir()
    i, where = _controller_fails_without_good_resources(controller, empty.as_uri())
    msg = errors(i.log)[-1].message
    assert str(empty) in msg or ".json" in msg, msg
    i.free()


def test_controller_corrupt_resource_file(controller, tmp_path):
    bad = tmp_path / "bad-resources"
    src = controller.dir / "resources"
    bad.mkdir()
    for f in src.iterdir():
        (bad / f.name).write_text('{"controllers": [ this is not json')
    i, where = _controller_fails_without_good_resources(controller, bad.as_uri())
    msg = errors(i.log)[-1].message
    assert "json" in msg.lower() or any(f.name in msg for f in src.iterdir()), msg
    i.free()


def test_controller_step_not_a_multiple_of_sample_period(controller):
    """A step of 1.5 sample periods is done (the instants inside it sampled) with one warning
    naming the sample_period to set; a step shorter than the period and a rounding residual are
    fmi2OK."""
    i = controller.instantiate()
    assert i.init() == OK, i.log_text()
    h = CONTROLLER.step
    m = i.mark()
    st = i.step(0.0, 1.5 * h)
    assert st == WARNING, i.log_text()
    assert_logged(i, m, WARNING, "sample_period = ")
    assert i.step(1.5 * h, 1.5 * h) == OK, i.log_text()
    assert i.step(3 * h, 0.3 * h) == OK and i.step(3.3 * h, 1e-13) == OK, i.log_text()
    assert i.reset() == OK
    assert i.init() == OK and i.step(0.0, h) == OK, i.log_text()
    i.free()


# ---------------------------------------------------------------------------------------------
# Threads: 8 instances on 8 threads (ctypes releases the GIL during foreign calls) give
# bit-identical results to the same runs done serially.

N_THREADS, N_STEPS = 8, 1500
# The shipped Passenger controller is open-loop unstable (an unstable pair with |z| = 1.024;
# the closed loop is stable): driven open loop its forces pass 1e6 N after ~360 samples (one
# fmi2Warning: not in its loop) and overflow after ~1100 (fmi2Discard). The controller's threads
# run stays below both.
N_STEPS_CONTROLLER = 300


def _trajectory(inst, prof, phase):
    assert inst.init() == OK
    names = list(prof.inputs)
    outs = inst.md.names("output", "Real")
    ys = []
    for k in range(N_STEPS if prof is PLANT else N_STEPS_CONTROLLER):
        assert inst.set_real(names, [harness.input_value(prof, n, k + 37 * phase) for n in names]) == OK
        assert inst.step(k * prof.step, prof.step) == OK
        s, y = inst.get_real(outs)
        assert s == OK
        ys.append(y)
    assert inst.terminate() == OK
    return ys


def test_threads_bit_identical_to_serial(ctx):
    serial = []
    for p in range(N_THREADS):
        i = ctx.new()
        serial.append(_trajectory(i, ctx.prof, p))
        i.free()
    insts = [ctx.new(name=f"thread{p}") for p in range(N_THREADS)]
    results = [None] * N_THREADS
    failures = []
    barrier = threading.Barrier(N_THREADS)

    def work(p):
        try:
            barrier.wait()
            results[p] = _trajectory(insts[p], ctx.prof, p)
        except BaseException as e:  # noqa: BLE001 - reported below
            failures.append((p, repr(e)))

    threads = [threading.Thread(target=work, args=(p,)) for p in range(N_THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not failures, failures
    for p in range(N_THREADS):
        assert results[p] == serial[p], f"thread {p} differs from its serial run"
        assert not errors(insts[p].log), insts[p].log_text()
    # different phases give different runs (the comparison is not trivial)
    assert serial[0] != serial[1]
    for i in insts:
        i.free()


@pytest.mark.parametrize("name,value,needle", [
    ("sample_period", 0.0, "sample_period must be > 0"),
    ("sample_period", -1e-3, "sample_period must be > 0"),
    ("force_limit", -1.0, "force_limit must be >= 0"),
])
def test_controller_invalid_parameters(controller, name, value, needle):
    i = controller.instantiate()
    assert i.setup() == OK and i.enter() == OK, i.log_text()
    m = i.mark()
    assert i.set_real([name], [value]) == ERROR
    assert_logged(i, m, ERROR, "fmi2SetReal", f"'{name}'", needle)
    assert i.reset() == OK
    assert i.init() == OK and i.step(0.0, CONTROLLER.step) == OK, i.log_text()
    i.free()


def test_controller_null_resource_location(controller):
    i, where = _controller_fails_without_good_resources(controller, None)
    assert "fmuResourceLocation" in errors(i.log)[-1].message, i.log_text()
    i.free()


@case("unknown-vr", only="VehiclePassenger")
def directional_derivative_of_a_parameter_names_both_variables(c):
    # Regression (fmi-cs): the model's reason was logged without the variables' names.
    i = c.ready()
    call(i, c.lib.GetDirectionalDerivative, i.c, u32s(c.md.vr(c.fixed)), 1, u32s(c.md.vr(c.inp)),
         1, f64s(1.0), f64s(0.0),
         names=("fmi2GetDirectionalDerivative", f"d '{c.fixed}' / d '{c.inp}'"))
    return i


@case("unknown-vr", only="VehiclePassenger")
def directional_derivative_with_respect_to_a_parameter(c):
    i = c.ready()
    call(i, c.lib.GetDirectionalDerivative, i.c, u32s(c.md.vr(c.out)), 1, u32s(c.md.vr(c.fixed)),
         1, f64s(1.0), f64s(0.0),
         names=("fmi2GetDirectionalDerivative", f"d '{c.out}' / d '{c.fixed}'", "inputs"))
    return i


def test_concurrent_calls_on_one_instance_are_refused_not_raced(ctx):
    """Two threads calling the same instance at once (forbidden by FMI, done by buggy
    importers): each call either runs or gets fmi2Error from the instance lock; no crash, no
    state change by a refused call, the instance keeps working."""
    i = ctx.ready()
    statuses = [[], []]
    barrier = threading.Barrier(2)

    def hammer(k):
        barrier.wait()
        for n in range(3000):
            if k == 0:
                statuses[k].append(i.set_real([ctx.inp], [1e-3 * (n % 7)]))
            else:
                statuses[k].append(i.get_real([ctx.out, ctx.inp])[0])

    ts = [threading.Thread(target=hammer, args=(k,)) for k in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join(timeout=60)
    flat = statuses[0] + statuses[1]
    assert len(flat) == 6000 and set(flat) <= {OK, ERROR}, set(flat)
    assert i.step(ctx.prof.step, ctx.prof.step) == OK, i.log_text()
    recovers(ctx, i)


def test_reentrant_call_from_the_logger_is_refused(ctx):
    """A logger that calls back into the instance it is logging for gets fmi2Error (the
    instance is locked) instead of a deadlock or a data race."""
    lib, md = ctx.lib, ctx.md
    seen = []
    comp = {}

    @fmi2.LOGGER
    def logger(env, name, status, category, fmt, arg):
        c = comp.get("c")
        if c and not seen:
            seen.append((lib.GetReal(c, u32s(md.vr(ctx.out)), 1, f64s(0)), lib.Reset(c)))

    cb = fmi2.CallbackFunctions()
    cb.logger = logger
    res = ctx.fmu.resource_uri.encode()
    c = lib.Instantiate(b"reentrant", 1, md.guid.encode(), res, C.byref(cb), 0, 0)
    assert c
    comp["c"] = c
    assert lib.DoStep(c, 0.0, ctx.prof.step, 1) == ERROR  # logs: the logger calls back
    comp.clear()
    assert seen == [(ERROR, ERROR)]
    assert lib.Reset(c) == OK
    lib.FreeInstance(c)


# ---------------------------------------------------------------------------------------------
# The Model Exchange functions on a co-simulation instance: fmi2Error naming the function.

ME_ON_CS = {
    "fmi2EnterEventMode": lambda c, i: i.enter_event_mode(),
    "fmi2NewDiscreteStates": lambda c, i: i.new_discrete_states(),
    "fmi2EnterContinuousTimeMode": lambda c, i: i.enter_continuous_time_mode(),
    "fmi2CompletedIntegratorStep": lambda c, i: i.completed_integrator_step(),
    "fmi2SetTime": lambda c, i: i.set_time(c.prof.step),
    "fmi2SetContinuousStates": lambda c, i: i.set_continuous_states([0.0] * c.nx),
    "fmi2GetContinuousStates": lambda c, i: i.get_continuous_states(c.nx),
    "fmi2GetDerivatives": lambda c, i: i.get_derivatives(c.nx),
    "fmi2GetNominalsOfContinuousStates": lambda c, i: i.get_nominals(c.nx),
    "fmi2GetEventIndicators": lambda c, i: i.get_event_indicators(0),
}

for _fname in ME_ON_CS:
    def _me_on_cs(c, _fname=_fname):
        i = c.ready()
        call(i, ME_ON_CS[_fname], c, i, names=(_fname,))
        return i
    _me_on_cs.__name__ = f"{_fname}_on_a_co_simulation_instance"
    case("me-on-cs")(_me_on_cs)


# ---------------------------------------------------------------------------------------------
# Model Exchange instances (fmuType 0). Every case returns an ME instance; the runner resets it
# and requires the ME short run of a fresh ME instance (harness.me_short_run), bit for bit.

CASES_ME = []


def me_case(category, only=None):
    def deco(f):
        CASES_ME.append(pytest.param(f, only, id=f"{category}:{f.__name__}"))
        return f
    return deco


def recovers_me(ctx, inst):
    """fmi2Reset brings the ME instance back: an ME short run equals the fresh instance's."""
    m = inst.mark()
    assert inst.reset() == OK, inst.log_text()
    y = me_short_run(inst, ctx.prof)
    assert y == ctx.ref_me, "after fmi2Reset the ME run differs from a fresh ME instance's"
    assert all(math.isfinite(v) for v in y) and any(v != 0 for v in y)
    assert not errors(inst.since(m)), inst.log_text()


@pytest.mark.parametrize("fn,only", CASES_ME)
def test_misuse_me(ctx, fn, only):
    if only and ctx.prof.name != only:
        pytest.skip(f"{only} only")
    inst = fn(ctx)
    if inst is not None:
        recovers_me(ctx, inst)


def test_me_reference_run_is_not_trivial(ctx):
    """The ME short run the recovery is checked against moves (its outputs are not all 0 and,
    for the plant, the states are not)."""
    y = ctx.ref_me
    n_out = len(ctx.md.names("output", "Real"))
    assert all(math.isfinite(v) for v in y)
    assert any(v != 0 for v in y[:n_out])
    if ctx.nx:
        assert any(v != 0 for v in y[n_out:])


#: The states of the FMI 2.0 Model Exchange state machine (section 3.2.3) a case starts from.
ME_STATES = ("instantiated", "initializationMode", "eventMode", "continuousTimeMode",
             "terminated", "error")


def me_in(c, state):
    """A new ME instance brought to `state` by the calls the standard prescribes."""
    i = c.new_me()
    assert i.c, i.log_text()
    if state == "instantiated":
        return i
    assert i.setup() == OK and i.enter() == OK, i.log_text()
    if state == "initializationMode":
        return i
    assert i.exit() == OK, i.log_text()
    if state == "eventMode":
        return i
    s, i.me_info = i.event_iteration()
    assert s == OK, i.log_text()
    assert i.enter_continuous_time_mode() == OK, i.log_text()
    if state == "continuousTimeMode":
        return i
    if state == "terminated":
        assert i.terminate() == OK, i.log_text()
        return i
    assert i.get_real([BIG])[0] == ERROR
    return i


#: Model Exchange functions (valid arguments) and the states that allow them (FMI 2.0
#: section 3.2.3; the masks of the Reference FMUs and fmusdk).
ME_FUNCTIONS = {
    "fmi2EnterEventMode": (lambda c, i: i.enter_event_mode(), {"eventMode", "continuousTimeMode"}),
    "fmi2NewDiscreteStates": (lambda c, i: i.new_discrete_states(), {"eventMode"}),
    "fmi2EnterContinuousTimeMode": (lambda c, i: i.enter_continuous_time_mode(), {"eventMode"}),
    "fmi2CompletedIntegratorStep": (lambda c, i: i.completed_integrator_step(),
                                    {"continuousTimeMode"}),
    "fmi2SetTime": (lambda c, i: i.set_time(0.0), {"eventMode", "continuousTimeMode"}),
    "fmi2SetContinuousStates": (lambda c, i: i.set_continuous_states([0.0] * c.nx),
                                {"continuousTimeMode"}),
    "fmi2GetContinuousStates": (lambda c, i: i.get_continuous_states(c.nx),
                                {"initializationMode", "eventMode", "continuousTimeMode",
                                 "terminated", "error"}),
    "fmi2GetDerivatives": (lambda c, i: i.get_derivatives(c.nx),
                           {"eventMode", "continuousTimeMode", "terminated", "error"}),
    "fmi2GetNominalsOfContinuousStates": (lambda c, i: i.get_nominals(c.nx),
                                          {"instantiated", "eventMode", "continuousTimeMode",
                                           "terminated", "error"}),
    "fmi2GetEventIndicators": (lambda c, i: i.get_event_indicators(0),
                               {"initializationMode", "eventMode", "continuousTimeMode",
                                "terminated", "error"}),
}
#: Common functions in the states of the ME machine where they are forbidden (and fmi2Terminate
#: where it is allowed: from eventMode and continuousTimeMode).
ME_COMMON = {
    "fmi2Terminate": (lambda c, i: i.terminate(), {"eventMode", "continuousTimeMode"}),
    "fmi2EnterInitializationMode": (lambda c, i: i.enter(), None),
    "fmi2ExitInitializationMode": (lambda c, i: i.exit(), None),
    "fmi2SetupExperiment": (lambda c, i: i.setup(), None),
    "fmi2DoStep": (lambda c, i: i.step(0.0, c.prof.step), set()),
}
ME_COMMON_FORBIDDEN = {
    "fmi2EnterInitializationMode": {"initializationMode", "eventMode", "continuousTimeMode"},
    "fmi2ExitInitializationMode": {"instantiated", "eventMode", "continuousTimeMode"},
    "fmi2SetupExperiment": {"initializationMode", "eventMode", "continuousTimeMode"},
}


def _me_state_case(fname, f, state, allowed):
    def _case(c):
        i = me_in(c, state)
        if allowed:
            call(i, f, c, i, expect=OK)
        elif fname == "fmi2DoStep":
            # a co-simulation function: refused whatever the state
            call(i, f, c, i, names=(fname,))
        else:
            call(i, f, c, i, names=(fname, f"'{state}'"))
        return i
    _case.__name__ = f"{fname}_in_{state}_{'allowed' if allowed else 'refused'}"
    return _case


for _fname, (_f, _ok_states) in ME_FUNCTIONS.items():
    for _state in ME_STATES:
        me_case("me-state")(_me_state_case(_fname, _f, _state, _state in _ok_states))
for _fname, (_f, _ok_states) in ME_COMMON.items():
    for _state in ME_STATES:
        if _ok_states is None:
            if _state in ME_COMMON_FORBIDDEN[_fname]:
                me_case("me-state")(_me_state_case(_fname, _f, _state, False))
        else:
            me_case("me-state")(_me_state_case(_fname, _f, _state, _state in _ok_states))


@me_case("me-state")
def exit_initialization_enters_event_mode(c):
    """After fmi2ExitInitializationMode the instance is in eventMode: fmi2NewDiscreteStates
    and fmi2EnterContinuousTimeMode work, fmi2CompletedIntegratorStep (continuousTimeMode only)
    is refused naming 'eventMode'."""
    i = me_in(c, "eventMode")
    st, info = i.new_discrete_states()
    assert st == OK and not info.terminateSimulation, i.log_text()
    call(i, i.completed_integrator_step, names=("fmi2CompletedIntegratorStep", "'eventMode'"))
    assert i.reset() == OK
    i = me_in(c, "eventMode")
    s, _ = i.event_iteration()
    assert s == OK
    call(i, i.enter_continuous_time_mode, expect=OK)
    call(i, i.completed_integrator_step, expect=OK)
    return i


@me_case("me-state")
def event_mode_round_trips(c):
    """continuousTimeMode -> eventMode -> continuousTimeMode many times, and fmi2EnterEventMode
    in eventMode (allowed) keeps it there."""
    i = me_in(c, "continuousTimeMode")
    for _ in range(5):
        call(i, i.enter_event_mode, expect=OK)
        call(i, i.enter_event_mode, expect=OK)
        s, info = i.event_iteration()
        assert s == OK, i.log_text()
        call(i, i.enter_continuous_time_mode, expect=OK)
    return i


# -- NULL arrays and pointers

def _null_case(fname, f, state, needles=("NULL",)):
    def _case(c):
        i = me_in(c, state)
        call(i, f, c, i, names=(fname, *needles))
        return i
    _case.__name__ = f"{fname}_null"
    return _case


ME_NULLS = {
    "fmi2NewDiscreteStates": (lambda c, i: c.lib.NewDiscreteStates(i.c, NULL), "eventMode"),
    "fmi2SetContinuousStates": (lambda c, i: c.lib.SetContinuousStates(i.c, NULL, max(c.nx, 1)),
                                "continuousTimeMode"),
    "fmi2GetContinuousStates": (lambda c, i: c.lib.GetContinuousStates(i.c, NULL, max(c.nx, 1)),
                                "continuousTimeMode"),
    "fmi2GetDerivatives": (lambda c, i: c.lib.GetDerivatives(i.c, NULL, max(c.nx, 1)),
                           "continuousTimeMode"),
    "fmi2GetNominalsOfContinuousStates": (
        lambda c, i: c.lib.GetNominalsOfContinuousStates(i.c, NULL, max(c.nx, 1)),
        "continuousTimeMode"),
    "fmi2GetEventIndicators": (lambda c, i: c.lib.GetEventIndicators(i.c, NULL, 1),
                               "continuousTimeMode"),
}
for _fname, (_f, _state) in ME_NULLS.items():
    me_case("me-null")(_null_case(_fname, _f, _state))


@me_case("me-null")
def completed_integrator_step_null_enter_event_mode(c):
    i = me_in(c, "continuousTimeMode")
    call(i, c.lib.CompletedIntegratorStep, i.c, 1, NULL, C.byref(C.c_int()),
         names=("fmi2CompletedIntegratorStep", "NULL"))
    return i


@me_case("me-null")
def completed_integrator_step_null_terminate_simulation(c):
    i = me_in(c, "continuousTimeMode")
    call(i, c.lib.CompletedIntegratorStep, i.c, 1, C.byref(C.c_int()), NULL,
         names=("fmi2CompletedIntegratorStep", "NULL"))
    return i


@me_case("me-null")
def event_indicators_null_with_ni_zero_is_fine(c):
    i = me_in(c, "continuousTimeMode")
    call(i, c.lib.GetEventIndicators, i.c, NULL, 0, expect=OK)
    call(i, c.lib.GetEventIndicators, i.c, f64s(0.0), 0, expect=OK)
    return i


@me_case("me-null", only="HinfController")
def state_arrays_null_with_nx_zero_are_fine(c):
    """The controller has no continuous states: NULL arrays of length nx = 0 are valid."""
    i = me_in(c, "continuousTimeMode")
    call(i, c.lib.SetContinuousStates, i.c, NULL, 0, expect=OK)
    call(i, c.lib.GetContinuousStates, i.c, NULL, 0, expect=OK)
    call(i, c.lib.GetDerivatives, i.c, NULL, 0, expect=OK)
    call(i, c.lib.GetNominalsOfContinuousStates, i.c, NULL, 0, expect=OK)
    return i


# -- wrong nx / ni

def _wrong_sizes(c):
    return (0, c.nx - 1, c.nx + 1) if c.nx else (1, 62)


ME_SIZED = {
    "fmi2SetContinuousStates": lambda c, i, n: c.lib.SetContinuousStates(i.c, (C.c_double * max(n, 1))(), n),
    "fmi2GetContinuousStates": lambda c, i, n: c.lib.GetContinuousStates(i.c, (C.c_double * max(n, 1))(), n),
    "fmi2GetDerivatives": lambda c, i, n: c.lib.GetDerivatives(i.c, (C.c_double * max(n, 1))(), n),
    "fmi2GetNominalsOfContinuousStates":
        lambda c, i, n: c.lib.GetNominalsOfContinuousStates(i.c, (C.c_double * max(n, 1))(), n),
}

for _fname, _f in ME_SIZED.items():
    def _wrong_nx(c, _fname=_fname, _f=_f):
        for n in _wrong_sizes(c):
            i = me_in(c, "continuousTimeMode")
            call(i, _f, c, i, n, names=(_fname, str(n), str(c.nx)))
        return i
    _wrong_nx.__name__ = f"{_fname}_wrong_nx"
    me_case("me-nx")(_wrong_nx)


@me_case("me-nx")
def event_indicators_with_ni_not_zero(c):
    for n in (1, 3):
        i = me_in(c, "continuousTimeMode")
        call(i, c.lib.GetEventIndicators, i.c, (C.c_double * n)(), n,
             names=("fmi2GetEventIndicators", str(n)))
    return i


# -- non-finite values

for _t in [NAN, INF, -INF]:
    def _bad_time(c, _t=_t):
        i = me_in(c, "continuousTimeMode")
        call(i, i.set_time, _t, names=("fmi2SetTime", "finite"))
        return i
    _bad_time.__name__ = f"set_time_{_t!r}".replace("-", "minus_")
    me_case("me-non-finite")(_bad_time)


for _k, _v in [(5, NAN), (0, INF), (20, -INF)]:
    def _bad_state(c, _k=_k, _v=_v):
        i = me_in(c, "continuousTimeMode")
        x = [0.0] * c.nx
        x[_k] = _v
        call(i, i.set_continuous_states, x,
             names=("fmi2SetContinuousStates", "finite", f"'{c.md.states[_k]}'"))
        return i
    _bad_state.__name__ = f"set_continuous_states_{_v!r}_at_{_k}".replace("-", "minus_")
    me_case("me-non-finite", only="VehiclePassenger")(_bad_state)


# -- fmi2Instantiate with fmuType 0

@me_case("me-instantiate")
def model_exchange_instance_works(c):
    i = c.new_me()
    assert i.c, i.log_text()
    assert not errors(i.log), i.log_text()
    return i


@me_case("me-instantiate")
def model_exchange_wrong_guid(c):
    i = c.new_me(guid="{wrong}")
    assert not i.c, "fmi2Instantiate must return NULL"
    assert_logged(i, 0, ERROR, "fmi2Instantiate", "GUID '{wrong}' does not match", c.md.guid)
    return None


@me_case("me-instantiate")
def model_exchange_and_co_simulation_instances_side_by_side(c):
    """An ME and a CS instance of the same library at once do not disturb each other."""
    cs = c.new(name="side-cs")
    me = c.new_me(name="side-me")
    assert cs.c and me.c
    assert short_run(cs, c.prof) == c.ref
    assert me_short_run(me, c.prof) == c.ref_me
    return me


@me_case("me-instantiate")
def null_logger_model_exchange(c):
    i = c.new_me(logger=False)
    assert i.c
    assert i.enter_event_mode() == ERROR  # in 'instantiated': refused silently, no crash
    assert i.log == []
    return i


# -- FMU state of a Model Exchange instance

def _me_running(c, periods=20):
    """An ME instance in continuousTimeMode after `periods` periods of the ME short run."""
    i = me_in(c, "continuousTimeMode")
    run = MERun(i, c.prof, i.me_info)
    run.advance(0, periods)
    return i, run


@me_case("me-fmu-state")
def me_fmu_state_round_trip(c):
    """fmi2GetFMUstate in continuousTimeMode, 20 more periods, fmi2SetFMUstate, the same 20
    periods again: the same bits; the serialized state set into a fresh ME instance continues
    the same way (ModelExchange canGetAndSetFMUstate)."""
    assert c.md.me_can_get_and_set_state, "the ModelExchange interface does not declare canGetAndSetFMUstate"
    i, run = _me_running(c)
    st, s = i.get_state()
    assert st == OK, i.log_text()
    saved = run.save()
    y1 = run.advance(20, 20)
    call(i, i.set_state, s, expect=OK)
    run.restore(saved)
    y2 = run.advance(20, 20)
    assert y1 == y2, "restoring the ME FMU state does not reproduce the run"
    st, buf = i.serialize(s)
    assert st == OK and buf, i.log_text()
    assert i.free_state(s)[0] == OK
    j = c.new_me()
    st, s2 = j.deserialize(buf)
    assert st == OK and s2, j.log_text()
    call(j, j.set_state, s2, expect=OK)
    assert j.free_state(s2)[0] == OK
    run_j = MERun(j, c.prof, saved[2])
    run_j.restore(saved)
    assert run_j.advance(20, 20) == y1, "a deserialized ME state does not continue the run"
    return j


def _cross_state_rejected(c, src, dst):
    st, s = src.get_state()
    assert st == OK, src.log_text()
    st, buf = src.serialize(s)
    assert st == OK
    src.free_state(s)
    m = dst.mark()
    st, s2 = dst.deserialize(buf)
    if st == OK:
        st = dst.set_state(s2)
        dst.free_state(s2)
    assert st == ERROR, f"a state of the other interface was accepted; log:\n{dst.log_text()}"
    assert_logged(dst, m, ERROR, "FMUstate")
    return dst


@me_case("me-fmu-state")
def co_simulation_state_into_model_exchange_instance(c):
    return _cross_state_rejected(c, c.ready(), me_in(c, "continuousTimeMode"))


@case("me-fmu-state")
def model_exchange_state_into_co_simulation_instance(c):
    return _cross_state_rejected(c, me_in(c, "continuousTimeMode"), c.ready())
