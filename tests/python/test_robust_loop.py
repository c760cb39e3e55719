"""The controllers under the masters, sensors and cars that users have, through fmpy, every
design (see suspension-designs/README.md, "Robustness"):

* sequential masters (plant first, controller first: loop delay 0) and a rig's extra sample of
  latency (loop delay 2) beside Jacobi (1): bounded over 300 s, and RMS force and head-1
  Wk-weighted RMS within 3 % of the design record's analytic values for that delay;
* imperfect sensors on a Jacobi loop: a constant bias of 0.1 m/s² on every measurement, a slow
  drift, a step in one sensor, one sensor lost (reading 0) for 0.1 s and for good.
"""
import json
import re
import pathlib

import numpy as np
import pytest
from suspension_tools.cosim import DESIGNS, against_analytic, run_loop
from suspension_tools.reproduce.sim import matched_road

FS = 1000.0
KEY = {"Passenger": "passenger", "SeatPosition": "seat", "VehicleCoG": "cog", "Occupants": "occupants"}
LONG = 300.0  # s
DISCARD = 5.0  # s: start-up and the Wk filter
REC = ["head1.az", "zs1", "zs2", "zs3", "zs4"]


def record(plant_fmu, design):
    path = pathlib.Path(plant_fmu).parent / "designs" / f"{KEY[design]}.json"
    return json.loads(path.read_text())["discrete"]["record"]


@pytest.fixture(scope="module")
def long_road(plant_fmu):
    w = record(plant_fmu, "Passenger")["weights"]
    n = int(LONG * FS)
    return matched_road(LONG, 13, w["road_cutoff_cycles_per_m"], w["road_gd_n0"], w["speed"])[:n]


@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("order,latency,delay", [("plant-first", 0, 0), ("controller-first", 0, 0),
                                                 ("jacobi", 1, 2)])
def test_other_masters_match_the_analytic_loop_at_their_delay(plant_fmu, controller_fmu, long_road,
                                                              design, order, latency, delay):
    rec = record(plant_fmu, design)
    at = {d["delay"]: d for d in rec["loop_delays"]}[delay]
    assert at["spectral_radius"] < 1.0
    names, y = run_loop(str(plant_fmu), str(controller_fmu), long_road, design, order=order,
                        latency=latency, record=REC)
    assert np.all(np.isfinite(y))
    n0 = int(DISCARD * FS)
    F = y[n0:, -4:]
    assert np.abs(F).max() < 2e4
    first, last = np.sqrt(np.mean(F[:60_000] ** 2)), np.sqrt(np.mean(F[-60_000:] ** 2))
    assert 0.7 < last / first < 1.4, ("no growth", first, last)
    rms_force, head1, e_f, e_h = against_analytic(y, at, FS, DISCARD)
    print(f"\n{design} {order} latency {latency} (loop delay {delay}), {LONG:.0f} s: RMS force "
          f"{rms_force:.1f} N vs analytic {at['rms_force_n']:.1f} ({100 * e_f:+.2f} %), head-1 Wk "
          f"{head1:.4f} vs {at['weighted_rms'][3]:.4f} m/s2 ({100 * e_h:+.2f} %)")
    assert abs(e_f) < 0.03 and abs(e_h) < 0.03


def sensor_run(plant_fmu, controller_fmu, design, sensor, seconds=60.0, road=None, params=None):
    n = int(seconds * FS)
    road = np.zeros((n, 4)) if road is None else road[:n]
    names, y = run_loop(str(plant_fmu), str(controller_fmu), road, design, record=REC,
                        sensor=sensor, controller_params=params)
    assert np.all(np.isfinite(y)), "finite outputs and forces"
    return y


def steady(y, seconds=1.0):
    """Mean |force| and |stroke| over the last `seconds`: (max over wheels) in N and m."""
    tail = y[-int(seconds * FS):]
    return float(np.abs(tail[:, -4:].mean(axis=0)).max()), float(np.abs(tail[:, 1:5].mean(axis=0)).max())


