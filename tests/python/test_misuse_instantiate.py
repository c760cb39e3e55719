"""fmi2Instantiate misuse and the resources' locations through the raw FMI 2.0 ctypes binding
(tests/misuse/fmi2.py), on every FMU of tests/misuse/harness.py's PROFILES: wrong or NULL
GUID, fmuType, instance name, callbacks and logger, malformed and unusable
fmuResourceLocation URIs, and the controller without a readable resource file. Each case
asserts the result and the logged message and then that fmi2Reset restores a fresh
instance's short run bit for bit (tests/misuse/cases.py). The table of cases is in
tests/misuse/README.md.
"""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "misuse"))
import cases  # noqa: E402
from cases import (assert_logged, BIG, call, ERROR, errors, NULL, OK, short_run)  # noqa: E402
from cases import controller, ctx  # noqa: E402,F401 (fixtures)


CASES = []
case = cases.registry(CASES)


@pytest.mark.parametrize("fn,only", CASES)
def test_misuse(ctx, fn, only):
    cases.run(ctx, fn, only)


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


def test_controller_null_resource_location(controller):
    i, where = _controller_fails_without_good_resources(controller, None)
    assert "fmuResourceLocation" in errors(i.log)[-1].message, i.log_text()
    i.free()
