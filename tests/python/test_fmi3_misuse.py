"""The FMI 3.0 state machines of dist/fmi3/*.fmu through the C API (ctypes, no fmpy checks).

`test_state_machine`: every state of the Co-Simulation machine (Instantiated, Initialization
Mode, Step Mode, Terminated) and of the Model Exchange machine (Instantiated, Initialization
Mode, Event Mode, Continuous-Time Mode, Terminated), and Terminated as entered by an fmi3Error
(`TerminatedByError`), times every function of `CALLS`. Where the FMI 3.0 standard allows the
call (the table `SPEC`) it must return fmi3OK and log no warning or error; where it does not,
fmi3Error with a message (status fmi3Error, category logStatusError) naming the function and,
for functions the interface has in some state, the state. After every call, allowed or not,
fmi3Reset must bring the instance back: a short run afterwards (co-simulation: 50 steps with
sinusoidal inputs; Model Exchange: 50 periods of forward Euler with every time event
handled) gives the outputs of a fresh instance bit for bit.

`test_me_arguments`: wrong lengths, NULL arrays with a nonzero length, NULL output pointers,
NaN / infinite / too early times and non-finite continuous states for the Model Exchange
functions, in Continuous-Time Mode: fmi3Error naming the function; reset recovers.

A pair where an FMU disagreed with the standard would be an expected failure
(`pytest.mark.xfail(strict=True)`) listed in `DISAGREEMENTS` with what the standard says and
what the FMU does; there are none. The cases are counted in tests/misuse/README.md.
"""
import ctypes as C
import math

import pytest

from .test_fmi3 import ERROR, FMI3, OK, WARNING, Lib

NAMES = ["VehiclePassenger", "HinfController"]
NAN, INF = float("nan"), float("inf")

# ---------------------------------------------------------------------------------------------
# The standard's table

I, INIT, STEP, EVENT, CONT, TERM = ("Instantiated", "InitializationMode", "StepMode",
                                    "EventMode", "ContinuousTimeMode", "Terminated")
#: TerminatedByError: Terminated entered by an fmi3Error (2.3.1: "If any function called in
#: super state FMU State Settable returns fmi3Error, the FMU enters state Terminated"); it
#: allows what Terminated allows.
TERR = "TerminatedByError"
STATES = {"cs": (I, INIT, STEP, TERM, TERR), "me": (I, INIT, EVENT, CONT, TERM, TERR)}
ALL_CS, ALL_ME = set(STATES["cs"]), set(STATES["me"])

