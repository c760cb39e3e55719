"""A small ctypes binding of the FMI 2.0 C API for misuse tests.

It loads the shared library of an extracted FMU directly (not through fmpy's wrappers, which
check arguments and states themselves), so a test can pass anything the C signature allows:
NULL components, NULL arrays with a nonzero length, unknown value references, calls in any
state, arbitrary byte buffers. The common, co-simulation and Model Exchange functions are
bound (with `EventInfo` for fmi2EventInfo); `Instance` has helpers for both interfaces.

The logger
----------
`fmi2CallbackLogger` is variadic:
``void logger(fmi2ComponentEnvironment, fmi2String instanceName, fmi2Status, fmi2String
category, fmi2String message, ...)``. ctypes cannot define a variadic callback, but every FMU
of our layer (fmi-cs/src/log.rs) calls the logger with the format ``"%s"`` as
``message`` and the real message as the single variadic argument. On x86-64 (System V ABI)
the first six integer/pointer arguments of a call are passed in registers rdi, rsi, rdx, rcx,
r8, r9 whether or not the callee is variadic (a variadic call only additionally sets al to the
number of vector registers used), so a callback declared with *six* fixed parameters
``(env, instanceName, status, category, format, arg)`` receives the extra ``char*`` in r9
correctly. The recorded message is ``format % arg`` when the format is exactly ``"%s"``, the
raw format otherwise (a message from an FMU that formats itself). This holds on x86-64 Linux
(and AArch64 Linux, where variadic arguments also use the normal registers), not on Apple
AArch64, where variadic arguments go on the stack.

Each instance gets its own ``componentEnvironment`` (a small integer key), so the log records
(status, category, message) are kept per instance: ``Instance.log``.
"""
from __future__ import annotations

import ctypes as C
import itertools
import os
import pathlib
import shutil
import struct
import tempfile
import threading
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field

# fmi2Status
OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
STATUS_NAMES = ["fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"]
MODEL_EXCHANGE, CO_SIMULATION = 0, 1

fmi2Component = C.c_void_p
fmi2FMUstate = C.c_void_p
fmi2Status = C.c_int
fmi2Boolean = C.c_int
fmi2String = C.c_char_p
fmi2ValueReference = C.c_uint32

LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.c_char_p)
ALLOCATE = C.CFUNCTYPE(C.c_void_p, C.c_size_t, C.c_size_t)
FREE = C.CFUNCTYPE(None, C.c_void_p)
STEP_FINISHED = C.CFUNCTYPE(None, C.c_void_p, C.c_int)


class EventInfo(C.Structure):
    """fmi2EventInfo: five fmi2Boolean flags, then nextEventTime."""
    _fields_ = [
        ("newDiscreteStatesNeeded", fmi2Boolean),
        ("terminateSimulation", fmi2Boolean),
        ("nominalsOfContinuousStatesChanged", fmi2Boolean),
        ("valuesOfContinuousStatesChanged", fmi2Boolean),
        ("nextEventTimeDefined", fmi2Boolean),
        ("nextEventTime", C.c_double),
    ]


class CallbackFunctions(C.Structure):
    _fields_ = [
        ("logger", LOGGER),
        ("allocateMemory", ALLOCATE),
        ("freeMemory", FREE),
        ("stepFinished", STEP_FINISHED),
        ("componentEnvironment", C.c_void_p),
    ]


@dataclass
class LogRecord:
    instance: str
    status: int
    category: str
    message: str

    def __str__(self):
        return f"[{STATUS_NAMES[self.status] if 0 <= self.status < 6 else self.status}] " \
               f"{self.category} {self.instance}: {self.message}"


# componentEnvironment key -> list of LogRecord. Keys are never reused in a process.
_LOGS: dict[int, list[LogRecord]] = {}
_LOGS_LOCK = threading.Lock()
_KEYS = itertools.count(1)


def _decode(b):
    return b.decode("utf-8", "replace") if b is not None else None


