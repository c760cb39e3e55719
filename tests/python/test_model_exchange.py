"""The FMI 2.0 Model Exchange interfaces of VehiclePassenger.fmu and HinfController.fmu (the
same archives as their co-simulation interfaces).

* The archives validate, declare ModelExchange, the plant's 62 continuous states (state.*,
  der(state.*)) in its full-occupancy order, the controller none.
* The plant's directional derivatives are its exact Jacobian [A B; C D] and the
  ModelStructure declares every dependency that Jacobian has.
* fmpy's CVode run of the plant's ME interface agrees with its co-simulation interface over
  10 s (nonzero initial state, constant inputs: both represent them exactly).
* Nonzero start values of the states of an unoccupied seat make exitInitializationMode fail.
* The plant's sample-and-hold sensor.a1..4: time events at t0 + k*sensor_sample_period, the
  value a1..4 had at fmi2EnterEventMode (the left limit with the force held), constant between
  events; sensor_sample_period is ignored by the co-simulation interface.
* The controller's time events at t0 + k*sample_period, its inputs sampled at
  fmi2EnterEventMode, its outputs the co-simulation outputs one sample later.
* The closed loop through both ME interfaces (tests/cosim/me_master.py, the plant integrated
  by scipy's DOP853) agrees with the co-simulation Jacobi loop.
* 8 ME plant instances on 8 threads give the same bits as the same runs done serially.

The misuse of the ME functions (state machine, NULL arrays, wrong nx, non-finite values, ME
calls on a co-simulation instance) is in test_misuse_model_exchange.py (test_misuse_me) and
test_misuse_state.py (the me-on-cs cases).
"""
import math
import pathlib
import subprocess
import sys
import threading

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

TESTS = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TESTS))
sys.path.insert(0, str(TESTS / "misuse"))
import fmi2  # noqa: E402
from cosim import me_master  # noqa: E402
from fmi2 import ERROR, OK  # noqa: E402

BODY = ["zu1", "zu2", "zu3", "zu4", "zcg", "phi", "theta"]
PASSENGER = ["xb", "yb", "zb", "zh", "phih", "thetah"]
#: The plant's continuous states in their full-occupancy order.
STATE_ORDER = (BODY + [f"{n}_dot" for n in BODY]
               + [f"passenger{p}.{n}" for p in range(1, 5)
                  for n in PASSENGER + [f"{m}_dot" for m in PASSENGER]])
POSITIONS = BODY + [f"passenger{p}.{n}" for p in range(1, 5) for n in PASSENGER]
UNOCCUPIED = [n for n in STATE_ORDER if n.startswith(("passenger3.", "passenger4."))]


def _states(md):
    """The state variables in the order of ModelStructure/Derivatives (fmpy's parse)."""
    return [u.variable.derivative.name for u in md.derivatives]


# ---------------------------------------------------------------------------------------------
# (a) The archives

@pytest.mark.parametrize("which,nx", [("plant", 62), ("controller", 0)])
def test_archive_validates_and_declares_model_exchange(plant_fmu, controller_fmu, which, nx):
    path = plant_fmu if which == "plant" else controller_fmu
    r = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(path)],
                       capture_output=True, text=True)
    assert "No problems found" in r.stdout, r.stdout + r.stderr
    md = read_model_description(str(path))
    assert md.modelExchange is not None, "no ModelExchange element"
    assert md.coSimulation is not None, "the co-simulation interface must stay"
    expected = "VehiclePassenger" if which == "plant" else "HinfController"
    assert md.modelExchange.modelIdentifier == expected
    assert md.coSimulation.modelIdentifier == expected
    assert md.numberOfContinuousStates == nx == len(md.derivatives)
    assert md.numberOfEventIndicators == 0