@pytest.mark.parametrize("design", DESIGNS)
def test_sensor_bias_commands_no_steady_force(plant_fmu, controller_fmu, design):
    y = sensor_run(plant_fmu, controller_fmu, design, lambda k, a: a + 0.1)
    f, zs = steady(y)
    print(f"\n{design}: bias 0.1 m/s2 on every sensor, after 60 s: force {f:.3g} N, stroke {1e3 * zs:.3g} mm "
          f"(peak force {np.abs(y[:, -4:]).max():.1f} N)")
    assert f < 50.0 and zs < 1e-3


@pytest.mark.parametrize("design", DESIGNS)
def test_slow_sensor_drift(plant_fmu, controller_fmu, design):
    # 0 -> 0.1 m/s2 over 60 s on every sensor (a temperature drift). Unlike a constant bias,
    # a ramp of slope r leaves r / w_w = 1.3e-3 m/s2 behind the 0.2 Hz washout, which the loop
    # answers with a small steady force: measured 8.2 / 7.5 / 6.9 / 33 N and 0.27 / 0.24 / 0.22 /
    # 1.06 mm stroke (Passenger / Seat / CoG / Occupants, the Occupants controller having the
    # largest gain near the washout corner), so the stroke bound here is 2 mm, not the bias's 1.
    y = sensor_run(plant_fmu, controller_fmu, design, lambda k, a: a + 0.1 * k / 60_000)
    f, zs = steady(y)
    print(f"\n{design}: drift 0 -> 0.1 m/s2 in 60 s: force {f:.3g} N, stroke {1e3 * zs:.3g} mm")
    assert f < 50.0 and zs < 2e-3


@pytest.mark.parametrize("design", DESIGNS)
def test_step_in_one_sensor(plant_fmu, controller_fmu, design):
    y = sensor_run(plant_fmu, controller_fmu, design,
                   lambda k, a: a + np.array([0.1, 0, 0, 0]) * (k >= 5000))
    f, zs = steady(y)
    peak = np.abs(y[:, -4:]).max()
    print(f"\n{design}: sensor 1 steps by 0.1 m/s2 at 5 s: peak force {peak:.1f} N, after 60 s "
          f"{f:.3g} N, stroke {1e3 * zs:.3g} mm")
    assert peak < 5e3 and f < 50.0 and zs < 1e-3


@pytest.fixture(scope="module")
def road60(plant_fmu):
    w = record(plant_fmu, "Passenger")["weights"]
    return matched_road(60.0, 17, w["road_cutoff_cycles_per_m"], w["road_gd_n0"], w["speed"])[:60_000]


@pytest.mark.parametrize("design", DESIGNS)
def test_sensor_lost_for_a_tenth_of_a_second_recovers(plant_fmu, controller_fmu, design, road60):
    ref = sensor_run(plant_fmu, controller_fmu, design, None, road=road60)
    y = sensor_run(plant_fmu, controller_fmu, design,
                   lambda k, a: a * np.array([0.0, 1, 1, 1]) if 5000 <= k < 5100 else a, road=road60)
    tail = slice(-20_000, None)
    f, fref = (float(np.sqrt(np.mean(v[tail, -4:] ** 2))) for v in (y, ref))
    peak = np.abs(y[:, -4:]).max()
    print(f"\n{design}: sensor 1 reads 0 for 0.1 s at 5 s: peak force {peak:.0f} N; RMS force over "
          f"the last 20 s {f:.1f} N vs {fref:.1f} N without the dropout")
    assert peak < 2e4
    assert abs(f / fref - 1) < 0.02, "the loop recovers"