@LOGGER
def _logger(env, instance_name, status, category, fmt, arg):
    fmt_s = _decode(fmt) or ""
    msg = (_decode(arg) or "") if fmt_s == "%s" else fmt_s
    rec = LogRecord(_decode(instance_name) or "", status, _decode(category) or "", msg)
    with _LOGS_LOCK:
        _LOGS.setdefault(env or 0, []).append(rec)


def new_log_key() -> int:
    k = next(_KEYS)
    with _LOGS_LOCK:
        _LOGS[k] = []
    return k


def logs_of(key: int) -> list[LogRecord]:
    with _LOGS_LOCK:
        return list(_LOGS.get(key, []))


def callbacks(key: int | None, logger: bool = True) -> CallbackFunctions:
    """A callback struct with our recording logger (or a NULL logger) and env = key."""
    cb = CallbackFunctions()
    if logger:
        cb.logger = _logger
    # NULL function pointers: ctypes leaves them NULL when not assigned.
    cb.componentEnvironment = key
    return cb


# --------------------------------------------------------------------------------------------
# modelDescription.xml

@dataclass
class Variable:
    name: str
    vr: int
    type: str  # Real, Integer, Boolean, String, Enumeration
    causality: str
    variability: str
    start: str | None
    declared_type: str | None = None


@dataclass
class ModelDescription:
    guid: str
    model_identifier: str
    variables: dict[str, Variable] = field(default_factory=dict)
    # the ModelExchange element's modelIdentifier (None: no ModelExchange element) and its
    # canGetAndSetFMUstate
    me_model_identifier: str | None = None
    me_can_get_and_set_state: bool = False
    # continuous states in the order of ModelStructure/Derivatives (names of the states)
    states: list[str] = field(default_factory=list)
    n_event_indicators: int = 0
    default_step: float | None = None
    # enumeration type name -> number of items (values 1..n)
    enum_items: dict[str, int] = field(default_factory=dict)

    def vr(self, name: str) -> int:
        return self.variables[name].vr

    def by_vr(self, vr: int) -> Variable:
        for v in self.variables.values():
            if v.vr == vr:
                return v
        raise KeyError(vr)

    def names(self, causality=None, type_=None, variability=None):
        return [v.name for v in self.variables.values()
                if (causality is None or v.causality == causality)
                and (type_ is None or v.type == type_)
                and (variability is None or v.variability == variability)]


def read_model_description(path: pathlib.Path) -> ModelDescription:
    root = ET.parse(path).getroot()
    cs = root.find("CoSimulation")
    me = root.find("ModelExchange")
    md = ModelDescription(root.get("guid"), (cs if cs is not None else me).get("modelIdentifier"))
    md.me_model_identifier = me.get("modelIdentifier") if me is not None else None
    md.me_can_get_and_set_state = me is not None and me.get("canGetAndSetFMUstate") == "true"
    md.n_event_indicators = int(root.get("numberOfEventIndicators") or 0)
    de = root.find("DefaultExperiment")
    if de is not None and de.get("stepSize"):
        md.default_step = float(de.get("stepSize"))
    td = root.find("TypeDefinitions")
    for st in (td if td is not None else []):
        e = st.find("Enumeration")
        if e is not None:
            md.enum_items[st.get("name")] = len(e.findall("Item"))
    svs = list(root.find("ModelVariables"))
    for sv in svs:
        t = next(iter(sv))
        md.variables[sv.get("name")] = Variable(
            sv.get("name"), int(sv.get("valueReference")), t.tag,
            sv.get("causality", "local"), sv.get("variability", "continuous"), t.get("start"),
            t.get("declaredType"))
    der = root.find("ModelStructure/Derivatives")
    for u in (der if der is not None else []):
        d = next(iter(svs[int(u.get("index")) - 1]))  # the der(x) variable's Real element
        md.states.append(svs[int(d.get("derivative")) - 1].get("name"))
    return md


# --------------------------------------------------------------------------------------------
# The shared library

def _sig(lib, name, res, *args):
    f = getattr(lib, name)
    f.restype = res
    f.argtypes = list(args)
    return f