#: Function -> (states of Co-Simulation, states of Model Exchange) in which the FMI 3.0.1
#: standard allows the call, for FMUs like ours: no structural parameters, no clocks,
#: hasEventMode = false (so a co-simulation instance never is in Event Mode: its
#: ExitInitializationMode leads to Step Mode, section 2.3.4), canGetAndSetFMUState = true.
#: Taken from the "Allowed Function Calls" lists of the state descriptions, which are
#: exhaustive (section 2.2.3, fmi3Error: "a function call not allowed in the current state
#: according to the respective state machine, the FMU must return fmi3Error"):
#:
#: * 2.3.1 super state FMU State Settable (every state here): fmi3Reset, fmi3SetDebugLogging,
#:   fmi3FreeInstance, fmi3Get/Set/FreeFMUState and the serialization functions;
#: * 2.3.2 Instantiated: fmi3Set{VariableType} (variability != constant, initial = exact or
#:   approx), fmi3EnterConfigurationMode, fmi3GetNumberOfContinuousStates and
#:   fmi3GetNumberOfEventIndicators ("This function can only be called in Model Exchange"),
#:   fmi3EnterInitializationMode; its table #table-math-instantiated: "Get variable start
#:   values as defined in modelDescription.xml | fmi3Get{VariableType}" (a parameter with a
#:   start value can be read, an output with initial = calculated has none);
#: * 2.3.3 Initialization Mode: fmi3Set{VariableType} (initial = exact: inputs, fixed
#:   parameters), fmi3Get{VariableType}, and in Model Exchange only
#:   fmi3GetContinuousStateDerivatives, fmi3GetContinuousStates,
#:   fmi3GetNominalsOfContinuousStates, fmi3GetEventIndicators; fmi3ExitInitializationMode;
#: * 2.3.4 super state Initialized (Event, Continuous-Time and Step Mode):
#:   fmi3GetNominalsOfContinuousStates, fmi3Terminate;
#: * 2.3.5 Event Mode: fmi3Set{VariableType} (inputs, tunable parameters),
#:   fmi3Get{VariableType}, fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives,
#:   fmi3GetEventIndicators, fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators
#:   (each "Not allowed in Co-Simulation"), fmi3UpdateDiscreteStates,
#:   fmi3EnterContinuousTimeMode (Model Exchange), fmi3EnterStepMode (Co-Simulation), not
#:   fmi3SetTime (t := (t_R, t_I + 1) advances only by fmi3UpdateDiscreteStates);
#: * 2.3.6 Configuration Mode / 2.3.7 Reconfiguration Mode: "fmi3EnterConfigurationMode must
#:   not be called if the FMU contains no structural parameter", so it is refused everywhere
#:   (unsupported, like the clock functions);
#: * 2.3.8 Terminated: fmi3Get{VariableType}, and in Model Exchange
#:   fmi3GetContinuousStateDerivatives, fmi3GetContinuousStates,
#:   fmi3GetNominalsOfContinuousStates, fmi3GetEventIndicators; no fmi3Set{VariableType};
#: * 3.2.1 Continuous-Time Mode: fmi3SetTime, fmi3Set{VariableType} (continuous inputs),
#:   fmi3Get{VariableType}, fmi3SetContinuousStates, fmi3GetContinuousStates,
#:   fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators, fmi3CompletedIntegratorStep,
#:   fmi3EnterEventMode;
#: * 4.2.1 Step Mode: fmi3Set{VariableType} (inputs, tunable parameters),
#:   fmi3Get{VariableType}, fmi3DoStep, fmi3EnterEventMode only if eventModeUsed = true ("This
#:   function must not be called, if fmi3InstantiateCoSimulation signaled eventModeUsed =
#:   fmi3False"), which our FMUs refuse (hasEventMode = false).
#:
#: The state names are those of the figures of sections 3.2 and 4.2.
SPEC = {
    "fmi3EnterInitializationMode": ({I}, {I}),
    "fmi3ExitInitializationMode": ({INIT}, {INIT}),
    "fmi3EnterEventMode": (set(), {CONT}),
    "fmi3EnterStepMode": (set(), set()),
    "fmi3EnterContinuousTimeMode": (set(), {EVENT}),
    "fmi3EnterConfigurationMode": (set(), set()),
    "fmi3DoStep": ({STEP}, set()),
    "fmi3UpdateDiscreteStates": (set(), {EVENT}),
    "fmi3CompletedIntegratorStep": (set(), {CONT}),
    "fmi3SetTime": (set(), {CONT}),
    "fmi3SetContinuousStates": (set(), {CONT}),
    "fmi3GetContinuousStateDerivatives": (set(), {INIT, EVENT, CONT, TERM}),
    "fmi3GetContinuousStates": (set(), {INIT, EVENT, CONT, TERM}),
    "fmi3GetNominalsOfContinuousStates": (set(), {INIT, EVENT, CONT, TERM}),
    "fmi3GetEventIndicators": (set(), {INIT, EVENT, CONT, TERM}),
    "fmi3GetNumberOfContinuousStates": (set(), {I, EVENT}),
    "fmi3GetNumberOfEventIndicators": (set(), {I, EVENT}),
    "fmi3Terminate": ({STEP}, {EVENT, CONT}),
    "fmi3Reset": (ALL_CS, ALL_ME),
    "fmi3GetFloat64 output": ({INIT, STEP, TERM}, {INIT, EVENT, CONT, TERM}),
    "fmi3GetFloat64 parameter": (ALL_CS, ALL_ME),
    "fmi3SetFloat64 input": ({I, INIT, STEP}, {I, INIT, EVENT, CONT}),
    "fmi3SetFloat64 fixed parameter": ({I, INIT}, {I, INIT}),
    "fmi3GetFMUState": (ALL_CS, ALL_ME),
    "fmi3SetFMUState": (ALL_CS, ALL_ME),
}
SPEC = {f: tuple(s | {TERR} if TERM in s else s for s in v) for f, v in SPEC.items()}

