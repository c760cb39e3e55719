"""FMU state (de)serialization misuse through the raw FMI 2.0 ctypes binding
(tests/misuse/fmi2.py), on every FMU of tests/misuse/harness.py's PROFILES: truncated, random,
bit-flipped and crafted buffers (another FMU, GUID, format, a machine state or time that must
not be restored), a real state of the other FMU, a too small serialization buffer, and a
round trip that must reproduce the run. Each case asserts the status and the logged message
and then that fmi2Reset restores a fresh instance's short run bit for bit
(tests/misuse/cases.py). The table of cases is in tests/misuse/README.md.
"""
import ctypes as C
import itertools
import pathlib
import random
import struct
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import cases  # noqa: E402
import fmi2  # noqa: E402
import harness  # noqa: E402
from cases import (assert_logged, call, ERROR, errors, NAN, OK, PLANT, PROFILES,  # noqa: E402
                   recovers)
from cases import ctx  # noqa: E402,F401 (fixtures)


CASES = []
case = cases.registry(CASES)


@pytest.mark.parametrize("fn,only", CASES)
def test_misuse(ctx, fn, only):
    cases.run(ctx, fn, only)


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


def _payload_offset(c, name):
    """Where the value of variable `name` starts in the model payload of a state: the block
    the derived `Variables::save` writes first (an f64, i32 or one byte per variable, in
    value-reference order), in which the plant's computed outputs (its continuous Real
    outputs), its states and their derivatives (locals) take no bytes."""
    size = {"Real": 8, "Integer": 4, "Enumeration": 4, "Boolean": 1}
    plant = c.md.model_identifier == "VehiclePassenger"

    def saved(v):
        computed = plant and (v.causality == "local" or (
            v.causality == "output" and v.type == "Real" and v.variability == "continuous"))
        return 0 if computed else size[v.type]

    ordered = sorted(c.md.variables.values(), key=lambda v: v.vr)
    return sum(saved(v) for v in itertools.takewhile(lambda v: v.name != name, ordered))


def _patched_state(c, buf, name, value: bytes):
    h = fmi2.parse_state(buf)
    p = bytearray(h.payload)
    off = _payload_offset(c, name)
    p[off:off + len(value)] = value
    h.payload = bytes(p)
    return fmi2.build_state(h)


@case("fmu-state")
def payload_with_invalid_enumeration(c):
    # the check of fmi2SetInteger, with its message
    _, buf = _valid_buffer(c)
    name = c.md.names("parameter", "Enumeration")[0]
    n = c.md.enum_items[c.md.variables[name].declared_type]
    return _rejects(c, _patched_state(c, buf, name, (n + 1).to_bytes(4, "little")),
                    f"value {n + 1} for enumeration '{name}' is not in 1..={n}")


@case("fmu-state")
def payload_with_a_parameter_out_of_range(c):
    # the derived setter's check, named as fmi2SetReal names it
    _, buf = _valid_buffer(c)
    name, needle = (("rk4_step", "must lie in [1e-9, 1]") if c.prof is PLANT
                    else ("sample_period", "must be > 0"))
    return _rejects(c, _patched_state(c, buf, name, struct.pack("<d", -1.0)),
                    f"'{name}'", needle, "got -1")


@case("fmu-state", only="VehiclePassenger")
def crafted_nan_seat_position_refused(c):
    # A state saved when instantiated, with seat1.px = NaN written into it: refused with the
    # message of fmi2SetReal, before exitInitializationMode could see it.
    i = c.new()
    st, s = i.get_state()
    st, buf = i.serialize(s)
    i.free_state(s)
    return _rejects(c, _patched_state(c, buf, "seat1.px", struct.pack("<d", NAN)),
                    "value NaN for 'seat1.px' is not finite")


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