@pytest.mark.parametrize("design", DESIGNS)
def test_sensor_lost_for_good_stays_bounded(plant_fmu, controller_fmu, design, road60):
    """Seat and CoG run stable controllers and stay bounded on three sensors. The Passenger and
    Occupants controllers are open-loop unstable (|z| ≈ 1.02, dist/designs/*.json): on three
    sensors their loops diverge, so a rig sets force_limit, whose model-recovery anti-windup
    keeps the loop bounded: the plant model's response to the clipping error stands in for the
    lost sensor's part of the loop (the FMU's documentation says so)."""
    # the open-loop unstable controllers (Passenger, Occupants) get the limit
    unstable = record(plant_fmu, design)["controller_pole_bound"] >= 1.0
    params = {"force_limit": 3000.0} if unstable else None
    y = sensor_run(plant_fmu, controller_fmu, design,
                   lambda k, a: a * np.array([0.0, 1, 1, 1]) if k >= 5000 else a, road=road60,
                   params=params)
    F = y[:, -4:]
    first, last = (float(np.sqrt(np.mean(F[s] ** 2))) for s in (slice(5000, 25_000), slice(-20_000, None)))
    print(f"\n{design}: sensor 1 reads 0 from 5 s on (force_limit {params}): peak force "
          f"{np.abs(F).max():.0f} N, RMS force 5-25 s {first:.0f} N, last 20 s {last:.0f} N")
    assert np.abs(F).max() < 2e4
    assert last < 2.0 * first, "no growth"


def test_passenger_on_three_sensors_without_force_limit_diverges(plant_fmu, controller_fmu, road60):
    """What the force_limit above is for: without it, the lost sensor makes the open-loop
    unstable Passenger controller's loop grow (the FMU stops it with fmi2Discard once its
    state is no longer finite, or the forces grow past 1e6 N)."""
    from fmpy.fmi1 import FMICallException
    try:
        y = sensor_run(plant_fmu, controller_fmu, "Passenger",
                       lambda k, a: a * np.array([0.0, 1, 1, 1]) if k >= 5000 else a, road=road60)
        grew = np.abs(y[:, -4:]).max() > 1e6
    except (FMICallException, AssertionError):
        grew = True
    assert grew


