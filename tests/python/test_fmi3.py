"""The FMI 3.0 archives dist/fmi3/VehiclePassenger.fmu and dist/fmi3/HinfController.fmu.

They carry the same binaries as the FMI 2.0 archives (one library exports both standards'
functions) and a modelDescription.xml generated from the same variable table. Asserted:

* both validate (`fmpy validate`: the FMI 3.0 XML schema and fmpy's checks), declare
  ModelExchange and CoSimulation, `instantiationToken` = the FMI 2.0 GUID, the binaries in
  the FMI 3.0 platform folder, `design` as an Enumeration, the plant's 62 states;
* the closed loop through fmpy's FMU3Slave (Jacobi, 1 ms) equals the FMI 2.0 loop through
  FMU2Slave bit for bit: the same code runs behind both;
* the plant in Model Exchange through fmpy's CVode equals the FMI 2.0 Model Exchange run bit
  for bit, and the controller's FMI 3.0 Model Exchange events give its FMI 2.0 outputs;
* every FMI 3.0 function that takes an instance refuses NULL; the capabilities the FMUs do not
  have (configuration mode, clocks, step mode, per-element dependencies, output derivatives,
  model partitions) are fmi3Error with a message naming the function, and reset recovers;
* misuse through ctypes (NULL instance, wrong token, calls in the wrong state, unknown value
  references, wrong types, NaN, functions of capabilities the FMUs do not have, event mode in
  co-simulation): fmi3Error with a logged message naming the function, or NULL from the
  instantiation, never a crash; reset recovers (the full state x function matrix of both
  interfaces, from the standard's tables, is test_fmi3_misuse.py);
* FMU state round trip and adjoint = transposed directional derivatives;
* 8 instances on 8 threads give the bits of the same runs done serially.
"""
import ctypes as C
import pathlib
import shutil
import tempfile
import threading
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave

from .conftest import DIST

FMI3 = DIST / "fmi3"
OK, WARNING, DISCARD, ERROR, FATAL = range(5)


@pytest.fixture(scope="module")
def fmu3():
    out = {}
    for name in ["VehiclePassenger", "HinfController"]:
        p = FMI3 / f"{name}.fmu"
        if not p.exists():
            pytest.fail(f"{p} is missing; build it first with: bash scripts/build.sh")
        out[name] = p
    return out


@pytest.mark.parametrize("name", ["VehiclePassenger", "HinfController"])
def test_archive_validates_and_is_fmi3(fmu3, name):
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu3[name])],
                       capture_output=True, text=True)
    assert "No problems found" in r.stdout, r.stdout + r.stderr
    md = read_model_description(str(fmu3[name]))
    md2 = read_model_description(str(DIST / f"{name}.fmu"))
    assert md.fmiVersion == "3.0"
    assert md.guid == md2.guid, "instantiationToken is the FMI 2.0 GUID"
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == name
    with zipfile.ZipFile(fmu3[name]) as z:
        names = z.namelist()
    assert f"binaries/x86_64-linux/{name}.so" in names
    assert not any(n.startswith("binaries/linux64/") for n in names)
    # the same variables, value references and causalities as FMI 2.0, plus `time`
    v2 = {v.name: (v.valueReference, v.causality) for v in md2.modelVariables}
    v3 = {v.name: (v.valueReference, v.causality) for v in md.modelVariables}
    assert v3.pop("time")[1] == "independent"
    assert v3 == v2
    types = {v.name: v.type for v in md.modelVariables}
    if name == "VehiclePassenger":
        assert types["zr1"] == "Float64" and types["method"] == "Enumeration"
        assert types["seat1.occupied"] == "Boolean" and types["wheel1.stroke_stop"] == "Int32"
        assert len(md.derivatives) == 62
    else:
        assert types["design"] == "Enumeration" and types["loop_delay"] == "Int32"
        assert len(md.derivatives) == 0


def _slave(cls, path, name):
    md = read_model_description(str(path))
    d = extract(str(path))
    ident = md.coSimulation.modelIdentifier
    fmu = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=ident, instanceName=name)
    fmu.instantiate()
    return fmu, {v.name: v.valueReference for v in md.modelVariables}, d


