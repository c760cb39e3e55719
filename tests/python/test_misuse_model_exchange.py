"""Misuse of the FMI 2.0 Model Exchange interface (fmuType 0) through the raw ctypes binding
(tests/misuse/fmi2.py), on every FMU of tests/misuse/harness.py's PROFILES: every ME function
in every state of the ME state machine, NULL arrays and pointers, wrong nx / ni, non-finite
states and times, fmi2Instantiate with fmuType 0, and FMU states (an ME round trip, and the
state of one interface set into an instance of the other). Every ME case returns an ME
instance that fmi2Reset must bring back to a fresh ME instance's short run
(harness.me_short_run) bit for bit (tests/misuse/cases.py); the one co-simulation case here
(an ME state into a co-simulation instance) is checked like the co-simulation cases. The table
of cases is in tests/misuse/README.md.
"""
import ctypes as C
import math
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import cases  # noqa: E402
from cases import (assert_logged, BIG, call, ERROR, errors, f64s, INF, me_short_run,  # noqa: E402
                   MERun, NAN, NULL, OK, short_run)
from cases import ctx  # noqa: E402,F401 (fixtures)


CASES = []
case = cases.registry(CASES)


@pytest.mark.parametrize("fn,only", CASES)
def test_misuse(ctx, fn, only):
    cases.run(ctx, fn, only)


# ---------------------------------------------------------------------------------------------
# Model Exchange instances (fmuType 0). Every case returns an ME instance; the runner resets it
# and requires the ME short run of a fresh ME instance (harness.me_short_run), bit for bit.

CASES_ME = []
me_case = cases.registry(CASES_ME)


@pytest.mark.parametrize("fn,only", CASES_ME)
def test_misuse_me(ctx, fn, only):
    cases.run_me(ctx, fn, only)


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
