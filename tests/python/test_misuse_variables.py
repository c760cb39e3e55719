"""Value references and types through the raw FMI 2.0 ctypes binding (tests/misuse/fmi2.py), on
every FMU of tests/misuse/harness.py's PROFILES: unknown value references in every get/set
function, the functions of one type called on a variable of another, and the variables of
fmi2GetDirectionalDerivative. Each case asserts the status and a message naming the value
reference or variable and then that fmi2Reset restores a fresh instance's short run bit for bit
(tests/misuse/cases.py). The table of cases is in tests/misuse/README.md.
"""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import cases  # noqa: E402
from cases import (BIG, call, f64s, u32s)  # noqa: E402
from cases import ctx  # noqa: E402,F401 (fixtures)


CASES = []
case = cases.registry(CASES)


@pytest.mark.parametrize("fn,only", CASES)
def test_misuse(ctx, fn, only):
    cases.run(ctx, fn, only)


# ---------------------------------------------------------------------------------------------
# Unknown value references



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