#: The cross-check: the allowed-state masks of modelica/Reference-FMUs src/fmi3Functions.c
#: (`#define MASK_fmi3DoStep StepMode` etc.; one mask for both interfaces), restricted to the
#: states above.
REFERENCE_FMUS_MASKS = {
    "fmi3EnterInitializationMode": {I},
    "fmi3ExitInitializationMode": {INIT},
    "fmi3EnterEventMode": {CONT, STEP},
    "fmi3EnterStepMode": {INIT, EVENT},
    "fmi3EnterContinuousTimeMode": {EVENT},
    "fmi3EnterConfigurationMode": {I, STEP, EVENT},
    "fmi3DoStep": {STEP},
    "fmi3UpdateDiscreteStates": ALL_CS | ALL_ME,  # MASK_fmi3NewDiscreteStates, "TODO: fix masks"
    "fmi3CompletedIntegratorStep": {CONT},
    "fmi3SetTime": {EVENT, CONT},
    "fmi3SetContinuousStates": {CONT},
    "fmi3GetContinuousStateDerivatives": {INIT, EVENT, CONT, TERM},
    "fmi3GetContinuousStates": {INIT, EVENT, CONT, TERM},
    "fmi3GetNominalsOfContinuousStates": {INIT, EVENT, CONT, TERM},
    "fmi3GetEventIndicators": {INIT, EVENT, CONT, TERM},
    "fmi3GetNumberOfContinuousStates": ALL_CS | ALL_ME,
    "fmi3GetNumberOfEventIndicators": ALL_CS | ALL_ME,
    "fmi3Terminate": {CONT, STEP, EVENT},
    "fmi3Reset": ALL_CS | ALL_ME,
    "fmi3GetFloat64 output": ALL_CS | ALL_ME,
    "fmi3GetFloat64 parameter": ALL_CS | ALL_ME,
    "fmi3SetFloat64 input": ALL_CS | ALL_ME,
    "fmi3SetFloat64 fixed parameter": ALL_CS | ALL_ME,
    "fmi3GetFMUState": ALL_CS | ALL_ME,
    "fmi3SetFMUState": ALL_CS | ALL_ME,
}

#: Where SPEC differs from the Reference FMUs' masks, and why the standard's text is taken.
#: (function, interface) -> (states where they differ, reason).
REFERENCE_FMUS_DIFFER = {
    ("fmi3EnterStepMode", "cs"): ({INIT}, "2.3.5: fmi3EnterStepMode changes from Event Mode "
                                  "into Step Mode; ExitInitializationMode itself leads to Step "
                                  "Mode without eventModeUsed"),
    ("fmi3EnterStepMode", "me"): ({INIT, EVENT}, "2.3.5: into Step Mode \"in Co-Simulation\""),
    ("fmi3EnterEventMode", "cs"): ({STEP}, "4.2.1: must not be called with eventModeUsed = "
                                   "false (the Reference FMUs check the flag in the body)"),
    ("fmi3EnterConfigurationMode", "cs"): ({I, STEP}, "2.3.6: must not be called without "
                                           "structural parameters"),
    ("fmi3EnterConfigurationMode", "me"): ({I, EVENT}, "2.3.6: must not be called without "
                                           "structural parameters"),
    ("fmi3UpdateDiscreteStates", "cs"): (ALL_CS, "2.3.5: Event Mode only (the Reference FMUs' "
                                         "mask is a TODO)"),
    ("fmi3UpdateDiscreteStates", "me"): (ALL_ME - {EVENT}, "2.3.5: Event Mode only (the "
                                         "Reference FMUs' mask is a TODO)"),
    ("fmi3SetTime", "me"): ({EVENT}, "3.2.1 lists fmi3SetTime in Continuous-Time Mode only; "
                            "2.3.5 does not list it for Event Mode"),
    ("fmi3GetNumberOfContinuousStates", "me"): ({INIT, CONT, TERM}, "listed in 2.3.2 "
                                                "Instantiated and 2.3.5 Event Mode only"),
    ("fmi3GetNumberOfEventIndicators", "me"): ({INIT, CONT, TERM}, "listed in 2.3.2 "
                                               "Instantiated and 2.3.5 Event Mode only"),
    ("fmi3GetFloat64 output", "cs"): ({I}, "2.3.2: only start values can be read in "
                                      "Instantiated; an output with initial = calculated has "
                                      "none"),
    ("fmi3GetFloat64 output", "me"): ({I}, "2.3.2: only start values can be read in "
                                      "Instantiated; an output with initial = calculated has "
                                      "none"),
    ("fmi3SetFloat64 input", "cs"): ({TERM}, "2.3.8 allows no fmi3Set{VariableType}"),
    ("fmi3SetFloat64 input", "me"): ({TERM}, "2.3.8 allows no fmi3Set{VariableType}"),
    ("fmi3SetFloat64 fixed parameter", "cs"): ({STEP, TERM}, "4.2.1: inputs and tunable "
                                               "parameters only; 2.3.8: no setting"),
    ("fmi3SetFloat64 fixed parameter", "me"): ({EVENT, CONT, TERM}, "2.3.5: inputs and tunable "
                                               "parameters only; 3.2.1: continuous inputs "
                                               "only; 2.3.8: no setting"),
    # the Model Exchange functions in Co-Simulation: the Reference FMUs do not check the
    # interface type; 2.3 says "can only be called in Model Exchange" / "Not allowed in
    # Co-Simulation"
    **{(f, "cs"): ({INIT, TERM}, "Model Exchange only") for f in [
        "fmi3GetContinuousStateDerivatives", "fmi3GetContinuousStates",
        "fmi3GetNominalsOfContinuousStates", "fmi3GetEventIndicators"]},
    **{(f, "cs"): (ALL_CS, "Model Exchange only") for f in [
        "fmi3GetNumberOfContinuousStates", "fmi3GetNumberOfEventIndicators"]},
}

