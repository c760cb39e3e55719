"""Misuse of the FMI 2.0 co-simulation state machine through the raw ctypes binding
(tests/misuse/fmi2.py), on every FMU of tests/misuse/harness.py's PROFILES: calls in states
that forbid them, after fmi2Terminate and after an fmi2Error, the functions our FMUs do not
support, and the Model Exchange functions on a co-simulation instance. Each case asserts the
status and the logged message and then that fmi2Reset restores a fresh instance's short run
bit for bit (tests/misuse/cases.py). The table of cases is in tests/misuse/README.md.
"""
import ctypes as C
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import cases  # noqa: E402
from cases import (BIG, call, DISCARD, ERROR, f64s, i32s, in_init, NAN, OK, u32s)  # noqa: E402
from cases import ctx  # noqa: E402,F401 (fixtures)


CASES = []
case = cases.registry(CASES)


@pytest.mark.parametrize("fn,only", CASES)
def test_misuse(ctx, fn, only):
    cases.run(ctx, fn, only)


# ---------------------------------------------------------------------------------------------
# The FMI 2.0 co-simulation state machine

@case("state")
def do_step_before_initialization(c):
    i = c.new()
    call(i, i.step, 0.0, c.prof.step, names=("fmi2DoStep", "not allowed in state 'instantiated'"))
    return i


@case("state")
def do_step_in_initialization_mode(c):
    i = in_init(c)
    call(i, i.step, 0.0, c.prof.step, names=("fmi2DoStep", "'initializationMode'"))
    return i


@case("state")
def enter_initialization_twice(c):
    i = in_init(c)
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
    i = in_init(c)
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
    i = in_init(c)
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