def _loop(fmi3, fmu3, steps=2000, design=1):
    """The README's Jacobi loop (1.5 Hz road wave, 1 ms): plant outputs and forces."""
    cls = FMU3Slave if fmi3 else FMU2Slave
    src = fmu3 if fmi3 else {n: DIST / f"{n}.fmu" for n in fmu3}
    plant, p, d1 = _slave(cls, src["VehiclePassenger"], "plant")
    ctl, c, d2 = _slave(cls, src["HinfController"], "controller")
    if fmi3:
        ctl.setInt64([c["design"]], [design])
        for f in (plant, ctl):
            f.enterInitializationMode(startTime=0.0)
            f.exitInitializationMode()
        get, put = (lambda f, v: f.getFloat64(v)), (lambda f, v, x: f.setFloat64(v, x))
    else:
        ctl.setInteger([c["design"]], [design])
        for f in (plant, ctl):
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.exitInitializationMode()
        get, put = (lambda f, v: f.getReal(v)), (lambda f, v, x: f.setReal(v, x))
    zr = [p[f"zr{i}"] for i in range(1, 5)]
    sensors = [p[f"sensor.a{i}"] for i in range(1, 5)]
    forces = [p[f"F{i}"] for i in range(1, 5)]
    out_vr = [p[n] for n in ["head1.az", "a1", "zs1", "cog.az"]]
    rows = []
    for k in range(steps):
        t = k * 1e-3
        y, f = get(plant, sensors), get(ctl, [c[f"F{i}"] for i in range(1, 5)])
        put(plant, zr + forces, [0.01 * np.sin(2 * np.pi * 1.5 * t)] * 4 + list(f))
        put(ctl, [c[f"a{i}"] for i in range(1, 5)], list(y))
        plant.doStep(t, 1e-3)
        ctl.doStep(t, 1e-3)
        rows.append(list(get(plant, out_vr)) + list(f))
    for f in (plant, ctl):
        f.terminate()
        f.freeInstance()
    for d in (d1, d2):
        shutil.rmtree(d, ignore_errors=True)
    return np.array(rows)


@pytest.mark.parametrize("design", [1, 4])
def test_co_simulation_loop_equals_fmi2_bit_for_bit(fmu3, design):
    a = _loop(True, fmu3, 1500, design)
    b = _loop(False, fmu3, 1500, design)
    assert np.max(np.abs(a[:, -4:])) > 10.0, "the controller commands a force"
    assert np.array_equal(a, b), np.max(np.abs(a - b))


def test_plant_model_exchange_equals_fmi2(fmu3):
    sv = {"state.zcg": 0.01, "state.phi": 0.002, "state.passenger1.zh": 0.005,
          "F1": 500.0, "zr2": 0.01, "sensor_sample_period": 0.0}
    outs = ["a1", "cog.az", "head1.az", "zs1", "zt2"]
    kw = dict(fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-8,
              output_interval=1e-3, stop_time=2.0, start_values=sv, output=outs)
    r3 = simulate_fmu(str(fmu3["VehiclePassenger"]), **kw)
    r2 = simulate_fmu(str(DIST / "VehiclePassenger.fmu"), **kw)
    cs = simulate_fmu(str(DIST / "VehiclePassenger.fmu"), fmi_type="CoSimulation",
                      step_size=1e-3, output_interval=1e-3, stop_time=2.0, start_values=sv,
                      output=outs)
    for o in outs:
        assert np.array_equal(r3[o], r2[o]), o
        err = np.max(np.abs(r3[o] - cs[o])) / np.max(np.abs(cs[o]))
        assert err < 1e-6, f"{o}: FMI 3.0 ME vs CS {err:.2e}"