#: Where the FMUs disagree with SPEC: (interface, state, function) -> what the standard says
#: and what the FMU does. Each is an xfail(strict=True) case for both FMUs.
DISAGREEMENTS = {}

#: The same for test_me_arguments: case -> reason.
ARG_DISAGREEMENTS = {}

# ---------------------------------------------------------------------------------------------
# The calls (valid arguments; `X` is the FMU's context, `c` the instance)


def _dbl(n, fill=0.0):
    return (C.c_double * max(n, 1))(*([fill] * max(n, 1)))


def _vr(*v):
    return (C.c_uint32 * len(v))(*v)


def _set64(X, c, vr, value):
    return X.L.f("fmi3SetFloat64", c, _vr(vr), C.c_size_t(1), _dbl(1, value), C.c_size_t(1))


def _get64(X, c, vr):
    return X.L.f("fmi3GetFloat64", c, _vr(vr), C.c_size_t(1), _dbl(1), C.c_size_t(1))


def _enter_init(X, c):
    return X.L.f("fmi3EnterInitializationMode", c, C.c_bool(False), C.c_double(0),
                 C.c_double(0), C.c_bool(False), C.c_double(0))


def _update(X, c):
    b = [C.c_bool(False) for _ in range(5)]
    t = C.c_double(0)
    return X.L.f("fmi3UpdateDiscreteStates", c, *map(C.byref, b), C.byref(t))


def _completed(X, c):
    e, t = C.c_bool(False), C.c_bool(False)
    return X.L.f("fmi3CompletedIntegratorStep", c, C.c_bool(True), C.byref(e), C.byref(t))


def _do_step(X, c):
    b = [C.c_bool(False) for _ in range(3)]
    last = C.c_double(0)
    return X.L.f("fmi3DoStep", c, C.c_double(0), C.c_double(X.step), C.c_bool(True),
                 *map(C.byref, b), C.byref(last))


def _vector(name, n=lambda X: X.nx):
    def f(X, c):
        k = n(X)
        return X.L.f(name, c, _dbl(k), C.c_size_t(k))
    return f


def _count(name):
    def f(X, c):
        k = C.c_size_t(12345)
        return X.L.f(name, c, C.byref(k))
    return f


def _get_state(X, c):
    s = C.c_void_p()
    st = X.L.f("fmi3GetFMUState", c, C.byref(s))
    if st == OK:
        assert s.value
        assert X.L.f("fmi3FreeFMUState", c, C.byref(s)) == OK
    return st


def _set_state(X, c):
    s = C.c_void_p()
    assert X.L.f("fmi3GetFMUState", c, C.byref(s)) == OK, X.L.log[-3:]
    st = X.L.f("fmi3SetFMUState", c, s)
    assert X.L.f("fmi3FreeFMUState", c, C.byref(s)) == OK
    return st


CALLS = {
    "fmi3EnterInitializationMode": _enter_init,
    "fmi3ExitInitializationMode": lambda X, c: X.L.f("fmi3ExitInitializationMode", c),
    "fmi3EnterEventMode": lambda X, c: X.L.f("fmi3EnterEventMode", c),
    "fmi3EnterStepMode": lambda X, c: X.L.f("fmi3EnterStepMode", c),
    "fmi3EnterContinuousTimeMode": lambda X, c: X.L.f("fmi3EnterContinuousTimeMode", c),
    "fmi3EnterConfigurationMode": lambda X, c: X.L.f("fmi3EnterConfigurationMode", c),
    "fmi3DoStep": _do_step,
    "fmi3UpdateDiscreteStates": _update,
    "fmi3CompletedIntegratorStep": _completed,
    "fmi3SetTime": lambda X, c: X.L.f("fmi3SetTime", c, C.c_double(0.0)),
    "fmi3SetContinuousStates": _vector("fmi3SetContinuousStates"),
    "fmi3GetContinuousStateDerivatives": _vector("fmi3GetContinuousStateDerivatives"),
    "fmi3GetContinuousStates": _vector("fmi3GetContinuousStates"),
    "fmi3GetNominalsOfContinuousStates": _vector("fmi3GetNominalsOfContinuousStates"),
    "fmi3GetEventIndicators": _vector("fmi3GetEventIndicators", lambda X: X.nz),
    "fmi3GetNumberOfContinuousStates": _count("fmi3GetNumberOfContinuousStates"),
    "fmi3GetNumberOfEventIndicators": _count("fmi3GetNumberOfEventIndicators"),
    "fmi3Terminate": lambda X, c: X.L.f("fmi3Terminate", c),
    "fmi3Reset": lambda X, c: X.L.f("fmi3Reset", c),
    "fmi3GetFloat64 output": lambda X, c: _get64(X, c, X.vr[X.output]),
    "fmi3GetFloat64 parameter": lambda X, c: _get64(X, c, X.vr[X.fixed]),
    "fmi3SetFloat64 input": lambda X, c: _set64(X, c, X.vr[X.input], 0.0),
    "fmi3SetFloat64 fixed parameter": lambda X, c: _set64(X, c, X.vr[X.fixed], X.fixed_start),
    "fmi3GetFMUState": _get_state,
    "fmi3SetFMUState": _set_state,
}
assert set(CALLS) == set(SPEC) == set(REFERENCE_FMUS_MASKS)

