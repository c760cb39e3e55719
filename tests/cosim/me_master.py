"""A Model Exchange master for the paper's closed loop, and the co-simulation loop it is
compared with.

``run_me_loop``: VehiclePassenger and HinfController instantiated through their Model
Exchange interfaces (fmpy's ``FMU2Model``). Between events the plant's continuous states are
integrated with scipy's ``solve_ivp`` through fmi2SetTime/fmi2SetContinuousStates/
fmi2GetDerivatives, each interval ending exactly at the next time event (the earliest
nextEventTime of both FMUs). At every event: fmi2EnterEventMode, then fmi2NewDiscreteStates
on both FMUs, the values exchanged (road, plant F <- controller F, controller a <- plant), and
again until no FMU needs new discrete states and no exchanged value changed; then
fmi2EnterContinuousTimeMode. The road is piecewise constant: sample k is set at the event at
t_k.

The controller samples its inputs as they are at its fmi2EnterEventMode (at t0: at its
fmi2ExitInitializationMode) and its outputs over [t_k, t_k+1) are the force computed at the
previous sample: F over [t_k, t_k+1) = K(a_in(t_k-1)). The co-simulation Jacobi loop gives
the controller the plant's sensor.a at t_k-1, i.e. a(t_k-1^-), the plant's accelerations at
the end of the step with the force held over it. Two wirings of the ME loop give the
controller that same value:

* ``wiring="a"``: the controller reads the plant's continuous outputs a1..a4, set from their
  left limits a(t_k^-) before both FMUs enter event mode (the plant's own sample-and-hold
  sensor.a is not used).
* ``wiring="sensor"``: the controller reads the plant's sensor.a1..4 as the co-simulation loop
  does; the plant's event is handled first (its fmi2NewDiscreteStates sets sensor.a =
  a(t_k^-)), then the controller's inputs are set and it enters event mode.

(Setting the controller's inputs from sensor.a *before* the plant's event would hand it
a(t_k-1^-) at t_k: one sample more of loop delay than the co-simulation loop.)

``run_cs_loop``: the co-simulation Jacobi loop with fmpy's ``FMU2Slave`` (the one of
suspension_tools.cosim ``run_loop``): at each communication point t_k read every output, set
road[k], plant F <- controller F, controller a <- plant sensor.a, then step both by the
sample period.

Both record, at each sample instant t_k after the exchange, the plant outputs ``record``
(right limits: with the new force), the forces applied over [t_k, t_k+1) and the plant's
sensor.a1..4.
"""
from __future__ import annotations

import ctypes
import pathlib
import shutil
import tempfile
from dataclasses import dataclass, field

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent

A_OUT = ["a1", "a2", "a3", "a4"]
SENSOR = ["sensor.a1", "sensor.a2", "sensor.a3", "sensor.a4"]
F_NAMES = ["F1", "F2", "F3", "F4"]
ZR = ["zr1", "zr2", "zr3", "zr4"]
WIRINGS = ("a", "sensor")


def set_start_values(fmu, md, values):
    """Sets {name: value} through fmi2SetReal/Integer/Boolean (an enumeration by item name or
    value)."""
    var = {v.name: v for v in md.modelVariables}
    for name, value in (values or {}).items():
        v = var[name]
        if v.type == "Real":
            fmu.setReal([v.valueReference], [float(value)])
        elif v.type == "Boolean":
            fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            if v.type == "Enumeration" and isinstance(value, str):
                value = [it.name for it in v.declaredType.items].index(value) + 1
            fmu.setInteger([v.valueReference], [int(value)])