class Library:
    """The fmi2* functions of one FMU shared library, with exact C signatures."""

    def __init__(self, so_path: pathlib.Path):
        self.path = pathlib.Path(so_path)
        self.lib = C.CDLL(str(self.path), mode=os.RTLD_NOW | os.RTLD_LOCAL)
        L = self.lib
        P = C.POINTER
        vr_p, real_p, int_p, bool_p, str_p = (P(C.c_uint32), P(C.c_double), P(C.c_int),
                                             P(C.c_int), P(C.c_char_p))
        self.GetTypesPlatform = _sig(L, "fmi2GetTypesPlatform", C.c_char_p)
        self.GetVersion = _sig(L, "fmi2GetVersion", C.c_char_p)
        self.SetDebugLogging = _sig(L, "fmi2SetDebugLogging", fmi2Status, fmi2Component,
                                    fmi2Boolean, C.c_size_t, str_p)
        self.Instantiate = _sig(L, "fmi2Instantiate", fmi2Component, C.c_char_p, C.c_int,
                                C.c_char_p, C.c_char_p, P(CallbackFunctions), fmi2Boolean,
                                fmi2Boolean)
        self.FreeInstance = _sig(L, "fmi2FreeInstance", None, fmi2Component)
        self.SetupExperiment = _sig(L, "fmi2SetupExperiment", fmi2Status, fmi2Component,
                                    fmi2Boolean, C.c_double, C.c_double, fmi2Boolean, C.c_double)
        for n in ["EnterInitializationMode", "ExitInitializationMode", "Terminate", "Reset",
                  "CancelStep", "EnterEventMode", "EnterContinuousTimeMode"]:
            setattr(self, n, _sig(L, "fmi2" + n, fmi2Status, fmi2Component))
        for t, p in [("Real", real_p), ("Integer", int_p), ("Boolean", bool_p),
                     ("String", str_p)]:
            setattr(self, "Get" + t, _sig(L, "fmi2Get" + t, fmi2Status, fmi2Component, vr_p,
                                          C.c_size_t, p))
            setattr(self, "Set" + t, _sig(L, "fmi2Set" + t, fmi2Status, fmi2Component, vr_p,
                                          C.c_size_t, p))
        self.GetFMUstate = _sig(L, "fmi2GetFMUstate", fmi2Status, fmi2Component, P(C.c_void_p))
        self.SetFMUstate = _sig(L, "fmi2SetFMUstate", fmi2Status, fmi2Component, C.c_void_p)
        self.FreeFMUstate = _sig(L, "fmi2FreeFMUstate", fmi2Status, fmi2Component,
                                 P(C.c_void_p))
        self.SerializedFMUstateSize = _sig(L, "fmi2SerializedFMUstateSize", fmi2Status,
                                           fmi2Component, C.c_void_p, P(C.c_size_t))
        self.SerializeFMUstate = _sig(L, "fmi2SerializeFMUstate", fmi2Status, fmi2Component,
                                      C.c_void_p, C.c_char_p, C.c_size_t)
        self.DeSerializeFMUstate = _sig(L, "fmi2DeSerializeFMUstate", fmi2Status,
                                        fmi2Component, C.c_char_p, C.c_size_t, P(C.c_void_p))
        self.GetDirectionalDerivative = _sig(L, "fmi2GetDirectionalDerivative", fmi2Status,
                                             fmi2Component, vr_p, C.c_size_t, vr_p,
                                             C.c_size_t, real_p, real_p)
        self.SetRealInputDerivatives = _sig(L, "fmi2SetRealInputDerivatives", fmi2Status,
                                            fmi2Component, vr_p, C.c_size_t, int_p, real_p)
        self.GetRealOutputDerivatives = _sig(L, "fmi2GetRealOutputDerivatives", fmi2Status,
                                             fmi2Component, vr_p, C.c_size_t, int_p, real_p)
        self.DoStep = _sig(L, "fmi2DoStep", fmi2Status, fmi2Component, C.c_double,
                           C.c_double, fmi2Boolean)
        self.GetStatus = _sig(L, "fmi2GetStatus", fmi2Status, fmi2Component, C.c_int, int_p)
        self.GetRealStatus = _sig(L, "fmi2GetRealStatus", fmi2Status, fmi2Component, C.c_int,
                                  real_p)
        self.GetIntegerStatus = _sig(L, "fmi2GetIntegerStatus", fmi2Status, fmi2Component,
                                     C.c_int, int_p)
        self.GetBooleanStatus = _sig(L, "fmi2GetBooleanStatus", fmi2Status, fmi2Component,
                                     C.c_int, bool_p)
        self.GetStringStatus = _sig(L, "fmi2GetStringStatus", fmi2Status, fmi2Component,
                                    C.c_int, str_p)
        self.SetTime = _sig(L, "fmi2SetTime", fmi2Status, fmi2Component, C.c_double)
        # Model Exchange (FMI 2.0 section 3.2)
        self.NewDiscreteStates = _sig(L, "fmi2NewDiscreteStates", fmi2Status, fmi2Component,
                                      P(EventInfo))
        self.CompletedIntegratorStep = _sig(L, "fmi2CompletedIntegratorStep", fmi2Status,
                                            fmi2Component, fmi2Boolean, bool_p, bool_p)
        self.SetContinuousStates = _sig(L, "fmi2SetContinuousStates", fmi2Status, fmi2Component,
                                        real_p, C.c_size_t)
        for n in ["GetDerivatives", "GetEventIndicators", "GetContinuousStates",
                  "GetNominalsOfContinuousStates"]:
            setattr(self, n, _sig(L, "fmi2" + n, fmi2Status, fmi2Component, real_p, C.c_size_t))