#: How a message may name each state: the FMI 3.0 name (with or without blanks) or the
#: FMI 2.0 name of the matching state (Step Mode is FMI 2.0's stepComplete).
#: TerminatedByError is FMI 2.0's error state.
STATE_WORDS = {I: ["instantiated"], INIT: ["initializationmode"],
               STEP: ["stepmode", "stepcomplete"], EVENT: ["eventmode"],
               CONT: ["continuoustimemode"], TERM: ["terminated"],
               TERR: ["terminated", "error"]}


def _names_state(msg, state):
    """The message names `state` as the current one: quoted ('stepComplete', 'Step Mode') or
    after "state" (not only in a list of the states that would allow the call)."""
    m = msg.lower().replace(" ", "").replace("-", "")
    return any(f"'{w}'" in m or f"state{w}" in m for w in STATE_WORDS[state])


# ---------------------------------------------------------------------------------------------
# The FMUs, their short runs and the instances brought to each state


class Fmu:
    """One extracted FMU (test_fmi3.Lib, logging the category as well), its variables and the
    short runs of fresh instances."""

    def __init__(self, name):
        self.name = name
        self.L = L = Lib(FMI3 / f"{name}.fmu")
        self.records = []  # (status, category, message)
        cb_type = type(L.cb)

        def log(env, status, cat, msg):
            m = msg.decode()
            L.log.append((status, m))
            self.records.append((status, (cat or b"").decode(), m))
        L.cb = cb_type(log)
        md = L.md
        self.vr = L.vr
        f64 = [v for v in md.modelVariables if v.type == "Float64"]
        self.inputs = [v.name for v in f64 if v.causality == "input"]
        self.outputs = [v.name for v in f64 if v.causality == "output"]
        fixed = [v for v in f64 if v.causality == "parameter" and v.variability == "fixed"
                 and v.start is not None]
        self.input, self.output = self.inputs[0], self.outputs[0]
        preferred = {"VehiclePassenger": "Mb", "HinfController": "force_limit"}
        self.fixed = preferred.get(name, fixed[0].name)
        self.fixed_start = float(next(v.start for v in fixed if v.name == self.fixed))
        self.nx = len(md.derivatives)
        self.nz = md.numberOfEventIndicators or 0
        sp = next((v for v in f64 if v.name == "sample_period"), None)
        self.step = float(sp.start) if sp is not None and sp.start else 1e-3
        self.n_steps = 50
        self._ref = {}

    def ref(self, iface):
        """The short run of a fresh instance of the interface."""
        if iface not in self._ref:
            c = self.new(iface)
            self._ref[iface] = self.short_run(iface, c)
            self.L.so.fmi3FreeInstance(c)
            assert any(v != 0 for v in self._ref[iface])
            assert all(math.isfinite(v) for v in self._ref[iface])
        return self._ref[iface]

    def new(self, iface):
        c = self.L.cs() if iface == "cs" else self.L.me()
        assert c.value, self.L.log[-3:]
        return c

    def ok(self, name, *args):
        s = self.L.f(name, *args)
        assert s == OK, f"{name}: status {s}; {self.L.log[-3:]}"

    def set_inputs(self, c, k):
        """Every Float64 input: a sinusoid of its own frequency and phase at step k."""
        amp = {"z": 0.01, "F": 200.0, "a": 0.5}
        vals = [amp.get(n[0], 0.1) * (-1) ** i
                * math.sin(2 * math.pi * (1.3 + 0.7 * i) * k * self.step + i)
                for i, n in enumerate(self.inputs)]
        vrs = [self.vr[n] for n in self.inputs]
        self.ok("fmi3SetFloat64", c, _vr(*vrs), C.c_size_t(len(vrs)),
                (C.c_double * len(vals))(*vals), C.c_size_t(len(vals)))

    def outputs_of(self, c):
        vrs = [self.vr[n] for n in self.outputs]
        out = _dbl(len(vrs))
        self.ok("fmi3GetFloat64", c, _vr(*vrs), C.c_size_t(len(vrs)), out, C.c_size_t(len(vrs)))
        return list(out)[:len(vrs)]

    def event_iteration(self, c):
        """fmi3UpdateDiscreteStates until no update is needed: (next event time or inf,
        valuesOfContinuousStatesChanged)."""
        for _ in range(100):
            need, term, nom, val, defined = (C.c_bool(False) for _ in range(5))
            t = C.c_double(0)
            self.ok("fmi3UpdateDiscreteStates", c, C.byref(need), C.byref(term), C.byref(nom),
                    C.byref(val), C.byref(defined), C.byref(t))
            assert not term.value
            if not need.value:
                return (t.value if defined.value else INF), val.value
        raise AssertionError("event iteration did not converge")

    def get_x(self, c):
        x = _dbl(self.nx)
        self.ok("fmi3GetContinuousStates", c, x, C.c_size_t(self.nx))
        return list(x)[:self.nx]

    def short_run(self, iface, c):
        """From Instantiated: initialization, then n_steps communication steps (co-simulation)
        or periods of forward Euler, 2 steps each, every time event handled (Model Exchange),
        sinusoidal inputs; returns the Float64 outputs (and the continuous states) at the end;
        every call must return fmi3OK."""
        L = self.L
        self.ok("fmi3EnterInitializationMode", c, C.c_bool(False), C.c_double(0),
                C.c_double(0), C.c_bool(False), C.c_double(0))
        self.ok("fmi3ExitInitializationMode", c)
        if iface == "cs":
            b = [C.c_bool(False) for _ in range(3)]
            last = C.c_double(0)
            for k in range(self.n_steps):
                self.set_inputs(c, k)
                self.ok("fmi3DoStep", c, C.c_double(k * self.step), C.c_double(self.step),
                        C.c_bool(True), *map(C.byref, b), C.byref(last))
                assert not any(v.value for v in b)
            return self.outputs_of(c)
        te, _ = self.event_iteration(c)
        self.ok("fmi3EnterContinuousTimeMode", c)
        x = self.get_x(c)
        nx, h = self.nx, self.step / 2
        t, tol = 0.0, 1e-9 * h
        for k in range(self.n_steps):
            self.set_inputs(c, k)
            for j in range(2):
                t_end = k * self.step + (j + 1) * h
                while t < t_end - tol:
                    t_next = te if te <= t_end + tol else t_end
                    if nx:
                        dx = _dbl(nx)
                        self.ok("fmi3GetContinuousStateDerivatives", c, dx, C.c_size_t(nx))
                        x = [xi + (t_next - t) * di for xi, di in zip(x, dx)]
                    self.ok("fmi3SetTime", c, C.c_double(t_next))
                    if nx:
                        self.ok("fmi3SetContinuousStates", c, (C.c_double * nx)(*x),
                                C.c_size_t(nx))
                    enter, term = C.c_bool(False), C.c_bool(False)
                    self.ok("fmi3CompletedIntegratorStep", c, C.c_bool(True), C.byref(enter),
                            C.byref(term))
                    assert not term.value
                    t = t_next
                    if enter.value or te <= t + tol:
                        self.ok("fmi3EnterEventMode", c)
                        te, changed = self.event_iteration(c)
                        self.ok("fmi3EnterContinuousTimeMode", c)
                        if changed:
                            x = self.get_x(c)
        return self.outputs_of(c) + self.get_x(c)

    def in_state(self, iface, state):
        """A new instance brought to `state` by the calls the standard prescribes."""
        c = self.new(iface)
        if state == I:
            return c
        self.ok("fmi3EnterInitializationMode", c, C.c_bool(False), C.c_double(0),
                C.c_double(0), C.c_bool(False), C.c_double(0))
        if state == INIT:
            return c
        self.ok("fmi3ExitInitializationMode", c)  # CS: Step Mode, ME: Event Mode
        if state in (STEP, EVENT):
            return c
        if iface == "me":
            self.event_iteration(c)
            self.ok("fmi3EnterContinuousTimeMode", c)
            if state == CONT:
                return c
        if state == TERR:
            # a call the state does not allow (Step Mode, Continuous-Time Mode)
            assert _enter_init(self, c) == ERROR
            return c
        assert state == TERM
        self.ok("fmi3Terminate", c)
        return c

    def recovers(self, iface, c):
        """fmi3Reset, then the short run equals a fresh instance's, with no error logged."""
        n = len(self.records)
        self.ok("fmi3Reset", c)
        y = self.short_run(iface, c)
        assert y == self.ref(iface), "after fmi3Reset the run differs from a fresh instance's"
        assert not [r for r in self.records[n:] if r[0] >= ERROR], self.records[n:]

    def cleanup(self):
        self.L.cleanup()