def test_plant_states_and_derivatives(plant_fmu):
    md = read_model_description(str(plant_fmu))
    var = {v.name: v for v in md.modelVariables}
    assert md.modelExchange.providesDirectionalDerivative
    assert _states(md) == [f"state.{n}" for n in STATE_ORDER]
    for n in STATE_ORDER:
        s, d = var[f"state.{n}"], var[f"der(state.{n})"]
        assert (s.causality, s.variability, s.initial, s.type) == ("local", "continuous", "exact", "Real"), n
        assert float(s.start) == 0.0, n
        assert d.derivative is s, n
        assert d.type == "Real" and d.variability == "continuous", n
    assert [u.variable.name for u in md.derivatives] == [f"der(state.{n})" for n in STATE_ORDER]
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    states = set(_states(md))
    deps = {u.variable.derivative.name[len("state."):]: [d.name for d in u.dependencies]
            for u in md.derivatives}
    assert all(d in inputs or d in states for ds in deps.values() for d in ds), deps
    # d/dt position = velocity
    for p in POSITIONS:
        assert deps[p] == [f"state.{p}_dot"], (p, deps[p])
    # the road acts on the wheels (tyres), the actuators between body and wheels
    assert "zr1" in deps["zu1_dot"] and "F1" in deps["zu1_dot"], deps["zu1_dot"]
    assert "F1" in deps["zcg_dot"] and not {"zr1", "zr2", "zr3", "zr4"} & set(deps["zcg_dot"])
    # the sensor period
    sp = var["sensor_sample_period"]
    assert (sp.causality, sp.variability, sp.type, sp.unit) == ("parameter", "fixed", "Real", "s")
    assert float(sp.start) == 1e-3
    for v in ("seat3.occupied", "seat4.occupied"):
        assert var[v].start in ("false", "0", False), var[v].start


def test_plant_sampled_measurements_are_discrete(plant_fmu):
    """sensor.a1..4 change only at the sensor's time events (ME) / communication points (CS):
    discrete outputs; a1..a4 are continuous (y = Cx + Du)."""
    md = read_model_description(str(plant_fmu))
    var = {v.name: v for v in md.modelVariables}
    got = {f"sensor.a{i}": var[f"sensor.a{i}"].variability for i in range(1, 5)}
    assert got == {f"sensor.a{i}": "discrete" for i in range(1, 5)}, got
    assert all(var[f"a{i}"].variability == "continuous" for i in range(1, 5))


def _jacobian_inputs():
    rng = np.random.default_rng(11)
    x = rng.normal(size=62) * 1e-2
    occupied = np.array([not n.startswith(("passenger3.", "passenger4.")) for n in STATE_ORDER])
    return rng, x * occupied, occupied


def test_plant_directional_derivatives_are_the_exact_jacobian(plant_fmu):
    """In continuous-time mode: fmi2GetDirectionalDerivative of der(x) and of the continuous
    outputs w.r.t. the 62 states and the 8 inputs (unit seeds) is a matrix J with
    f(x, u) - f(0, 0) = J [x; u] (to rounding) at random points, the same J for a combined
    seed, zero rows for the unoccupied seats' derivatives, and every nonzero entry declared in
    the ModelStructure (Derivatives, Outputs)."""
    m = me_master.MEInstance(plant_fmu, "jacobian")
    try:
        md = m.md
        var = {v.name: v for v in md.modelVariables}
        states = _states(md)
        inputs = [v.name for v in md.modelVariables if v.causality == "input"]
        outputs = [u.variable.name for u in md.outputs
                   if u.variable.type == "Real" and u.variable.variability == "continuous"]
        ders = [u.variable.name for u in md.derivatives]
        unknowns, knowns = ders + outputs, states + inputs
        uvr = [var[n].valueReference for n in unknowns]
        kvr = [var[n].valueReference for n in knowns]
        m.fmu.setupExperiment(startTime=0.0)
        m.fmu.enterInitializationMode()
        m.fmu.exitInitializationMode()
        while m.new_discrete_states():
            pass
        m.fmu.enterContinuousTimeMode()

        def f(x, u):
            m.set(inputs, u)
            m.set_states(0.0, x)
            dx = m.rhs(0.0, x)
            return np.concatenate([dx, m.get(outputs)])

        rng, x1, occupied = _jacobian_inputs()
        u1 = rng.normal(size=len(inputs)) * np.array([1e-2] * 4 + [300.0] * 4)
        f0 = f(np.zeros(62), np.zeros(len(inputs)))
        J = np.column_stack([m.fmu.getDirectionalDerivative(uvr, [k], [1.0]) for k in kvr])
        assert J.shape == (len(unknowns), len(knowns)) and np.all(np.isfinite(J))
        worst = 0.0
        u2 = rng.normal(size=len(inputs)) * np.array([1e-3] * 4 + [50.0] * 4)
        for x, u in [(x1, u1), (rng.normal(size=62) * 1e-3 * occupied, u2)]:
            lin = J @ np.concatenate([x, u])
            got = f(x, u) - f0
            scale = np.maximum(np.abs(lin), np.abs(J) @ np.abs(np.concatenate([x, u])))
            err = np.abs(got - lin) / np.where(scale > 0, scale, 1.0)
            worst = max(worst, float(err.max()))
        assert worst < 1e-12, f"f(x, u) - f(0, 0) differs from J [x; u] by {worst:.2e} (relative)"
        seed = np.concatenate([x1, u1])
        combined = np.array(m.fmu.getDirectionalDerivative(uvr, kvr, list(seed)))
        assert np.allclose(combined, J @ seed, rtol=1e-12, atol=1e-12 * np.abs(J).max())
        # derivatives of an unoccupied seat's states: identically zero
        rows = [i for i, n in enumerate(states) if n[len("state."):] in UNOCCUPIED]
        assert len(rows) == 24 and not np.any(J[rows]), "unoccupied seats' derivatives move"
        # every structural nonzero is declared
        declared = {u.variable.name: {d.name for d in u.dependencies}
                    for u in list(md.derivatives) + list(md.outputs)}
        missing = [(unknowns[i], knowns[j]) for i, j in zip(*np.nonzero(J))
                   if knowns[j] not in declared[unknowns[i]]]
        assert not missing, f"{len(missing)} undeclared dependencies, e.g. {missing[:5]}"
        # the outputs are not trivially constant: a1 depends on states and on F1
        a1 = unknowns.index("a1")
        assert np.any(J[a1, :62]) and J[a1, knowns.index("F1")] != 0
    finally:
        m.free()