class FMU:
    """An extracted FMU: its model description and its loaded binary."""

    def __init__(self, fmu_path: pathlib.Path, unzip_dir: pathlib.Path | None = None):
        self.fmu_path = pathlib.Path(fmu_path)
        if unzip_dir is None:
            unzip_dir = pathlib.Path(tempfile.mkdtemp(prefix="fmu-misuse-"))
        self.dir = pathlib.Path(unzip_dir)
        with zipfile.ZipFile(self.fmu_path) as z:
            z.extractall(self.dir)
        self.md = read_model_description(self.dir / "modelDescription.xml")
        self.so_path = self.dir / "binaries" / "linux64" / (self.md.model_identifier + ".so")
        self.lib = Library(self.so_path)
        self.resource_uri = (self.dir / "resources").as_uri()

    def instantiate(self, name="inst", fmu_type=CO_SIMULATION, guid=..., resources=...,
                    logger=True, logging_on=False, visible=False) -> "Instance":
        """fmi2Instantiate; `...` means the right value; returns an Instance (c may be None)."""
        key = new_log_key()
        cb = callbacks(key, logger)
        g = self.md.guid if guid is ... else guid
        r = self.resource_uri if resources is ... else resources
        enc = lambda s: s.encode() if isinstance(s, str) else s  # noqa: E731
        c = self.lib.Instantiate(enc(name), fmu_type, enc(g), enc(r), C.byref(cb),
                                 int(visible), int(logging_on))
        return Instance(self, c, key, cb)

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


def _arr(ctype, values):
    values = list(values)
    return (ctype * max(len(values), 1))(*values)