def test_controller_model_exchange_events(fmu3):
    """FMI 3.0 ME: at each event the force computed one sample before (0 at t0), the same
    values as the FMI 2.0 co-simulation outputs one step earlier."""
    path = fmu3["HinfController"]
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(str(path))
    me = FMU3Model(guid=md.guid, unzipDirectory=d, modelIdentifier="HinfController",
                   instanceName="me")
    me.instantiate()
    cs, c2, d2 = _slave(FMU2Slave, DIST / "HinfController.fmu", "cs")
    cs.setupExperiment(startTime=0.0)
    cs.enterInitializationMode()
    cs.exitInitializationMode()
    ys = [[0.3 * np.sin(0.05 * k + i) for i in range(4)] for k in range(60)]
    inputs, outputs = [vr[f"a{i}"] for i in range(1, 5)], [vr[f"F{i}"] for i in range(1, 5)]
    want = []
    for k, y in enumerate(ys):
        cs.setReal(inputs, y)
        cs.doStep(k * 1e-3, 1e-3)
        want.append(cs.getReal(outputs))
    me.enterInitializationMode(startTime=0.0)
    me.setFloat64(inputs, ys[0])
    me.exitInitializationMode()
    for k, y in enumerate(ys):
        if k > 0:
            me.setFloat64(inputs, y)
            me.setTime(k * 1e-3)
            me.enterEventMode()
        need, term, _, _, defined, nxt = me.updateDiscreteStates()
        assert (need, term, defined) == (False, False, True)
        assert abs(nxt - (k + 1) * 1e-3) < 1e-15
        f = me.getFloat64(outputs)
        assert f == (want[k - 1] if k else [0.0] * 4), k
        me.enterContinuousTimeMode()
    assert np.max(np.abs(want)) > 1.0
    me.terminate()
    me.freeInstance()
    cs.terminate()
    cs.freeInstance()
    shutil.rmtree(d, ignore_errors=True)
    shutil.rmtree(d2, ignore_errors=True)


# ---------------------------------------------------------------------------------------------
# misuse through the C API (ctypes, no fmpy checks in between)

LOG_CB = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)