# ---------------------------------------------------------------------------------------------
# (b) ME through fmpy's CVode against the co-simulation interface

#: nonzero initial state (start values of the states) and constant inputs, which the ME and the
#: co-simulation interface both represent exactly
START = {"state.zcg": 0.01, "state.phi": 0.005, "state.theta": -0.004,
         "state.passenger1.zh": 0.001, "F1": 500.0, "zr2": 0.01}
COMPARED = ["a1", "cog.az", "head1.az", "zs1", "zt2"]


def _me_vs_cs(plant_fmu, stop_time, rtol, sensor_period):
    start = dict(START, sensor_sample_period=sensor_period)
    common = dict(start_values=start, output=COMPARED, stop_time=stop_time, output_interval=1e-3)
    me = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=rtol, record_events=False, **common)
    cs = simulate_fmu(str(plant_fmu), fmi_type="CoSimulation", step_size=1e-3, **common)
    n = int(round(stop_time / 1e-3)) + 1
    assert len(me) == len(cs) == n, (len(me), len(cs), n)
    assert np.allclose(me["time"], cs["time"], rtol=0, atol=1e-9)
    rel = {}
    for name in COMPARED:
        scale = np.max(np.abs(cs[name]))
        assert scale > 0 and np.all(np.isfinite(me[name])), name
        rel[name] = float(np.max(np.abs(me[name] - cs[name])) / scale)
    worst = max(rel, key=rel.get)
    msg = (f"ME (CVode rtol {rtol:g}, sensor_sample_period {sensor_period:g}) vs CS over "
           f"{stop_time:g} s: worst {worst} {rel[worst]:.2e}; "
           + ", ".join(f"{k} {v:.1e}" for k, v in rel.items()))
    print("\n" + msg)
    return cs, rel[worst], msg


def test_me_cvode_agrees_with_co_simulation(plant_fmu):
    """fmpy's simulate_fmu, ModelExchange with CVode (relative tolerance 1e-8, output every
    1 ms) against CoSimulation (steps of 1 ms, exact discretization) over 10 s: every compared
    output within 1e-6 of its largest |value|. The sensor's time events are off
    (sensor_sample_period = 0; the compared outputs do not depend on them): fmpy restarts CVode
    at every event, and 10^4 restarts at order 1 cost 20 times the run time and accumulate
    integration error (see the next test)."""
    cs, worst, msg = _me_vs_cs(plant_fmu, 10.0, 1e-8, 0.0)
    assert worst < 1e-6, msg
    # the initial state and the inputs move the car: not a trivially zero response
    assert np.max(np.abs(cs["head1.az"])) > 0.05 and np.max(np.abs(cs["a1"])) > 0.05
    assert abs(cs["zs1"][0]) > 1e-3


def test_me_cvode_with_sensor_events_agrees_with_co_simulation(plant_fmu):
    """The same with the sensor's time events every 1 ms (the default sensor_sample_period)
    over 1 s: CVode restarted at each of the 1000 events, relative tolerance 1e-10 (the
    integration error after the restarts scales with it: with 1e-8 it is several 1e-6), within
    1e-6."""
    _, worst, msg = _me_vs_cs(plant_fmu, 1.0, 1e-10, 1e-3)
    assert worst < 1e-6, msg


