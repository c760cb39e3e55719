"""The controller FMU on a communication grid that is not k*sample_period, through fmpy.

* A master that accumulates its time (t += h, as OMSimulator and a user's own loop do) ends
  2000 steps of 1 ms at 1.9999999999998905 and takes a last step of 1.1e-13 s to 2 s: the
  closed loop of both FMUs equals the loop on the exact grid t = k*h bit for bit, and the
  residual step is fmi2OK and changes no force.
* Communication steps of half the sample period: the controller samples at the instants
  k*sample_period and holds its forces between them (fmu-controller/tests/abi.rs compares
  every grid, bit for bit, with a controller fed the same inputs at the instants).
* fmi3DoStep samples as fmi2DoStep: the same forces on a grid of random steps.
* The Passenger controller alone, fed a 0.5 m/s² sine (a controller looked at with a signal
  generator): open-loop unstable, its forces grow without bound; the FMU warns once, when they
  pass 1e6 N, and they stay finite.
"""
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from suspension_tools.cosim import Slave

H = 1e-3
STEPS = 2000
SENSORS = [f"sensor.a{i}" for i in range(1, 5)]
ACCEL = [f"a{i}" for i in range(1, 5)]
FORCES = [f"F{i}" for i in range(1, 5)]
ROADS = [f"zr{i}" for i in range(1, 5)]


def road(t):
    """A 1.5 Hz road wave of 1 cm under the wheels, the rear ones 0.2 s later."""
    return [0.01 * np.sin(2 * np.pi * 1.5 * (t - lag)) for lag in (0.0, 0.0, 0.2, 0.2)]


def jacobi_loop(plant_fmu, controller_fmu, steps, log=None, road_of=road):
    """The Jacobi loop (every output read, every input set, then both FMUs stepped) over the
    steps (t_j, h_j), the road road_of(t_j). Returns the forces
    the plant receives at each t_j, the plant's head1.az after each step and the controller's
    step statuses."""
    plant = Slave(plant_fmu, "plant")
    ctl = Slave(controller_fmu, "controller", {"design": "Passenger"}, log=log)
    sens, zr, pf = plant.port(SENSORS), plant.port(ROADS), plant.port(FORCES)
    head = plant.port(["head1.az"])
    ca, cf = ctl.port(ACCEL), ctl.port(FORCES)
    forces, heads, status = [], [], []
    try:
        for t, h in steps:
            f = cf.get().copy()
            a = sens.get().copy()
            zr.set(road_of(t))
            pf.set(f)
            ca.set(a)
            forces.append(f)
            assert plant.fmu.fmi2DoStep(plant.fmu.component, t, h, 1) == 0
            status.append(ctl.fmu.fmi2DoStep(ctl.fmu.component, t, h, 1))
            heads.append(head.get()[0])
    finally:
        plant.free()
        ctl.free()
    return np.array(forces), np.array(heads), status


def accumulated(h, n):
    """The points t_0 = 0, t_j+1 = t_j + h of a master that adds its step."""
    t = [0.0]
    for _ in range(n):
        t.append(t[-1] + h)
    return t


def steps_of(h, n):
    """The steps (t_j, h) of a master that adds its step h to its time, n of them."""
    return [(t, h) for t in accumulated(h, n)[:-1]]


def test_accumulated_time_and_a_residual_step_close_the_exact_loop(plant_fmu, controller_fmu):
    acc = accumulated(H, STEPS)
    assert acc[-1] == 1.9999999999998905, acc[-1]
    residual = 2.0 - acc[-1]
    assert 0 < residual < 2e-13
    log = []
    # the same road samples in both loops (the j-th point's): what differs is the time the
    # FMUs are given
    on_grid = lambda t: road(H * round(t / H))  # noqa: E731
    f_acc, head_acc, st_acc = jacobi_loop(plant_fmu, controller_fmu,
                                          steps_of(H, STEPS) + [(acc[-1], residual)], log=log,
                                          road_of=on_grid)
    exact = [(k * H, H) for k in range(STEPS)]
    f_ex, head_ex, st_ex = jacobi_loop(plant_fmu, controller_fmu, exact, road_of=on_grid)
    assert st_ex == [0] * STEPS
    assert st_acc == [0] * (STEPS + 1), [m for m in log if m[0] != 0]
    # the forces applied at 0 .. 2 s - 1 ms and the one the residual step starts with
    peak = np.abs(f_ex).max()
    assert peak > 100.0, "the controller acts"
    dev = np.abs(f_acc[:STEPS] - f_ex).max() / peak
    head_dev = np.abs(head_acc[:STEPS] - head_ex).max() / np.abs(head_ex).max()
    print(f"\naccumulated vs exact grid: forces {dev:.1e}, head1.az {head_dev:.1e} of the peak")
    # the same bits: the controller's instants are k*h whatever the rounding of t
    assert np.array_equal(f_acc[:STEPS], f_ex) and np.array_equal(head_acc[:STEPS], head_ex)
    # the residual step has no sample instant: the forces after it are those before it (an
    # open-loop stable controller alone)
    ctl = Slave(controller_fmu, "controller", {"design": "SeatPosition"})
    try:
        cf = ctl.port(FORCES)
        ca = ctl.port(ACCEL)
        for t, h in steps_of(H, STEPS):
            ca.set([0.3 * np.sin(7 * t), 0.2, -0.1, 0.0])
            assert ctl.fmu.fmi2DoStep(ctl.fmu.component, t, h, 1) == 0
        before = cf.get().copy()
        assert ctl.fmu.fmi2DoStep(ctl.fmu.component, acc[-1], residual, 1) == 0
        assert np.array_equal(cf.get(), before)
        ca.set([1.0, 1.0, 1.0, 1.0])
        assert ctl.fmu.fmi2DoStep(ctl.fmu.component, 2.0, H, 1) == 0
        assert not np.array_equal(cf.get(), before), "the instant at 2 s is the next step's"
    finally:
        ctl.free()