class Lib:
    """The FMI 3.0 functions of an extracted FMU, with a message log."""

    def __init__(self, path):
        self.dir = pathlib.Path(tempfile.mkdtemp())
        with zipfile.ZipFile(path) as z:
            z.extractall(self.dir)
        self.md = read_model_description(str(path))
        self.ident = self.md.coSimulation.modelIdentifier
        self.so = C.CDLL(str(self.dir / "binaries" / "x86_64-linux" / f"{self.ident}.so"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = []
        self.cb = LOG_CB(lambda env, status, cat, msg: self.log.append((status, msg.decode())))
        for f in ["fmi3InstantiateCoSimulation", "fmi3InstantiateModelExchange"]:
            getattr(self.so, f).restype = C.c_void_p
        self.res = str(self.dir / "resources") + "/"

    def f(self, name, *args):
        fn = getattr(self.so, name)
        return fn(*args)

    def cs(self, token=None, event_mode=False, res=True):
        tok = (token or self.md.guid).encode()
        r = self.res.encode() if res else None
        return C.c_void_p(self.so.fmi3InstantiateCoSimulation(
            b"x", tok, r, C.c_bool(False), C.c_bool(False), C.c_bool(event_mode),
            C.c_bool(False), None, C.c_size_t(0), None, self.cb, None))

    def me(self):
        return C.c_void_p(self.so.fmi3InstantiateModelExchange(
            b"x", self.md.guid.encode(), self.res.encode(), C.c_bool(False), C.c_bool(False),
            None, self.cb))

    def init(self, c):
        assert self.f("fmi3EnterInitializationMode", c, C.c_bool(False), C.c_double(0),
                      C.c_double(0), C.c_bool(False), C.c_double(0)) == OK
        assert self.f("fmi3ExitInitializationMode", c) == OK

    def expect_error(self, name, *args):
        n = len(self.log)
        s = self.f(name, *args)
        assert s == ERROR, f"{name}: status {s}"
        assert any(name in m for _, m in self.log[n:]), f"{name}: {self.log[n:]}"

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def u32s(*v):
    return (C.c_uint32 * len(v))(*v)


def f64s(*v):
    return (C.c_double * len(v))(*v)


@pytest.mark.parametrize("name", ["VehiclePassenger", "HinfController"])
def test_misuse(fmu3, name):
    L = Lib(fmu3[name])
    try:
        x = f64s(0.0, 0.0)
        b = (C.c_bool * 2)()
        # NULL instance
        for fn in ["fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset",
                   "fmi3EnterEventMode", "fmi3EnterContinuousTimeMode"]:
            assert L.f(fn, None) == ERROR, fn
        assert L.f("fmi3GetFloat64", None, u32s(0), C.c_size_t(1), x, C.c_size_t(1)) == ERROR
        L.so.fmi3FreeInstance(None)
        # instantiation
        assert not L.cs(token="{nope}").value
        assert any("does not match" in m for _, m in L.log)
        assert not L.cs(event_mode=True).value
        assert any("eventModeUsed" in m for _, m in L.log)
        if name == "HinfController":
            assert not L.cs(res=False).value, "the controller needs its resources"
        sched = L.so.fmi3InstantiateScheduledExecution
        sched.restype = C.c_void_p
        assert not sched(b"x", L.md.guid.encode(), None, False, False, None, L.cb, None, None,
                         None)
        c = L.cs()
        assert c.value
        # wrong state
        L.expect_error("fmi3DoStep", c, C.c_double(0), C.c_double(1e-3), C.c_bool(True),
                       b, b, b, x)
        assert L.f("fmi3Reset", c) == OK
        L.expect_error("fmi3ExitInitializationMode", c)
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        L.expect_error("fmi3EnterEventMode", c)
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        # unknown value reference, wrong types, NaN, nValues
        L.expect_error("fmi3GetFloat64", c, u32s(99999), C.c_size_t(1), x, C.c_size_t(1))
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        enum = L.vr["method" if name == "VehiclePassenger" else "design"]
        i32 = (C.c_int32 * 1)()
        i64 = (C.c_int64 * 1)()
        L.expect_error("fmi3GetInt32", c, u32s(enum), C.c_size_t(1), i32, C.c_size_t(1))
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        assert L.f("fmi3GetInt64", c, u32s(enum), C.c_size_t(1), i64, C.c_size_t(1)) == OK
        assert i64[0] == 1
        L.expect_error("fmi3GetFloat64", c, u32s(enum), C.c_size_t(1), x, C.c_size_t(1))
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        inp = L.vr["F1" if name == "VehiclePassenger" else "a1"]
        L.expect_error("fmi3SetFloat64", c, u32s(inp), C.c_size_t(1), f64s(float("nan")),
                       C.c_size_t(1))
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        L.expect_error("fmi3GetFloat64", c, u32s(inp), C.c_size_t(1), x, C.c_size_t(2))
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        L.expect_error("fmi3GetFloat32", c, u32s(inp), C.c_size_t(1), x, C.c_size_t(1))
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        L.expect_error("fmi3EnterConfigurationMode", c)
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        L.expect_error("fmi3GetFloat64", c, None, C.c_size_t(1), x, C.c_size_t(1))
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        L.expect_error("fmi3DoStep", c, C.c_double(0), C.c_double(1e-3), C.c_bool(True),
                       None, b, b, x)
        # after all of that a correct run, and the independent variable `time`
        assert L.f("fmi3Reset", c) == OK
        L.init(c)
        last = f64s(0.0)
        for k in range(3):
            assert L.f("fmi3DoStep", c, C.c_double(k * 1e-3), C.c_double(1e-3),
                       C.c_bool(True), b, b, b, last) == OK
        assert abs(last[0] - 3e-3) < 1e-15
        t = f64s(0.0)
        assert L.f("fmi3GetFloat64", c, u32s(L.vr["time"]), C.c_size_t(1), t, C.c_size_t(1)) == OK
        assert abs(t[0] - 3e-3) < 1e-15
        # FMU state round trip
        s = C.c_void_p()
        assert L.f("fmi3GetFMUState", c, C.byref(s)) == OK
        size = C.c_size_t()
        assert L.f("fmi3SerializedFMUStateSize", c, s, C.byref(size)) == OK
        buf = (C.c_uint8 * size.value)()
        assert L.f("fmi3SerializeFMUState", c, s, buf, size) == OK
        s2 = C.c_void_p()
        assert L.f("fmi3DeserializeFMUState", c, buf, size, C.byref(s2)) == OK
        assert L.f("fmi3SetFMUState", c, s2) == OK
        buf[len(buf) // 2] ^= 0xFF
        s3 = C.c_void_p()
        L.expect_error("fmi3DeserializeFMUState", c, buf, size, C.byref(s3))
        for st in (s, s2):
            assert L.f("fmi3FreeFMUState", c, C.byref(st)) == OK
        L.so.fmi3FreeInstance(c)
        # Model Exchange: the state machine
        m = L.me()
        assert m.value
        L.expect_error("fmi3EnterEventMode", m)
        assert L.f("fmi3Reset", m) == OK
        L.init(m)
        # in Event Mode (FMI 3.0 section 2.3.5; not after the error below, in Terminated)
        n = C.c_size_t(7)
        assert L.f("fmi3GetNumberOfContinuousStates", m, C.byref(n)) == OK
        assert n.value == len(L.md.derivatives)
        L.expect_error("fmi3SetContinuousStates", m, x, C.c_size_t(0))
        L.expect_error("fmi3DoStep", m, C.c_double(0), C.c_double(1e-3), C.c_bool(True),
                       b, b, b, x)
        L.so.fmi3FreeInstance(m)
    finally:
        L.cleanup()


def test_adjoint_is_the_transposed_directional_derivative(fmu3):
    L = Lib(fmu3["VehiclePassenger"])
    try:
        m = L.me()
        L.init(m)
        unknowns = [L.vr[n] for n in ["der(state.zcg_dot)", "a1", "head1.az"]]
        knowns = [L.vr[n] for n in ["state.zcg", "state.phi", "state.passenger1.zh", "F1"]]
        J = np.zeros((3, 4))
        for j in range(4):
            seed = np.zeros(4)
            seed[j] = 1.0
            out = (C.c_double * 3)()
            assert L.f("fmi3GetDirectionalDerivative", m, u32s(*unknowns), C.c_size_t(3),
                       u32s(*knowns), C.c_size_t(4), f64s(*seed), C.c_size_t(4), out,
                       C.c_size_t(3)) == OK
            J[:, j] = list(out)
        w = np.array([0.3, -1.2, 2.5])
        adj = (C.c_double * 4)()
        assert L.f("fmi3GetAdjointDerivative", m, u32s(*unknowns), C.c_size_t(3),
                   u32s(*knowns), C.c_size_t(4), f64s(*w), C.c_size_t(3), adj,
                   C.c_size_t(4)) == OK
        assert np.allclose(list(adj), J.T @ w, rtol=1e-14, atol=0), (list(adj), J.T @ w)
        assert np.count_nonzero(J) >= 6
        L.so.fmi3FreeInstance(m)
    finally:
        L.cleanup()


def test_threads_give_the_serial_bits(fmu3):
    """8 FMI 3.0 instances stepped on 8 threads give the bits of the same runs done serially.
    The instances are created in the main thread: fmpy's loader changes the process's working
    directory while it loads a library, which is not thread-safe."""
    path = fmu3["VehiclePassenger"]

    def make(k):
        fmu, p, d = _slave(FMU3Slave, path, f"t{k}")
        fmu.enterInitializationMode(startTime=0.0)
        fmu.exitInitializationMode()
        return fmu, p, d

    def run(k, inst, out):
        fmu, p, _ = inst
        rows = []
        for s in range(800):
            fmu.setFloat64([p["zr1"], p["F2"]], [0.01 * np.sin(0.01 * s + k), 100.0 * k])
            fmu.doStep(s * 1e-3, 1e-3)
            rows.append(fmu.getFloat64([p["head1.az"], p["a3"]]))
        out[k] = np.array(rows)

    def done(insts):
        for fmu, _, d in insts:
            fmu.terminate()
            fmu.freeInstance()
            shutil.rmtree(d, ignore_errors=True)

    serial, threaded = {}, {}
    insts = [make(k) for k in range(8)]
    for k in range(8):
        run(k, insts[k], serial)
    done(insts)
    insts = [make(k) for k in range(8)]
    ts = [threading.Thread(target=run, args=(k, insts[k], threaded)) for k in range(8)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    done(insts)
    for k in range(8):
        assert np.array_equal(serial[k], threaded[k]), k
    assert not np.array_equal(serial[0], serial[1])


#: Every FMI 3.0 function that takes an instance, with the number of arguments after it.
INSTANCE_FUNCTIONS = {
    "fmi3SetDebugLogging": 3, "fmi3EnterInitializationMode": 5, "fmi3ExitInitializationMode": 0,
    "fmi3EnterEventMode": 0, "fmi3Terminate": 0, "fmi3Reset": 0,
    **{f"fmi3{d}{t}": 4 for d in ("Get", "Set") for t in (
        "Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64",
        "UInt64", "Boolean", "String")},
    "fmi3GetBinary": 5, "fmi3SetBinary": 5, "fmi3GetClock": 3, "fmi3SetClock": 3,
    "fmi3GetNumberOfVariableDependencies": 2, "fmi3GetVariableDependencies": 6,
    "fmi3GetFMUState": 1, "fmi3SetFMUState": 1, "fmi3FreeFMUState": 1,
    "fmi3SerializedFMUStateSize": 2, "fmi3SerializeFMUState": 3, "fmi3DeserializeFMUState": 3,
    "fmi3GetDirectionalDerivative": 8, "fmi3GetAdjointDerivative": 8,
    "fmi3EnterConfigurationMode": 0, "fmi3ExitConfigurationMode": 0,
    "fmi3GetIntervalDecimal": 4, "fmi3GetIntervalFraction": 5, "fmi3GetShiftDecimal": 3,
    "fmi3GetShiftFraction": 4, "fmi3SetIntervalDecimal": 3, "fmi3SetIntervalFraction": 4,
    "fmi3SetShiftDecimal": 3, "fmi3SetShiftFraction": 4, "fmi3EvaluateDiscreteStates": 0,
    "fmi3UpdateDiscreteStates": 6, "fmi3EnterContinuousTimeMode": 0,
    "fmi3CompletedIntegratorStep": 3, "fmi3SetTime": 1, "fmi3SetContinuousStates": 2,
    "fmi3GetContinuousStateDerivatives": 2, "fmi3GetEventIndicators": 2,
    "fmi3GetContinuousStates": 2, "fmi3GetNominalsOfContinuousStates": 2,
    "fmi3GetNumberOfEventIndicators": 1, "fmi3GetNumberOfContinuousStates": 1,
    "fmi3EnterStepMode": 0, "fmi3GetOutputDerivatives": 5, "fmi3DoStep": 7,
    "fmi3ActivateModelPartition": 2,
}


def test_every_function_refuses_a_null_instance(fmu3):
    """Each FMI 3.0 function that takes an instance returns fmi3Error for NULL (the other
    arguments NULL or 0) and leaves the process alive; the table covers every export."""
    L = Lib(fmu3["VehiclePassenger"])
    try:
        # the table is every fmi3 function packaging requires, but those without an instance
        import re
        src = (pathlib.Path(__file__).resolve().parents[2] / "packaging" / "src" / "lib.rs").read_text()
        listed = re.search(r"REQUIRED_SYMBOLS_3: &\[&str\] = &\[(.*?)\];", src, re.S).group(1)
        required = set(re.findall(r'"(fmi3\w+)"', listed))
        no_instance = {"fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
                       "fmi3InstantiateScheduledExecution", "fmi3FreeInstance"}
        assert set(INSTANCE_FUNCTIONS) == required - no_instance
        for name, n in INSTANCE_FUNCTIONS.items():
            assert L.f(name, None, *([None] * n)) == ERROR, name
        L.so.fmi3FreeInstance(None)
        # a live instance still works after all of that
        c = L.cs()
        L.init(c)
        b = (C.c_bool * 1)()
        x = f64s(0.0)
        assert L.f("fmi3DoStep", c, C.c_double(0), C.c_double(1e-3), C.c_bool(True), b, b, b, x) == OK
        L.so.fmi3FreeInstance(c)
    finally:
        L.cleanup()


UNSUPPORTED = ["fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode", "fmi3EvaluateDiscreteStates",
               "fmi3EnterStepMode", "fmi3GetIntervalDecimal", "fmi3SetIntervalDecimal",
               "fmi3GetShiftDecimal", "fmi3GetNumberOfVariableDependencies", "fmi3GetOutputDerivatives",
               "fmi3ActivateModelPartition"]


@pytest.mark.parametrize("name", UNSUPPORTED)
def test_capabilities_the_fmus_do_not_have_are_named_errors(fmu3, name):
    L = Lib(fmu3["VehiclePassenger"])
    try:
        c = L.cs()
        L.init(c)
        n = INSTANCE_FUNCTIONS[name]
        args = [C.c_uint32(0) if name in ("fmi3GetNumberOfVariableDependencies", "fmi3ActivateModelPartition")
                else None] + [None] * (n - 1) if n else []
        if name == "fmi3ActivateModelPartition":
            args = [C.c_uint32(0), C.c_double(0.0)]
        L.expect_error(name, c, *args)
        assert L.f("fmi3Reset", c) == OK, "reset recovers"
        L.init(c)
        L.so.fmi3FreeInstance(c)
    finally:
        L.cleanup()