@pytest.mark.parametrize("fmu_type", [fmi2.CO_SIMULATION, fmi2.MODEL_EXCHANGE], ids=["CS", "ME"])
def test_state_start_values(plant_fmu, tmp_path, fmu_type):
    """A state's start value is set with fmi2SetReal when instantiated or in initialization
    mode and is the state after initialization; a nonzero start of a state of an unoccupied
    seat (3 and 4 by default) makes fmi2ExitInitializationMode fail, a zero one does not, and
    once the seat is occupied its states take start values."""
    fmu = fmi2.FMU(plant_fmu, tmp_path / "fmu")
    i = fmu.instantiate("starts", fmu_type=fmu_type)
    assert i.c, i.log_text()
    assert i.setup() == OK
    assert i.set_real(["state.zcg"], [0.02]) == OK, i.log_text()  # instantiated
    assert i.enter() == OK
    assert i.set_real(["state.passenger2.thetah_dot", "state.passenger3.zb"], [0.3, 0.0]) == OK
    assert i.exit() == OK, i.log_text()
    s, v = i.get_real(["state.zcg", "state.passenger2.thetah_dot", "state.passenger3.zb"])
    assert s == OK and v == [0.02, 0.3, 0.0], v
    if fmu_type == fmi2.MODEL_EXCHANGE:
        s, x = i.get_continuous_states(62)
        assert s == OK
        want = [0.0] * 62
        want[STATE_ORDER.index("zcg")] = 0.02
        want[STATE_ORDER.index("passenger2.thetah_dot")] = 0.3
        assert x == want, [(STATE_ORDER[k], a) for k, a in enumerate(x) if a != want[k]]
    i.free()

    for name in ("state.passenger3.zb", "state.passenger4.thetah_dot"):
        i = fmu.instantiate("unoccupied", fmu_type=fmu_type)
        assert i.setup() == OK and i.enter() == OK
        assert i.set_real([name], [0.01]) == OK, i.log_text()
        m = i.mark()
        assert i.exit() == ERROR, i.log_text()
        recs = [r for r in i.since(m) if r.status == ERROR]
        assert recs and any("fmi2ExitInitializationMode" in r.message and
                            any(w in r.message for w in ("passenger3", "passenger4", "seat3", "seat 3", "seat4", "seat 4"))
                            for r in recs), i.log_text()
        i.free()

    i = fmu.instantiate("occupied3", fmu_type=fmu_type)
    assert i.setup() == OK and i.set_boolean(["seat3.occupied"], [True]) == OK and i.enter() == OK
    assert i.set_real(["state.passenger3.zb"], [0.01]) == OK
    assert i.exit() == OK, i.log_text()
    assert i.get_real(["state.passenger3.zb"]) == (OK, [0.01])
    i.free()
    fmu.cleanup()


# ---------------------------------------------------------------------------------------------
# Integration helpers on the raw binding (fmi2.Instance): RK4 with time events

def _me_init(inst, params=None, start=0.0):
    assert inst.c, inst.log_text()
    assert inst.setup(start) == OK and inst.enter() == OK, inst.log_text()
    if params:
        assert inst.set_real(list(params), list(params.values())) == OK, inst.log_text()
    assert inst.exit() == OK, inst.log_text()
    s, info = inst.event_iteration()
    assert s == OK, inst.log_text()
    assert inst.enter_continuous_time_mode() == OK, inst.log_text()
    return info


def _rhs(inst, nx, t, x):
    assert inst.set_time(t) == OK and inst.set_continuous_states(x.tolist()) == OK, inst.log_text()
    s, dx = inst.get_derivatives(nx)
    assert s == OK, inst.log_text()
    return np.array(dx)