@pytest.fixture(scope="module")
def fmus():
    for n in NAMES:
        if not (FMI3 / f"{n}.fmu").exists():
            pytest.fail(f"{FMI3 / n}.fmu is missing; build it first with: bash scripts/build.sh")
    out = {n: Fmu(n) for n in NAMES}
    yield out
    for f in out.values():
        f.cleanup()


# ---------------------------------------------------------------------------------------------
# The matrix


def _matrix():
    for name in NAMES:
        for iface in ("cs", "me"):
            for state in STATES[iface]:
                for fn in CALLS:
                    marks = []
                    why = DISAGREEMENTS.get((iface, state, fn))
                    if why:
                        marks.append(pytest.mark.xfail(strict=True, reason=why))
                    yield pytest.param(name, iface, state, fn, marks=marks,
                                       id=f"{name}-{iface}-{state}-{fn.replace(' ', '_')}")


@pytest.mark.parametrize("name,iface,state,fn", list(_matrix()))
def test_state_machine(fmus, name, iface, state, fn):
    X = fmus[name]
    allowed = SPEC[fn][0 if iface == "cs" else 1]
    c = X.in_state(iface, state)
    try:
        n = len(X.records)
        s = CALLS[fn](X, c)
        new = X.records[n:]
        func = fn.split()[0]
        if state in allowed:
            assert s == OK, f"{func} in {state}: expected fmi3OK, got {s}; {new}"
            assert not [r for r in new if r[0] >= WARNING], new
        else:
            assert s == ERROR, f"{func} in {state}: expected fmi3Error, got {s}; {new}"
            errs = [r for r in new if r[0] == ERROR and r[1] == "logStatusError"]
            assert errs, f"{func} in {state}: no fmi3Error message logged: {new}"
            named = [r for r in errs if func in r[2]]
            assert named, f"no message names {func}: {errs}"
            if allowed:  # the interface has the function: the message names the state too
                assert any(_names_state(r[2], state) for r in named), \
                    f"no message names the state {state}: {named}"
        X.recovers(iface, c)
    finally:
        X.L.so.fmi3FreeInstance(c)