@pytest.mark.parametrize("h", [2e-3, 5e-3, 10e-3])
def test_coarse_master_steps(plant_fmu, controller_fmu, h):
    """A master with communication steps of 2, 5 and 10 ms: with the shipped 1 ms controller the
    first step returns fmi2Warning (the message names the sample_period to set), later ones
    fmi2OK; with sample_period = h the FMU synthesizes a controller for that loop (robust to
    delays 0-2 by its sensor-noise weight), which is then stable on the class C road (10 s) at
    the RMS force the FMU computed for it (its log) within the 10 s record's spread."""
    from suspension_tools.cosim import Slave
    from suspension_tools.ridecomfort.iso8608 import road_profile
    s = Slave(controller_fmu, "controller", {"design": "Passenger"})
    try:
        st = [s.fmu.fmi2DoStep(s.fmu.component, k * h, h, 1) for k in range(3)]
    finally:
        s.free()
    assert st == [1, 0, 0], st  # fmi2Warning, then fmi2OK
    _, road = road_profile("C", speed=16.6, duration=10.0, dt=h, seed=5)
    log = []
    names, y = run_loop(str(plant_fmu), str(controller_fmu), road, "Passenger", dt=h, record=REC,
                        controller_params={"sample_period": h}, controller_log=log)
    analytic, stable = synthesized(log, 1)
    assert stable == [0, 1, 2]
    assert np.all(np.isfinite(y))
    F = y[int(2.0 / h):, -4:]
    rms = float(np.sqrt(np.mean(F ** 2)))
    first, last = (float(np.sqrt(np.mean(F[sl] ** 2))) for sl in (slice(0, len(F) // 2), slice(len(F) // 2, None)))
    print(f"\nPassenger synthesized for {1e3 * h:g} ms steps: RMS force {rms:.0f} N against "
          f"{analytic:.0f} N analytic (first/second half {first:.0f}/{last:.0f} N), peak "
          f"{np.abs(F).max():.0f} N")
    assert 0.6 < rms / analytic < 1.6 and last < 2 * first


@pytest.mark.parametrize("design,h,scale", [(d, 2e-3, 2) for d in DESIGNS] +
                         [("Passenger", 10e-3, 30)])
def test_another_sample_period_is_stable_under_a_sequential_master(plant_fmu, controller_fmu,
                                                                   design, h, scale):
    """Another sample_period with the default loop_delay: the FMU synthesizes with the first
    sensor-noise weight (1x, 2x, 3x, 10x, 30x the design's) whose loop is stable at delays 0, 1
    and 2 (at 2 ms 2x for every design, 1x being unstable at delay 0; at 10 ms 30x for the
    Passenger design), so a sequential master (plant first, loop delay 0) stays bounded on the
    class C road over 10 s."""
    from suspension_tools.ridecomfort.iso8608 import road_profile
    _, road = road_profile("C", speed=16.6, duration=10.0, dt=h, seed=5)
    log = []
    _, y = run_loop(str(plant_fmu), str(controller_fmu), road, design, dt=h, order="plant-first",
                    record=REC, controller_params={"sample_period": h}, controller_log=log)
    text = "\n".join(m for _, _, m in log)
    assert f"sensor-noise weight x{scale}:" in text, text
    assert "stable at loop delays 0 (" in text, text
    assert np.all(np.isfinite(y))
    F = y[int(2.0 / h):, -4:]
    first, last = (float(np.sqrt(np.mean(F[sl] ** 2))) for sl in (slice(0, len(F) // 2), slice(len(F) // 2, None)))
    print(f"\n{design} at {1e3 * h:g} ms, plant-first master: RMS force {first:.0f} / {last:.0f} N "
          "(halves)")
    assert np.abs(F).max() < 2e4 and last < 2 * first


def grid_car(plant_fmu, name):
    """The plant parameters of a car of the design records' grid, named like
    "Mb x0.8 I x0.8 Kt x0.8 C x0.7" (I: both body inertias, C: both dampers)."""
    from fmpy import read_model_description
    md = read_model_description(str(plant_fmu))
    start = {v.name: float(v.start) for v in md.modelVariables
             if v.causality == "parameter" and v.type == "Real" and v.start is not None}
    params = {"Mb": ["Mb"], "I": ["Ir", "Ip"], "Kt": ["Kt"], "C": ["Cf", "Cr"]}
    words = name.split()
    out = {}
    for key, factor in zip(words[::2], words[1::2]):
        for p in params[key]:
            out[p] = start[p] * float(factor.lstrip("x"))
    assert len(out) == 6, name
    return out


def synthesized(log, delay):
    """The controller FMU's report of a controller synthesized for `delay`: (RMS force [N] of
    its loop on the evaluation road, the delays it said are stable)."""
    text = "\n".join(m for _, _, m in log)
    m = re.search(rf"synthesized for sample_period \S+ s and loop_delay {delay} at .*RMS force "
                  r"([0-9.]+) N", text)
    assert m, text
    stable = re.search(r"stable at loop delays ([^\n]*) samples", text)
    return float(m.group(1)), [int(d) for d in re.findall(r"(\d+) \(spectral", stable.group(1))]


def test_loop_delay_gives_a_rig_its_controller(plant_fmu, controller_fmu, long_road):
    """A rig with one sample of latency behind a Jacobi master (loop delay 2) and the light,
    soft car on which the shipped Passenger controller is unstable at that delay (the design
    record's grid): with the default loop_delay = 1 the loop diverges; with loop_delay = 2 the
    FMU synthesizes a controller for that loop, stable there (and at delays 1 and 3)."""
    rec = record(plant_fmu, "Passenger")
    at2 = {g["delay"]: g for g in rec["car_grid"]}[2]
    assert at2["worst_spectral_radius"] > 1.0, "the shipped controller fails this car at delay 2"
    car = grid_car(plant_fmu, at2["worst_car"])
    road = long_road[:int(10 * FS)]
    _, y = run_loop(str(plant_fmu), str(controller_fmu), road, "Passenger", latency=1,
                    plant_params=car, record=REC)
    F = y[:, -4:]
    assert not np.all(np.isfinite(F)) or np.abs(F).max() > 1e6, "diverges with the shipped one"
    log = []
    _, y = run_loop(str(plant_fmu), str(controller_fmu), road, "Passenger", latency=1,
                    plant_params=car, controller_params={"loop_delay": 2}, record=REC,
                    controller_log=log)
    _, stable = synthesized(log, 2)
    assert stable == [1, 2, 3]
    F = y[:, -4:]
    assert np.all(np.isfinite(F)) and np.abs(F).max() < 2e4
    early, late = np.sqrt(np.mean(F[2000:5000] ** 2)), np.sqrt(np.mean(F[-3000:] ** 2))
    print(f"\nPassenger, loop_delay 2, rig latency 1, {at2['worst_car']}: RMS force {early:.0f} N "
          f"(2-5 s), {late:.0f} N (7-10 s)")
    assert 0.5 < late / early < 2.0, ("no growth", early, late)


def test_loop_delay_0_under_a_sequential_master_matches_its_synthesis(plant_fmu, controller_fmu,
                                                                       long_road):
    """A sequential master (plant first: loop delay 0) with loop_delay = 0: the controller the
    FMU synthesizes for that loop gives, over 300 s of the class C road, the RMS force the FMU
    computed for it (its log) within 3 %."""
    log = []
    _, y = run_loop(str(plant_fmu), str(controller_fmu), long_road, "Passenger",
                    order="plant-first", controller_params={"loop_delay": 0}, record=REC,
                    controller_log=log)
    analytic, stable = synthesized(log, 0)
    assert stable == [0, 1]
    F = y[int(DISCARD * FS):, -4:]
    rms = float(np.sqrt(np.mean(F ** 2)))
    print(f"\nPassenger, loop_delay 0, plant-first, {LONG:.0f} s: RMS force {rms:.1f} N vs "
          f"{analytic:.1f} N ({100 * (rms / analytic - 1):+.2f} %)")
    assert abs(rms / analytic - 1) < 0.03


def test_anti_windup_on_a_heavier_car_than_its_model(plant_fmu, controller_fmu, long_road):
    """The anti-windup's plant model is the nominal car; with 30 % more body mass (payload)
    and force_limit 1500 N the Passenger loop still stays bounded at the limit and well below
    the passive car (measured: head-1 Wk 0.316 against 0.809 m/s², 20 s of the class C road)."""
    from fmpy import read_model_description
    from suspension_tools.ridecomfort import iso2631
    md = read_model_description(str(plant_fmu))
    mb = [float(v.start) for v in md.modelVariables if v.name == "Mb"][0]
    car = {"Mb": 1.3 * mb}
    road = long_road[:int(20 * FS)]
    _, y0 = run_loop(str(plant_fmu), str(controller_fmu), road, None, plant_params=car,
                     record=REC)
    _, y = run_loop(str(plant_fmu), str(controller_fmu), road, "Passenger", plant_params=car,
                    controller_params={"force_limit": 1500.0}, record=REC)
    assert np.all(np.isfinite(y))
    F = y[int(DISCARD * FS):, -4:]
    assert np.abs(F).max() <= 1500.0
    passive = iso2631.weighted_rms(y0[:, 0], FS, "Wk", discard=DISCARD)
    active = iso2631.weighted_rms(y[:, 0], FS, "Wk", discard=DISCARD)
    print(f"\nPassenger, force_limit 1500 N, Mb x1.3: head-1 Wk {active:.3f} vs passive "
          f"{passive:.3f} m/s2")
    assert active < 0.6 * passive