def _rk4(inst, nx, t, x, h):
    k1 = _rhs(inst, nx, t, x)
    k2 = _rhs(inst, nx, t + h / 2, x + h / 2 * k1)
    k3 = _rhs(inst, nx, t + h / 2, x + h / 2 * k2)
    k4 = _rhs(inst, nx, t + h, x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _finish_step(inst, t, x):
    assert inst.set_time(t) == OK and inst.set_continuous_states(x.tolist()) == OK, inst.log_text()
    s, event, terminate = inst.completed_integrator_step()
    assert s == OK and (event, terminate) == (0, 0), (s, event, terminate, inst.log_text())


# ---------------------------------------------------------------------------------------------
# The plant's sample-and-hold sensor

@pytest.mark.parametrize("t0,period", [(0.0, 1e-3), (0.25, 2e-3)])
def test_plant_sensor_samples_left_limit_at_time_events(plant_fmu, tmp_path, t0, period):
    """ME plant, nonzero initial state, F1 changed at every event after fmi2EnterEventMode:
    the time events are at t0 + k*sensor_sample_period; at each, sensor.a1..4 become a1..a4 as
    they were at fmi2EnterEventMode (the left limit, with the old force), and stay constant in
    continuous-time mode until the next event; at t0 they are a1..a4 at
    fmi2ExitInitializationMode."""
    fmu = fmi2.FMU(plant_fmu, tmp_path / "fmu")
    i = fmu.instantiate("sensor", fmu_type=fmi2.MODEL_EXCHANGE)
    a, sens = ["a1", "a2", "a3", "a4"], ["sensor.a1", "sensor.a2", "sensor.a3", "sensor.a4"]
    assert i.setup(t0) == OK and i.enter() == OK
    assert i.set_real(["sensor_sample_period", "state.zcg", "state.phi", "F1"],
                      [period, 0.01, 0.004, 200.0]) == OK
    assert i.exit() == OK, i.log_text()
    a_exit = np.array(i.get_real(a)[1])
    assert np.any(a_exit != 0)
    s, info = i.event_iteration()
    assert s == OK and info.nextEventTimeDefined, i.log_text()
    assert np.array_equal(i.get_real(sens)[1], a_exit), "sensor.a at t0 is not a at initialization"
    assert i.enter_continuous_time_mode() == OK
    s, x = i.get_continuous_states(62)
    x, t = np.array(x), t0
    held = np.array(i.get_real(sens)[1])
    n_sub, worst, exact = 4, 0.0, True
    for k in range(1, 41):
        te = info.nextEventTime
        assert abs(te - (t0 + k * period)) <= 1e-12 * max(1.0, abs(te)), (k, te, t0 + k * period)
        h = (te - t) / n_sub
        for j in range(n_sub):
            t_next = te if j == n_sub - 1 else t + h
            x = _rk4(i, 62, t, x, t_next - t)
            t = t_next
            _finish_step(i, t, x)
            # between events the sensor holds its value
            assert np.array_equal(i.get_real(sens)[1], held), (k, j)
        a_left = np.array(i.get_real(a)[1])
        assert i.enter_event_mode() == OK
        # the input changes after fmi2EnterEventMode: the sample is still the left limit
        assert i.set_real(["F1"], [200.0 + 50.0 * (-1) ** k * k]) == OK
        s, info = i.event_iteration()
        assert s == OK and info.nextEventTimeDefined, i.log_text()
        held = np.array(i.get_real(sens)[1])
        d = np.abs(held - a_left) / np.maximum(np.abs(a_left), 1e-300)
        worst = max(worst, float(d.max()))
        exact = exact and np.array_equal(held, a_left)
        assert np.all(d <= 1e-12), (k, held, a_left)
        # a1 has direct feedthrough from F1: after the event it differs from its left limit
        assert i.get_real(["a1"])[1][0] != a_left[0]
        assert i.enter_continuous_time_mode() == OK
    print(f"\nsensor.a vs a(t_k^-) at 40 events: max relative difference {worst:.1e}"
          f" ({'bit-identical' if exact else 'not bit-identical'})")
    i.free()
    fmu.cleanup()


def test_plant_sensor_period_zero_disables_events_and_cs_ignores_the_period(plant_fmu, tmp_path):
    fmu = fmi2.FMU(plant_fmu, tmp_path / "fmu")
    i = fmu.instantiate("noevents", fmu_type=fmi2.MODEL_EXCHANGE)
    info = _me_init(i, {"sensor_sample_period": 0.0})
    assert not info.nextEventTimeDefined, info.nextEventTime
    i.free()
    runs = []
    for period in (None, 0.0, 7e-3):
        c = fmu.instantiate("cs", fmu_type=fmi2.CO_SIMULATION)
        assert c.init({"sensor_sample_period": period, "state.zcg": 0.01} if period is not None
                      else {"state.zcg": 0.01}) == OK, c.log_text()
        ys = []
        for k in range(50):
            assert c.set_real(["F1"], [100.0 * math.sin(0.3 * k)]) == OK
            assert c.step(k * 1e-3, 1e-3) == OK, c.log_text()
            s, y = c.get_real(["sensor.a1", "sensor.a2", "a1", "a2"])
            # co-simulation: sensor.a = a at the end of every communication step
            assert s == OK and all(math.isclose(y[j], y[j + 2], rel_tol=1e-12) for j in (0, 1)), (k, y)
            ys.append(y)
        runs.append(ys)
        c.free()
    assert runs[0] == runs[1] == runs[2], "sensor_sample_period changes the co-simulation run"
    fmu.cleanup()


# ---------------------------------------------------------------------------------------------
# The controller's sampling

@pytest.mark.parametrize("design", ["Passenger", "SeatPosition", "VehicleCoG", "Occupants"])
def test_controller_me_outputs_are_the_cs_outputs_one_sample_later(controller_fmu, tmp_path, design):
    """The same input sequence u_k to a CS instance (u_k set, doStep(t_k, T), F_cs[k] read) and
    to an ME instance (u_k set before fmi2EnterEventMode at t_k, garbage set after it before
    fmi2NewDiscreteStates, F_me[k] read after the event iteration), start time 0.5 s: time
    events exactly at t0 + k*T, F_me[0] = 0 and F_me[k] = F_cs[k-1]; extra event iterations at
    a sample instant or between two change nothing."""
    fmu = fmi2.FMU(controller_fmu, tmp_path / "fmu")
    md = fmu.md
    items = ["Passenger", "SeatPosition", "VehicleCoG", "Occupants"]
    T = float(md.variables["sample_period"].start)
    # the Passenger controller is open-loop unstable (it grows by about 1.9 per sample driven
    # open loop); 150 samples stay far from overflow
    t0, n = 0.5, 150
    u_in, f_out = ["a1", "a2", "a3", "a4"], ["F1", "F2", "F3", "F4"]
    rng = np.random.default_rng(5)
    u = rng.normal(size=(n, 4)) * 0.3

    cs = fmu.instantiate("cs", fmu_type=fmi2.CO_SIMULATION)
    assert cs.setup(t0) == OK and cs.set_integer(["design"], [items.index(design) + 1]) == OK
    assert cs.enter() == OK and cs.exit() == OK, cs.log_text()
    f_cs = np.zeros((n, 4))
    for k in range(n):
        assert cs.set_real(u_in, u[k]) == OK
        assert cs.step(t0 + k * T, T) == OK, cs.log_text()
        f_cs[k] = cs.get_real(f_out)[1]
    cs.free()

    me = fmu.instantiate("me", fmu_type=fmi2.MODEL_EXCHANGE)
    assert me.setup(t0) == OK and me.set_integer(["design"], [items.index(design) + 1]) == OK
    assert me.enter() == OK
    assert me.set_real(u_in, u[0]) == OK  # sampled at fmi2ExitInitializationMode
    assert me.exit() == OK, me.log_text()
    assert me.set_real(u_in, [1e3] * 4) == OK  # after the sampling: must not matter
    s, info = me.event_iteration()
    assert s == OK, me.log_text()
    f_me = np.zeros((n, 4))
    f_me[0] = me.get_real(f_out)[1]
    assert me.enter_continuous_time_mode() == OK
    for k in range(1, n):
        tk = t0 + k * T
        assert info.nextEventTimeDefined and abs(info.nextEventTime - tk) <= 1e-12, (k, info.nextEventTime, tk)
        if k % 7 == 3:
            # an event between two samples changes nothing
            assert me.set_time(tk - T / 2) == OK and me.enter_event_mode() == OK
            before = me.get_real(f_out)[1]
            s, mid = me.event_iteration()
            assert s == OK and me.get_real(f_out)[1] == before
            assert mid.nextEventTimeDefined and abs(mid.nextEventTime - tk) <= 1e-12
            assert me.enter_continuous_time_mode() == OK
        assert me.set_time(tk) == OK
        assert me.set_real(u_in, u[k]) == OK
        s, ev, term = me.completed_integrator_step()
        assert s == OK and (ev, term) == (0, 0)
        assert me.enter_event_mode() == OK
        assert me.set_real(u_in, [1e3] * 4) == OK  # after fmi2EnterEventMode: must not matter
        s, info = me.event_iteration()
        assert s == OK, me.log_text()
        f_me[k] = me.get_real(f_out)[1]
        if k % 11 == 5:
            # a second event iteration at the same instant does not sample again
            assert me.enter_continuous_time_mode() == OK and me.enter_event_mode() == OK
            s, again = me.event_iteration()
            assert s == OK and me.get_real(f_out)[1] == list(f_me[k])
            assert abs(again.nextEventTime - info.nextEventTime) <= 1e-12
        assert me.enter_continuous_time_mode() == OK
    me.free()
    fmu.cleanup()

    assert np.all(f_me[0] == 0.0), f_me[0]
    assert np.all(np.isfinite(f_cs)) and np.max(np.abs(f_cs)) > 1.0, "the controller acts"
    # relative to each sample's largest |F| (the unstable design's forces grow over the run)
    row = np.max(np.abs(f_cs[:-1]), axis=1, keepdims=True)
    rel = float(np.max(np.abs(f_me[1:] - f_cs[:-1]) / np.where(row > 0, row, 1.0)))
    exact = np.array_equal(f_me[1:], f_cs[:-1])
    print(f"\n{design}: ME F[k] vs CS F[k-1] over {n} samples: {rel:.1e}"
          f" ({'bit-identical' if exact else 'not bit-identical'})")
    assert rel < 1e-12, f"{design}: ME outputs differ from the CS outputs one sample later by {rel:.2e}"


# ---------------------------------------------------------------------------------------------
# (c) The closed loop through both ME interfaces against the co-simulation Jacobi loop

RTOL, ATOL = 1e-10, 1e-12
#: The co-simulation plant is exact (zero-order-hold discretization); the ME loop differs by
#: the integration error of DOP853 (local relative error about RTOL per 1 ms interval),
#: carried by the stable closed loop: at most the sum of the loop's impulse response, which
#: decays within about 1 s (~1000 samples), so below 1e3 * RTOL; a factor 10 of margin.
LOOP_TOL = 1e4 * RTOL


def _road(n, seed=3):
    """Piecewise-constant road steps of a few mm, changing at sample instants (each wheel on
    its own schedule); 0 at t0."""
    rng = np.random.default_rng(seed)
    road = np.zeros((n, 4))
    for w, every in enumerate((97, 131, 173, 211)):
        levels = rng.uniform(-5e-3, 5e-3, size=n // every + 1)
        road[:, w] = levels[np.arange(n) // every]
        road[:every // 2, w] = 0.0
    return road


@pytest.fixture(scope="module")
def cs_loops(plant_fmu, controller_fmu):
    """The co-simulation Jacobi loop of a design over 2 s of the road (computed once)."""
    cache = {}

    def get(design):
        if design not in cache:
            road = _road(2000)
            rec = ("a1", "head1.az", "zs1", "cog.az")
            cache[design] = road, me_master.run_cs_loop(plant_fmu, controller_fmu, road, design,
                                                        record=rec)
        return cache[design]
    return get


@pytest.mark.parametrize("design,wiring", [("Passenger", "a"), ("Passenger", "sensor"),
                                           ("Occupants", "a")])
def test_me_closed_loop_matches_co_simulation(plant_fmu, controller_fmu, cs_loops, design, wiring):
    """2 s of the loop on a piecewise-constant road: the forces, a1, head1.az, zs1, cog.az and
    sensor.a1..4 at every sample instant agree with the co-simulation Jacobi loop within
    LOOP_TOL of their largest |value|; every event is a sample instant of both FMUs."""
    road, cs = cs_loops(design)
    me = me_master.run_me_loop(plant_fmu, controller_fmu, road, design, wiring=wiring,
                               record=cs.names, rtol=RTOL, atol=ATOL)
    n = len(road)
    assert me.stats["events"] == n and me.stats["off_grid_events"] == 0, me.stats
    assert np.allclose(me.times, cs.times, rtol=0, atol=1e-12)
    cols = {f"F{j + 1}": (me.force[:, j], cs.force[:, j]) for j in range(4)}
    cols.update({nm: (me.y[:, j], cs.y[:, j]) for j, nm in enumerate(cs.names)})
    cols.update({f"sensor.a{j + 1}": (me.sensor[:, j], cs.sensor[:, j]) for j in range(4)})
    rel = {}
    for nm, (a, b) in cols.items():
        scale = np.max(np.abs(b))
        assert scale > 0 and np.all(np.isfinite(a)), nm
        rel[nm] = float(np.max(np.abs(a - b)) / scale)
    worst = max(rel, key=rel.get)
    rms_f = float(np.sqrt(np.mean(cs.force ** 2)))
    msg = (f"{design} ME loop ({wiring} wiring, DOP853 rtol {RTOL:g} atol {ATOL:g}) vs CS Jacobi loop, "
           f"{n} samples: worst {worst} {rel[worst]:.2e} (tolerance {LOOP_TOL:.0e}); "
           + ", ".join(f"{k} {v:.1e}" for k, v in rel.items())
           + f"; {me.stats['rhs']} derivative calls, {me.stats['newDiscreteStates']} "
             f"fmi2NewDiscreteStates calls; RMS force {rms_f:.1f} N")
    print("\n" + msg)
    assert rel[worst] < LOOP_TOL, msg
    assert rms_f > 1.0, "the controller acts"
    # the force at t0 is 0, the first one computed acts from t1
    assert np.all(me.force[0] == 0.0) and np.all(cs.force[0] == 0.0)


# ---------------------------------------------------------------------------------------------
# (e) Threads

N_THREADS, N_STEPS, H_STEP = 8, 600, 2.5e-4
THREAD_REC = ["a1", "head1.az", "zt1", "sensor.a1", "sensor.a3"]


def _me_trajectory(inst, phase):
    """RK4 with steps of H_STEP through the ME interface, the inputs (phase-shifted sinusoids)
    set at the start of each step, the sensor's time events handled at their times; the
    recorded outputs and all states every 4 steps."""
    info = _me_init(inst, {"state.zcg": 0.005 * math.cos(phase)})
    s, x = inst.get_continuous_states(62)
    assert s == OK
    x, t = np.array(x), 0.0
    out = []
    for k in range(N_STEPS):
        tk = (k + 1) * H_STEP
        assert inst.set_real(["zr1", "zr3", "F2"],
                             [0.004 * math.sin(2 * math.pi * 3.1 * t + phase),
                              0.003 * math.sin(2 * math.pi * 1.7 * t + 2 * phase),
                              150.0 * math.sin(2 * math.pi * 5.3 * t + 0.5 * phase)]) == OK
        while t < tk - 1e-9 * H_STEP:
            te = info.nextEventTime if info.nextEventTimeDefined else math.inf
            t_next = te if te <= tk + 1e-9 * H_STEP else tk
            x = _rk4(inst, 62, t, x, t_next - t)
            t = t_next
            _finish_step(inst, t, x)
            if te <= t + 1e-9 * H_STEP:
                assert inst.enter_event_mode() == OK
                s, info = inst.event_iteration()
                assert s == OK, inst.log_text()
                assert inst.enter_continuous_time_mode() == OK
        if k % 4 == 3:
            s, y = inst.get_real(THREAD_REC)
            assert s == OK
            out.append(y + x.tolist())
    assert inst.terminate() == OK
    return out


def test_me_threads_bit_identical_to_serial(plant_fmu, tmp_path):
    """8 ME plant instances on 8 Python threads (ctypes releases the GIL in the FMU's calls),
    each its own phase of the inputs, against the same 8 runs done serially: bit-identical."""
    fmu = fmi2.FMU(plant_fmu, tmp_path / "fmu")
    serial = []
    for p in range(N_THREADS):
        i = fmu.instantiate(f"serial{p}", fmu_type=fmi2.MODEL_EXCHANGE)
        serial.append(_me_trajectory(i, p))
        i.free()
    insts = [fmu.instantiate(f"thread{p}", fmu_type=fmi2.MODEL_EXCHANGE) for p in range(N_THREADS)]
    results, failures = [None] * N_THREADS, []
    barrier = threading.Barrier(N_THREADS)

    def work(p):
        try:
            barrier.wait()
            results[p] = _me_trajectory(insts[p], p)
        except BaseException as e:  # noqa: BLE001 - reported below
            failures.append((p, repr(e)))

    threads = [threading.Thread(target=work, args=(p,)) for p in range(N_THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not failures, failures
    for p in range(N_THREADS):
        assert results[p] == serial[p], f"thread {p} differs from its serial run"
        assert not [r for r in insts[p].log if r.status >= ERROR], insts[p].log_text()
    assert serial[0] != serial[1], "different phases give different runs"
    assert all(math.isfinite(v) for v in serial[0][-1]) and any(v != 0 for v in serial[0][-1][:3])
    # the sensor's time events happened: sensor.a1 took several values
    assert len({row[3] for row in serial[0]}) > 10
    for i in insts:
        i.free()
    fmu.cleanup()
