"""FMU state (de)serialization misuse through the raw FMI 2.0 ctypes binding
(tests/misuse/fmi2.py), on every FMU of tests/misuse/harness.py's PROFILES: truncated, random,
bit-flipped and crafted buffers (another FMU, GUID, format, a machine state or time that must
not be restored), a real state of the other FMU, a too small serialization buffer, and a
round trip that must reproduce the run. Each case asserts the status and the logged message
and then that fmi2Reset restores a fresh instance's short run bit for bit
(tests/misuse/cases.py). The table of cases is in tests/misuse/README.md.
"""
import ctypes as C
import pathlib
import random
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