class Instance:
    """One fmi2Component with typed helpers; every helper returns the fmi2Status."""

    def __init__(self, fmu: FMU, c, key: int, cb: CallbackFunctions):
        self.fmu, self.c, self.key, self._cb = fmu, c, key, cb
        self.lib = fmu.lib
        self.md = fmu.md

    # -- logging
    @property
    def log(self) -> list[LogRecord]:
        return logs_of(self.key)

    def log_text(self) -> str:
        return "\n".join(str(r) for r in self.log)

    def mark(self) -> int:
        return len(self.log)

    def since(self, mark: int) -> list[LogRecord]:
        return self.log[mark:]

    # -- value access by name or value reference
    def _vrs(self, names):
        return [n if isinstance(n, int) else self.md.vr(n) for n in names]

    def set_real(self, names, values):
        vrs = self._vrs(names)
        return self.lib.SetReal(self.c, _arr(C.c_uint32, vrs), len(vrs), _arr(C.c_double, values))

    def get_real(self, names):
        vrs = self._vrs(names)
        out = (C.c_double * max(len(vrs), 1))()
        s = self.lib.GetReal(self.c, _arr(C.c_uint32, vrs), len(vrs), out)
        return s, list(out)[:len(vrs)]

    def set_integer(self, names, values):
        vrs = self._vrs(names)
        return self.lib.SetInteger(self.c, _arr(C.c_uint32, vrs), len(vrs), _arr(C.c_int, values))

    def get_integer(self, names):
        vrs = self._vrs(names)
        out = (C.c_int * max(len(vrs), 1))()
        s = self.lib.GetInteger(self.c, _arr(C.c_uint32, vrs), len(vrs), out)
        return s, list(out)[:len(vrs)]

    def set_boolean(self, names, values):
        vrs = self._vrs(names)
        return self.lib.SetBoolean(self.c, _arr(C.c_uint32, vrs), len(vrs),
                                   _arr(C.c_int, [int(v) for v in values]))

    def get_boolean(self, names):
        vrs = self._vrs(names)
        out = (C.c_int * max(len(vrs), 1))()
        s = self.lib.GetBoolean(self.c, _arr(C.c_uint32, vrs), len(vrs), out)
        return s, [bool(v) for v in list(out)[:len(vrs)]]

    def get_string(self, names):
        vrs = self._vrs(names)
        out = (C.c_char_p * max(len(vrs), 1))()
        s = self.lib.GetString(self.c, _arr(C.c_uint32, vrs), len(vrs), out)
        return s, [_decode(v) for v in list(out)[:len(vrs)]]

    def set_string(self, names, values):
        vrs = self._vrs(names)
        return self.lib.SetString(self.c, _arr(C.c_uint32, vrs), len(vrs),
                                  _arr(C.c_char_p, [v.encode() for v in values]))

    # -- life cycle
    def setup(self, start=0.0, stop=None, tol=None):
        return self.lib.SetupExperiment(self.c, int(tol is not None), tol or 0.0, start,
                                        int(stop is not None), stop or 0.0)

    def enter(self):
        return self.lib.EnterInitializationMode(self.c)

    def exit(self):
        return self.lib.ExitInitializationMode(self.c)

    def init(self, params=None, start=0.0, stop=None):
        """setup, enter, set `params` {name: value} (reals), exit; returns the exit status."""
        for s in (self.setup(start, stop), self.enter()):
            if s != OK:
                return s
        if params:
            s = self.set_real(list(params), list(params.values()))
            if s != OK:
                return s
        return self.exit()

    def step(self, t, h, no_prior=True):
        return self.lib.DoStep(self.c, t, h, int(no_prior))

    def terminate(self):
        return self.lib.Terminate(self.c)

    def reset(self):
        return self.lib.Reset(self.c)

    def set_debug_logging(self, on, categories=()):
        cats = _arr(C.c_char_p, [c.encode() if c is not None else None for c in categories])
        return self.lib.SetDebugLogging(self.c, int(on), len(categories), cats)

    # -- Model Exchange (each returns the status first)
    def enter_event_mode(self):
        return self.lib.EnterEventMode(self.c)

    def new_discrete_states(self):
        """fmi2NewDiscreteStates: (status, EventInfo)."""
        info = EventInfo()
        return self.lib.NewDiscreteStates(self.c, C.byref(info)), info

    def enter_continuous_time_mode(self):
        return self.lib.EnterContinuousTimeMode(self.c)

    def completed_integrator_step(self, no_prior=True):
        """(status, enterEventMode, terminateSimulation)."""
        e, t = C.c_int(-1), C.c_int(-1)
        s = self.lib.CompletedIntegratorStep(self.c, int(no_prior), C.byref(e), C.byref(t))
        return s, e.value, t.value

    def set_time(self, t):
        return self.lib.SetTime(self.c, t)

    def set_continuous_states(self, x):
        x = list(x)
        return self.lib.SetContinuousStates(self.c, _arr(C.c_double, x), len(x))

    def _get_vector(self, f, n):
        out = (C.c_double * max(n, 1))(*([float("nan")] * max(n, 1)))
        s = f(self.c, out, n)
        return s, list(out)[:n]

    def get_continuous_states(self, n):
        return self._get_vector(self.lib.GetContinuousStates, n)

    def get_derivatives(self, n):
        return self._get_vector(self.lib.GetDerivatives, n)

    def get_nominals(self, n):
        return self._get_vector(self.lib.GetNominalsOfContinuousStates, n)

    def get_event_indicators(self, n):
        return self._get_vector(self.lib.GetEventIndicators, n)

    def event_iteration(self, max_iterations=100):
        """fmi2NewDiscreteStates until no new discrete states are needed: (status, EventInfo)
        of the last call."""
        for _ in range(max_iterations):
            s, info = self.new_discrete_states()
            if s != OK or not info.newDiscreteStatesNeeded or info.terminateSimulation:
                return s, info
        raise AssertionError(f"event iteration did not converge in {max_iterations} calls")

    def free(self):
        if self.c:
            self.lib.FreeInstance(self.c)
            self.c = None

    # -- FMU state
    def get_state(self, state=None):
        s = C.c_void_p(state)
        st = self.lib.GetFMUstate(self.c, C.byref(s))
        return st, s.value

    def set_state(self, state):
        return self.lib.SetFMUstate(self.c, state)

    def free_state(self, state):
        s = C.c_void_p(state)
        st = self.lib.FreeFMUstate(self.c, C.byref(s))
        return st, s.value

    def serialize(self, state):
        n = C.c_size_t(0)
        st = self.lib.SerializedFMUstateSize(self.c, state, C.byref(n))
        if st != OK:
            return st, None
        buf = C.create_string_buffer(n.value)
        st = self.lib.SerializeFMUstate(self.c, state, buf, n.value)
        return st, buf.raw[:n.value]

    def deserialize(self, data: bytes | None, size=None):
        s = C.c_void_p(None)
        n = len(data) if size is None else size
        st = self.lib.DeSerializeFMUstate(self.c, data, n, C.byref(s))
        return st, s.value