class MEInstance:
    """One FMU instantiated for Model Exchange with fmpy's FMU2Model (fmpy raises on any
    status above fmi2Warning), with name-based access and preallocated state buffers."""

    def __init__(self, path, name):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Model
        self.md = read_model_description(str(path))
        if self.md.modelExchange is None:
            raise AssertionError(f"{path} has no ModelExchange interface")
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.dir = extract(str(path), unzipdir=tempfile.mkdtemp(prefix=f"{name}-me-"))
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.modelExchange.modelIdentifier,
                             instanceName=name)
        self.fmu.instantiate()
        self.nx = self.md.numberOfContinuousStates
        self.x = np.zeros(max(self.nx, 1))
        self.dx = np.zeros(max(self.nx, 1))
        P = ctypes.POINTER(ctypes.c_double)
        self._px = self.x.ctypes.data_as(P)
        self._pdx = self.dx.ctypes.data_as(P)
        self.next_event = None  # nextEventTime of the last fmi2NewDiscreteStates, or None
        self.values_changed = False
        self.n_rhs = 0

    def get(self, names):
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def set(self, names, values):
        self.fmu.setReal([self.vr[n] for n in names], [float(v) for v in values])

    def states(self):
        self.fmu.fmi2GetContinuousStates(self.fmu.component, self._px, self.nx)
        return self.x[:self.nx].copy()

    def set_states(self, t, x):
        self.fmu.fmi2SetTime(self.fmu.component, t)
        if self.nx:
            self.x[:self.nx] = x
            self.fmu.fmi2SetContinuousStates(self.fmu.component, self._px, self.nx)

    def rhs(self, t, x):
        """dx/dt at (t, x) with the inputs as they are set."""
        self.set_states(t, x)
        self.fmu.fmi2GetDerivatives(self.fmu.component, self._pdx, self.nx)
        self.n_rhs += 1
        return self.dx[:self.nx].copy()

    def new_discrete_states(self):
        """One fmi2NewDiscreteStates; returns newDiscreteStatesNeeded and keeps the next event
        time."""
        need, terminate, _, values_changed, defined, t_next = self.fmu.newDiscreteStates()
        if terminate:
            raise AssertionError(f"{self.fmu.instanceName} asked to terminate the simulation")
        self.values_changed = values_changed
        self.next_event = t_next if defined else None
        return need

    def completed_step(self):
        """fmi2CompletedIntegratorStep (called whether or not the FMU declares
        completedIntegratorStepNotNeeded): True if it asks for an event."""
        event, terminate = self.fmu.completedIntegratorStep()
        if terminate:
            raise AssertionError(f"{self.fmu.instanceName} asked to terminate the simulation")
        return event

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


@dataclass
class LoopRecord:
    names: list[str]           # the recorded plant outputs
    y: np.ndarray              # (n, len(names)): plant outputs at t_k after the exchange
    force: np.ndarray          # (n, 4): F over [t_k, t_k+1)
    sensor: np.ndarray         # (n, 4): the plant's sensor.a1..4 at t_k after the exchange
    times: np.ndarray          # (n,): t_k
    a_left: np.ndarray | None = None  # (n, 4): a1..a4 at t_k^- (ME only)
    stats: dict = field(default_factory=dict)


def _exchange(plant, ctl, zr, wiring):
    """Sets the road sample, plant F <- controller F and controller a <- plant (a or
    sensor.a); returns True if any of these inputs changed."""
    f = ctl.get(F_NAMES)
    a = plant.get(A_OUT if wiring == "a" else SENSOR)
    old = np.concatenate([plant.get(ZR), plant.get(F_NAMES), ctl.get(["a1", "a2", "a3", "a4"])])
    plant.set(ZR, zr)
    plant.set(F_NAMES, f)
    ctl.set(["a1", "a2", "a3", "a4"], a)
    return not np.array_equal(old, np.concatenate([zr, f, a]))


def _iterate(plant, ctl, zr, wiring, need=(True, True), max_iterations=20):
    """The event iteration: fmi2NewDiscreteStates on each FMU that needs it, the exchange,
    again until no FMU needs new discrete states and no exchanged value changed. Returns the
    number of fmi2NewDiscreteStates calls."""
    need_p, need_c = need
    calls = 0
    for _ in range(max_iterations):
        if need_p:
            need_p = plant.new_discrete_states()
            calls += 1
        if need_c:
            need_c = ctl.new_discrete_states()
            calls += 1
        changed = _exchange(plant, ctl, zr, wiring)
        if not (need_p or need_c or changed):
            return calls
        # an input changed: both FMUs see one more fmi2NewDiscreteStates at this instant
        need_p, need_c = need_p or changed, need_c or changed
    raise AssertionError(f"event iteration did not converge in {max_iterations} rounds")


