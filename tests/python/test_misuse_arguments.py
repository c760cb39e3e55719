"""NULL pointers and bad arguments through the raw FMI 2.0 ctypes binding (tests/misuse/fmi2.py),
on every FMU of tests/misuse/harness.py's PROFILES: a NULL component, NULL arrays with a
nonzero length, log categories, fmi2DoStep's and fmi2SetupExperiment's times, non-finite and
out-of-range values, physically invalid parameters, the rk4 sub-step bound, the controller's
sample period and parameter checks. Each case asserts the status and the logged message and
then that fmi2Reset restores a fresh instance's short run bit for bit (tests/misuse/cases.py).
The table of cases is in tests/misuse/README.md.
"""
import ctypes as C
import pathlib
import subprocess
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import cases  # noqa: E402
import fmi2  # noqa: E402
from cases import (assert_logged, call, CONTROLLER, ERROR, f64s, i32s, in_init, INF,  # noqa: E402
                   NAN, NULL, OK, PLANT, recovers, u32s)
from fmi2 import WARNING  # noqa: E402
from cases import controller, ctx  # noqa: E402,F401 (fixtures)


CASES = []
case = cases.registry(CASES)


@pytest.mark.parametrize("fn,only", CASES)
def test_misuse(ctx, fn, only):
    cases.run(ctx, fn, only)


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
    i = in_init(c)
    call(i, i.set_real, [c.inp], [NAN], names=("fmi2SetReal", f"'{c.inp}'", "not finite"))
    return i


@case("non-finite")
def nan_parameter(c):
    i = c.new()
    call(i, i.set_real, [c.fixed], [NAN], names=("fmi2SetReal", f"'{c.fixed}'", "not finite"))
    return i


@case("non-finite", only="VehiclePassenger")
def nan_seat_position(c):
    # A non-finite real never reaches the model: fmi2SetReal rejects it (and the same check
    # refuses it in a crafted FMU state, see fmu-state).
    i = in_init(c)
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
        i = in_init(c)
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
    # The bound tells a hang (1e297 sub-steps: never) from a refusal; it is no speed target.
    # The child process (a Python start, fmi2 import, FMU load) takes about 0.3 s on an idle
    # machine and must not fail on a CI machine whose second core compiles.
    try:
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail("fmi2DoStep with rk4_step=1e-300 did not return within 60 s")
    assert "status 3" in r.stdout, r.stdout + r.stderr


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