# --------------------------------------------------------------------------------------------
# The serialized-state format of fmi-cs (see its lib.rs): helpers to craft buffers. Format 1:
# magic, format, model identifier, GUID, model state version, machine state, times, payload,
# checksum; format 2 adds the instance's interface (fmuType) after the machine state.

def fnv1a(data: bytes) -> int:
    h = 0xcbf29ce484222325
    for b in data:
        h ^= b
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


@dataclass
class StateHeader:
    fmt: int
    model_identifier: str
    guid: str
    model_version: int
    machine_state: int
    # format 2 on: the fmuType the state was saved from (0 Model Exchange, 1 co-simulation);
    # None in format 1
    interface: int | None
    time: float
    start: float
    stop: float
    tolerance: float
    payload: bytes


def parse_state(buf: bytes) -> StateHeader:
    assert buf[:8] == b"FMI2CSst"
    p = 8

    def take(n):
        nonlocal p
        b = buf[p:p + n]
        p += n
        return b

    def u32():
        return struct.unpack("<I", take(4))[0]

    def u64():
        return struct.unpack("<Q", take(8))[0]

    def f64():
        return struct.unpack("<d", take(8))[0]

    def s():
        return take(u64()).decode()

    fmt = u32()
    mid, guid = s(), s()
    ver = u32()
    ms = take(1)[0]
    interface = take(1)[0] if fmt >= 2 else None
    t, t0, t1, tol = f64(), f64(), f64(), f64()
    payload = take(u64())
    assert p == len(buf) - 8
    return StateHeader(fmt, mid, guid, ver, ms, interface, t, t0, t1, tol, payload)


def build_state(h: StateHeader) -> bytes:
    def s(x: str):
        b = x.encode()
        return struct.pack("<Q", len(b)) + b
    body = (b"FMI2CSst" + struct.pack("<I", h.fmt) + s(h.model_identifier) + s(h.guid)
            + struct.pack("<I", h.model_version) + bytes([h.machine_state])
            + (bytes([h.interface]) if h.interface is not None else b"")
            + struct.pack("<dddd", h.time, h.start, h.stop, h.tolerance)
            + struct.pack("<Q", len(h.payload)) + h.payload)
    return body + struct.pack("<Q", fnv1a(body))