def test_half_period_steps_hold_the_force_between_the_instants(plant_fmu, controller_fmu):
    """Both FMUs stepped every 0.5 ms (time by addition): the controller's force changes only
    after the steps that start at an instant k*1 ms and holds over the others. The plant gets
    each force half a sample after the instant it was computed at (a loop delay of half a
    sample instead of one), a loop that stays stable: its forces near the 1 ms loop's."""
    f_half, head_half, st = jacobi_loop(plant_fmu, controller_fmu, steps_of(H / 2, 2 * 1000))
    assert st == [0] * len(st)
    # the forces received at t_j; they change at the points after an instant only
    changed = np.any(f_half[1:] != f_half[:-1], axis=1)
    assert not changed[1::2].any(), "held over the steps without an instant"
    assert changed[0::2].sum() > 900
    f_one, head_one, _ = jacobi_loop(plant_fmu, controller_fmu, steps_of(H, 1000))
    assert np.all(np.isfinite(f_half)) and np.all(np.isfinite(head_half))
    rms = lambda x: float(np.sqrt(np.mean(np.square(x))))  # noqa: E731
    print(f"\nRMS force over 1 s: {rms(f_half):.1f} N at 0.5 ms steps, {rms(f_one):.1f} N at 1 ms")
    assert 0.8 < rms(f_half) / rms(f_one) < 1.25
    assert 0.8 < rms(head_half) / rms(head_one) < 1.25


def test_fmi3_do_step_samples_as_fmi2(controller_fmu):
    """The SeatPosition controller (open-loop stable) alone on 1500 random steps of 0.2-1.3 ms
    (time by addition), through fmpy's FMU3Slave and FMU2Slave: the same forces bit for bit,
    held over the steps without an instant, and the archive's FMI 3.0 description says it
    handles a variable communication step size."""
    rng = np.random.default_rng(3)
    steps = rng.uniform(0.2, 1.3, 1500) * H
    ts = np.concatenate([[0.0], np.cumsum(steps)])  # numpy adds in order: t += h
    inputs = lambda t: [0.3 * np.sin(2 * np.pi * (1.5 + i) * t) for i in range(4)]  # noqa: E731
    fmu3 = controller_fmu.parent / "fmi3" / controller_fmu.name
    md = read_model_description(str(fmu3))
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(str(fmu3))
    f3 = []
    try:
        ctl = FMU3Slave(guid=md.guid, unzipDirectory=d,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="c3")
        ctl.instantiate()
        ctl.setInt64([vr["design"]], [2])
        ctl.enterInitializationMode(startTime=0.0)
        ctl.exitInitializationMode()
        for t, h in zip(ts[:-1], steps):
            ctl.setFloat64([vr[a] for a in ACCEL], inputs(t))
            ctl.doStep(t, h)  # fmpy raises on fmi3Error
            f3.append(ctl.getFloat64([vr[f] for f in FORCES]))
        ctl.terminate()
        ctl.freeInstance()
    finally:
        shutil.rmtree(d, ignore_errors=True)
    c2 = Slave(controller_fmu, "c2", {"design": "SeatPosition"})
    f2 = []
    try:
        ca, cf = c2.port(ACCEL), c2.port(FORCES)
        for t, h in zip(ts[:-1], steps):
            ca.set(inputs(t))
            assert c2.fmu.fmi2DoStep(c2.fmu.component, t, h, 1) in (0, 1)
            f2.append(cf.get().copy())
    finally:
        c2.free()
    f2, f3 = np.array(f2), np.array(f3)
    assert np.array_equal(f3, f2)
    assert np.abs(f2).max() > 1.0
    held = np.all(f2[1:] == f2[:-1], axis=1)
    assert 0 < held.sum() < len(held) - 100, held.sum()


def test_passenger_controller_alone_warns_once_and_stays_finite(controller_fmu):
    """The shipped Passenger controller fed a 0.5 m/s² sine of 1 Hz on every input for 10 s."""
    log = []
    ctl = Slave(controller_fmu, "controller", {"design": "Passenger"}, log=log)
    try:
        ca, cf = ctl.port(ACCEL), ctl.port(FORCES)
        status, peak = [], []
        for k in range(10_000):
            t = k * H
            ca.set([0.5 * np.sin(2 * np.pi * t)] * 4)
            status.append(ctl.fmu.fmi2DoStep(ctl.fmu.component, t, H, 1))
            f = cf.get()
            assert np.all(np.isfinite(f)), (k, f)
            peak.append(np.abs(f).max())
    finally:
        ctl.free()
    peak = np.array(peak)
    first = int(np.argmax(peak > 1e6))
    print(f"\nPassenger controller alone: {peak[999]:.2g} N after 1 s, {peak[-1]:.2g} N after "
          f"10 s, beyond 1e6 N after {first + 1} samples")
    assert peak[-1] > 1e6
    warnings = [m for st, _, m in log if st == 1]
    assert len(warnings) == 1, warnings
    assert "open-loop unstable" in warnings[0] and "force_limit" in warnings[0], warnings[0]
    assert status[first] == 1 and status.count(1) == 1 and status.count(0) == len(status) - 1