def test_spec_table_against_the_reference_fmus():
    """SPEC equals the Reference FMUs' masks except where REFERENCE_FMUS_DIFFER says why."""
    for fn, (cs, me) in SPEC.items():
        for iface, spec in (("cs", cs), ("me", me)):
            states = set(STATES[iface]) - {TERR}  # the Reference FMUs have no such state
            diff = (spec & states) ^ (REFERENCE_FMUS_MASKS[fn] & states)
            want = REFERENCE_FMUS_DIFFER.get((fn, iface), (set(), ""))[0] - {TERR}
            assert diff == want, (fn, iface, diff, want)


def test_exit_initialization_leads_to_the_state_of_the_interface(fmus):
    """2.3.3: fmi3ExitInitializationMode leads to Event Mode (Model Exchange) and to Step Mode
    (co-simulation with eventModeUsed = false): fmi3DoStep then works in co-simulation,
    fmi3UpdateDiscreteStates and fmi3EnterContinuousTimeMode in Model Exchange."""
    for X in fmus.values():
        c = X.in_state("cs", STEP)
        assert _do_step(X, c) == OK, X.L.log[-3:]
        X.L.so.fmi3FreeInstance(c)
        c = X.in_state("me", EVENT)
        X.event_iteration(c)
        X.ok("fmi3EnterContinuousTimeMode", c)
        assert _completed(X, c) == OK
        X.L.so.fmi3FreeInstance(c)


# ---------------------------------------------------------------------------------------------
# Model Exchange arguments, in Continuous-Time Mode


def _wrong_n(name, n):
    def f(X, c):
        k = n(X)
        return X.L.f(name, c, _dbl(k + 2), C.c_size_t(k)), (name, str(k))
    return f


def _null(name, n):
    def f(X, c):
        return X.L.f(name, c, None, C.c_size_t(n(X))), (name, "NULL")
    return f


def _set_time(t):
    def f(X, c):
        return X.L.f("fmi3SetTime", c, C.c_double(t)), ("fmi3SetTime",)
    return f


