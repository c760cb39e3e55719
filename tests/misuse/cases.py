"""The pytest side of the FMI 2.0 misuse tests (tests/python/test_misuse_*.py), in one place:
the FMU under test (`Ctx`, the module-scoped `ctx` fixture over harness.PROFILES, the
controller's `controller` fixture), the check every case ends with (`recovers`: fmi2Reset and
a fresh instance's short run bit for bit; `recovers_me` for Model Exchange instances), `call`
(status and logged message of one call), the case registries and their runners (`registry`,
`run`, `run_me`), and small ctypes helpers.

A test module registers its cases with ``case = cases.registry(CASES)`` and runs them with one
parametrized test that calls `run` (co-simulation) or `run_me` (Model Exchange); a case takes
the `Ctx` and returns the instance to check (or None)."""
import ctypes as C
import math
import pathlib

import pytest

import fmi2
import harness
from fmi2 import DISCARD, ERROR, OK  # noqa: F401 (re-exported for the test modules)
from harness import (CONTROLLER, PLANT, PROFILES, MERun, assert_logged, errors,  # noqa: F401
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


def registry(cases):
    """A decorator ``case(category, only=None)`` that appends a case to the list ``cases`` as a
    pytest parameter with the id ``category:name`` (``only``: the one profile it applies to)."""
    def case(category, only=None):
        def deco(f):
            cases.append(pytest.param(f, only, id=f"{category}:{f.__name__}"))
            return f
        return deco
    return case


def run(ctx, fn, only):
    """Runs a co-simulation case and checks the instance it returns with `recovers`."""
    if only and ctx.prof.name != only:
        pytest.skip(f"{only} only")
    inst = fn(ctx)
    if inst is not None:
        recovers(ctx, inst)


def recovers_me(ctx, inst):
    """fmi2Reset brings the ME instance back: an ME short run equals the fresh instance's."""
    m = inst.mark()
    assert inst.reset() == OK, inst.log_text()
    y = me_short_run(inst, ctx.prof)
    assert y == ctx.ref_me, "after fmi2Reset the ME run differs from a fresh ME instance's"
    assert all(math.isfinite(v) for v in y) and any(v != 0 for v in y)
    assert not errors(inst.since(m)), inst.log_text()


def run_me(ctx, fn, only):
    """Runs a Model Exchange case and checks the ME instance it returns with `recovers_me`."""
    if only and ctx.prof.name != only:
        pytest.skip(f"{only} only")
    inst = fn(ctx)
    if inst is not None:
        recovers_me(ctx, inst)


P = C.POINTER
NULL = None


def u32s(*v):
    return (C.c_uint32 * len(v))(*v)


def f64s(*v):
    return (C.c_double * len(v))(*v)


def i32s(*v):
    return (C.c_int * len(v))(*v)


#: A value reference no FMU has.
BIG = 999_999


def in_init(c):
    """A new instance in initializationMode."""
    i = c.new()
    assert i.setup() == OK and i.enter() == OK, i.log_text()
    return i


@pytest.fixture
def controller(tmp_path):
    if not CONTROLLER.exists():
        pytest.skip(f"{CONTROLLER.path} is not built yet")
    fmu = fmi2.FMU(CONTROLLER.path, tmp_path / "ctrl")
    harness.refine(CONTROLLER, fmu.md)
    yield fmu
    fmu.cleanup()