def run_me_loop(plant_fmu, controller_fmu, road, design="Passenger", wiring="a",
                record=("a1", "head1.az", "zs1", "cog.az"), method="DOP853", rtol=1e-10,
                atol=1e-12, plant_params=None, controller_params=None, sample_period=None):
    """The ME closed loop over len(road) samples (road: (N, 4), sample k held over
    [t_k, t_k+1)). sample_period None: the controller's sample_period start value, also set as
    the plant's sensor_sample_period. Returns a LoopRecord (with a_left)."""
    from scipy.integrate import solve_ivp
    if wiring not in WIRINGS:
        raise ValueError(f"wiring {wiring!r}: one of {WIRINGS}")
    road = np.asarray(road, dtype=float)
    n = len(road)
    plant = MEInstance(plant_fmu, "plant")
    ctl = MEInstance(controller_fmu, "controller")
    try:
        cvar = {v.name: v for v in ctl.md.modelVariables}
        T = float(sample_period or cvar["sample_period"].start)
        t0 = 0.0
        for m in (plant, ctl):
            m.fmu.setupExperiment(startTime=t0)
        set_start_values(plant.fmu, plant.md, {"sensor_sample_period": T, **(plant_params or {})})
        cparams = {"design": design, **(controller_params or {})}
        if sample_period is not None:
            cparams["sample_period"] = T
        set_start_values(ctl.fmu, ctl.md, cparams)
        for m in (plant, ctl):
            m.fmu.enterInitializationMode()
        plant.set(ZR, road[0])
        plant.fmu.exitInitializationMode()
        # the controller samples its inputs at its fmi2ExitInitializationMode
        ctl.set(["a1", "a2", "a3", "a4"], plant.get(A_OUT if wiring == "a" else SENSOR))
        ctl.fmu.exitInitializationMode()
        nds = _iterate(plant, ctl, road[0], wiring)
        for m in (plant, ctl):
            m.fmu.enterContinuousTimeMode()

        names = list(record)
        y = np.zeros((n, len(names)))
        force, sensor, a_left = np.zeros((n, 4)), np.zeros((n, 4)), np.zeros((n, 4))
        times = np.zeros(n)
        y[0], force[0], sensor[0] = plant.get(names), ctl.get(F_NAMES), plant.get(SENSOR)
        a_left[0] = np.nan
        x = plant.states()
        t = t0
        n_intervals, n_events, n_off_grid = 0, 1, 0
        plant_events = [plant.next_event]
        for k in range(1, n):
            # the next event: the earliest nextEventTime; times within 1e-12 s of it are the
            # same instant (integrate to the latest, so that each FMU is at or after its own)
            te = [m.next_event for m in (plant, ctl) if m.next_event is not None]
            if not te:
                raise AssertionError(f"no next event time after t = {t}")
            t_first = min(te)
            t_next = max(e for e in te if e - t_first <= 1e-12)
            if abs(t_next - (t0 + k * T)) > 1e-12:
                n_off_grid += 1
            sol = solve_ivp(plant.rhs, (t, t_next), x, method=method, rtol=rtol, atol=atol)
            if not sol.success:
                raise AssertionError(f"solve_ivp failed on [{t}, {t_next}]: {sol.message}")
            x = sol.y[:, -1]
            t = t_next
            plant.set_states(t, x)
            ctl.set_states(t, ())
            plant.completed_step()
            ctl.completed_step()
            n_intervals += 1
            # the event at t_k: inputs from the left limits, then the event iteration
            a_left[k] = plant.get(A_OUT)
            if wiring == "a":
                ctl.set(["a1", "a2", "a3", "a4"], a_left[k])
                plant.fmu.enterEventMode()
                ctl.fmu.enterEventMode()
                nds += _iterate(plant, ctl, road[k], wiring)
            else:
                plant.fmu.enterEventMode()
                need_p = plant.new_discrete_states()
                nds += 1
                ctl.set(["a1", "a2", "a3", "a4"], plant.get(SENSOR))
                ctl.fmu.enterEventMode()
                nds += _iterate(plant, ctl, road[k], wiring, need=(need_p, True))
            for m in (plant, ctl):
                m.fmu.enterContinuousTimeMode()
            if plant.values_changed:
                x = plant.states()
            n_events += 1
            plant_events.append(plant.next_event)
            times[k] = t
            y[k], force[k], sensor[k] = plant.get(names), ctl.get(F_NAMES), plant.get(SENSOR)
        stats = {"intervals": n_intervals, "events": n_events, "newDiscreteStates": nds,
                 "rhs": plant.n_rhs, "off_grid_events": n_off_grid,
                 "plant_next_events": plant_events}
        return LoopRecord(names, y, force, sensor, times, a_left, stats)
    finally:
        plant.free()
        ctl.free()


def run_cs_loop(plant_fmu, controller_fmu, road, design="Passenger",
                record=("a1", "head1.az", "zs1", "cog.az"), plant_params=None,
                controller_params=None):
    """The co-simulation Jacobi loop (FMU2Slave, step = the controller's sample period) over
    len(road) samples, recording like run_me_loop."""
    from suspension_tools.cosim import Slave
    params = {"design": design}
    params.update(controller_params or {})
    p = Slave(str(plant_fmu), "plant", plant_params)
    c = Slave(str(controller_fmu), "controller", params)
    try:
        T = float(c.var["sample_period"].start) if "sample_period" not in params else float(params["sample_period"])
        names = list(record)
        rec, zr = p.port(names), p.port(ZR)
        pf, sens = p.port(F_NAMES), p.port(SENSOR)
        ca, cf = c.port(["a1", "a2", "a3", "a4"]), c.port(F_NAMES)
        road = np.asarray(road, dtype=float)
        n = len(road)
        y, force, sensor, times = np.zeros((n, len(names))), np.zeros((n, 4)), np.zeros((n, 4)), np.zeros(n)
        for k in range(n):
            t = k * T
            f, a = cf.get().copy(), sens.get().copy()
            zr.set(road[k])
            pf.set(f)
            ca.set(a)
            y[k], force[k], sensor[k], times[k] = rec.get(), f, a, t
            p.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=T)
            c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=T)
        return LoopRecord(names, y, force, sensor, times)
    finally:
        p.free()
        c.free()