def _set_x_with(value):
    def f(X, c):
        x = (C.c_double * X.nx)(*([0.0] * X.nx))
        x[X.nx // 2] = value
        return X.L.f("fmi3SetContinuousStates", c, x, C.c_size_t(X.nx)), \
            ("fmi3SetContinuousStates", "finite")
    return f


def _completed_null(which):
    def f(X, c):
        b = C.c_bool(False)
        args = (None, C.byref(b)) if which == 0 else (C.byref(b), None)
        return X.L.f("fmi3CompletedIntegratorStep", c, C.c_bool(True), *args), \
            ("fmi3CompletedIntegratorStep", "NULL")
    return f


def _count_null(name):
    def f(X, c):
        return X.L.f(name, c, None), (name, "NULL")
    return f


NX = lambda X: X.nx  # noqa: E731
NZ = lambda X: X.nz  # noqa: E731
ARG_CASES = {
    # wrong lengths: nx - 1 and nx + 1 (nx = 62 for the plant, 0 for the controller: 1), and
    # nEventIndicators 1 (there are none)
    **{f"{f}_n_minus_1": (_wrong_n(f, lambda X: X.nx - 1), "plant") for f in [
        "fmi3GetContinuousStates", "fmi3SetContinuousStates",
        "fmi3GetContinuousStateDerivatives", "fmi3GetNominalsOfContinuousStates"]},
    **{f"{f}_n_plus_1": (_wrong_n(f, lambda X: X.nx + 1), None) for f in [
        "fmi3GetContinuousStates", "fmi3SetContinuousStates",
        "fmi3GetContinuousStateDerivatives", "fmi3GetNominalsOfContinuousStates"]},
    "fmi3GetEventIndicators_n_plus_1": (_wrong_n("fmi3GetEventIndicators", lambda X: X.nz + 1),
                                        None),
    # NULL arrays with a nonzero length (the right one for the plant)
    **{f"{f}_NULL": (_null(f, lambda X: max(X.nx, 1)), None) for f in [
        "fmi3GetContinuousStates", "fmi3SetContinuousStates",
        "fmi3GetContinuousStateDerivatives", "fmi3GetNominalsOfContinuousStates"]},
    "fmi3GetEventIndicators_NULL": (_null("fmi3GetEventIndicators", lambda X: X.nz + 1), None),
    # NULL output pointers
    "fmi3CompletedIntegratorStep_NULL_enterEventMode": (_completed_null(0), None),
    "fmi3CompletedIntegratorStep_NULL_terminateSimulation": (_completed_null(1), None),
    "fmi3GetNumberOfContinuousStates_NULL": (_count_null("fmi3GetNumberOfContinuousStates"),
                                             None),
    "fmi3GetNumberOfEventIndicators_NULL": (_count_null("fmi3GetNumberOfEventIndicators"), None),
    # the independent variable: NaN, infinite, before startTime (3.2.1: "time must be larger
    # or equal to startTime, ...")
    "fmi3SetTime_NaN": (_set_time(NAN), None),
    "fmi3SetTime_inf": (_set_time(INF), None),
    "fmi3SetTime_minus_inf": (_set_time(-INF), None),
    "fmi3SetTime_before_startTime": (_set_time(-1.0), None),
    # non-finite continuous states
    "fmi3SetContinuousStates_NaN": (_set_x_with(NAN), "plant"),
    "fmi3SetContinuousStates_inf": (_set_x_with(INF), "plant"),
    "fmi3SetContinuousStates_minus_inf": (_set_x_with(-INF), "plant"),
}


def _arg_params():
    for name in NAMES:
        for case, (_, only) in ARG_CASES.items():
            if only == "plant" and name != "VehiclePassenger":
                continue
            why = ARG_DISAGREEMENTS.get(case)
            marks = [pytest.mark.xfail(strict=True, reason=why)] if why else []
            yield pytest.param(name, case, marks=marks, id=f"{name}-{case}")


@pytest.mark.parametrize("name,case", list(_arg_params()))
def test_me_arguments(fmus, name, case):
    """fmi3Error naming the function and the problem (2.2.3: "When detecting illegal arguments
    ... the FMU must return fmi3Error"), and reset recovers."""
    X = fmus[name]
    c = X.in_state("me", CONT)
    try:
        n = len(X.records)
        s, needles = ARG_CASES[case][0](X, c)
        new = X.records[n:]
        assert s == ERROR, f"expected fmi3Error, got {s}; {new}"
        errs = [r for r in new if r[0] == ERROR and r[1] == "logStatusError"]
        assert any(all(w.lower() in r[2].lower() for w in needles) for r in errs), \
            f"no message names {needles}: {errs}"
        X.recovers("me", c)
    finally:
        X.L.so.fmi3FreeInstance(c)
