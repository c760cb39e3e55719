"""Long and extreme runs of the paper's closed loop through the real FMU binaries (the plant's
and the controller's shared libraries, dlopened by the native master tests/cosim/loop_driver.c,
which checks every status and every plant output and force on every step):

* 1 h (3.6 million steps of 1 ms) of the Passenger design on the road of the analytic model of
  dist/designs/passenger.json (ISO 8608 class C, first-order cut-off at 0.01 cycle/m;
  suspension_tools.reproduce.sim matched_road): bounded, and its RMS force and head-1 Wk-weighted RMS
  within 1 % of the record's analytic stats.
* extreme roads (class H) and force limits (500 N, 50 N) for every design, 10 s: finite
  outputs on every fmi2OK step, or a clear fmi2Discard / fmi2Error, never NaN with fmi2OK;
  with a force limit (anti-windup on, the default) every design runs the whole 10 s.
  One of them also through fmpy (ctypes), checking every output after every call.
"""
import json
import sys
import time

import numpy as np
import pytest

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
from cosim import native  # noqa: E402
from suspension_tools.cosim import DESIGNS, Slave, against_analytic  # noqa: E402
from suspension_tools.reproduce.sim import matched_road  # noqa: E402
from suspension_tools.ridecomfort.iso8608 import road_profile  # noqa: E402

FS = 1000.0
HOUR_STEPS = 3_600_000
DISCARD = 5.0  # s: start-up (car at rest on a road not starting at 0) and the Wk filter


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    return native.compile_driver(tmp_path_factory.mktemp("driver"))


def test_native_master_equals_fmpy_jacobi_loop(native_fmus, driver, plant_fmu, controller_fmu):
    from suspension_tools.cosim import run_loop
    _, road = road_profile("C", speed=16.6, duration=2.0, dt=1e-3, seed=7)
    info, y = native.run(*native_fmus, road, "Passenger", exe=driver)
    assert (info["steps"], info["status"], info["nonfinite_ok"]) == (len(road), 0, 0), info
    _, yf = run_loop(str(plant_fmu), str(controller_fmu), road, "Passenger", record=["head1.az"])
    assert np.array_equal(y, yf)


def test_one_hour_passenger_matches_the_analytic_statistics(native_fmus, driver, plant_fmu):
    from pathlib import Path
    rec = json.loads((Path(plant_fmu).parent / "designs" / "passenger.json").read_text())["discrete"]["record"]
    st, w = rec["stats"], rec["weights"]
    t0 = time.perf_counter()
    road = matched_road(HOUR_STEPS * 1e-3, 11, float(w.get("road_cutoff_cycles_per_m", 0.01)),
                        float(w.get("road_gd_n0", 256e-6)), float(w.get("speed", 16.6)))[:HOUR_STEPS]
    t_road = time.perf_counter() - t0
    info, y = native.run(*native_fmus, road, "Passenger", exe=driver)
    assert (info["steps"], info["status"], info["nonfinite_ok"]) == (HOUR_STEPS, 0, 0), info
    assert np.all(np.isfinite(y))
    n0 = int(DISCARD * FS)
    F = y[n0:, 1:]
    # bounded: no growth over the hour (last 10 minutes vs first 10 minutes after start-up)
    assert np.abs(y).max() < 1e5
    first, last = np.sqrt(np.mean(F[:600_000] ** 2)), np.sqrt(np.mean(F[-600_000:] ** 2))
    assert 0.9 < last / first < 1.1, (first, last)
    rms_force, head1, e_f, e_h = against_analytic(y, st, FS, DISCARD)
    print(f"\n1 h Passenger through the FMU binaries: {info['seconds']:.1f} s for {HOUR_STEPS} steps "
          f"({1e6 * info['seconds'] / HOUR_STEPS:.2f} us/step; road {t_road:.1f} s); "
          f"RMS force {rms_force:.2f} N vs analytic {st['rms_force_n']:.2f} N ({100 * e_f:+.2f} %), "
          f"head1 Wk RMS {head1:.5f} vs {st['weighted_rms'][3]:.5f} m/s2 ({100 * e_h:+.2f} %)")
    assert abs(e_f) < 0.01 and abs(e_h) < 0.01


CASES = [(cls, lim) for cls in ("C", "H") for lim in (0.0, 500.0, 50.0)]


@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("cls,limit", CASES)
def test_extreme_roads_and_force_limits(native_fmus, driver, design, cls, limit):
    n = 10_001
    _, road = road_profile(cls, speed=16.6, duration=10.0, dt=1e-3, seed=3)
    info, y = native.run(*native_fmus, road, design, limit, exe=driver)
    print(f"\nclass {cls}, {design}, force_limit {limit:g} N: {info['steps']} steps, status {info['status']}"
          f" ({info['failed_call']}) {info['stderr'].strip()[:160]} max|F| {np.abs(y[:, 1:]).max():.1f} N,"
          f" {info['warnings']} doSteps with fmi2Warning (the plant's stroke-stop / lift-off warnings)")
    assert info["nonfinite_ok"] == 0, info
    assert np.all(np.isfinite(y))
    if info["status"] == 0:
        assert info["steps"] == n
    else:
        # a clear refusal: fmi2Discard / fmi2Error with its reason logged, never fmi2Fatal
        assert info["status"] in (2, 3), info
        assert "status" in info["stderr"] and len(info["stderr"].strip()) > 20, info
        # reading the outputs after the refused step: finite if fmi2OK (counted in nonfinite_ok)
        assert info["after_get_status"] != (-1, -1) and info["after_nonfinite_ok"] == 0, info
    if limit > 0:
        assert np.abs(y[:, 1:]).max() <= limit * (1 + 1e-12)
        # saturated loops stay bounded (the Passenger controller, open-loop unstable, through
        # its model-recovery anti-windup)
        assert info["status"] == 0 and info["steps"] == n, info


def test_extreme_run_through_fmpy_checks_every_call(plant_fmu, controller_fmu):
    """Class H road, SeatPosition with force_limit 50 N, 10 s through fmpy's ctypes bindings:
    every output of both FMUs finite after every fmi2OK call (fmpy raises on Discard/Error)."""
    _, road = road_profile("H", speed=16.6, duration=10.0, dt=1e-3, seed=3)
    plant = Slave(plant_fmu, "plant")
    ctl = Slave(controller_fmu, "controller", {"design": "SeatPosition", "force_limit": 50.0})
    outs = plant.port([v.name for v in plant.md.modelVariables if v.causality == "output" and v.type == "Real"])
    zr, pf = plant.port(["zr1", "zr2", "zr3", "zr4"]), plant.port(["F1", "F2", "F3", "F4"])
    sens = plant.port(["sensor.a1", "sensor.a2", "sensor.a3", "sensor.a4"])
    ca, cf = ctl.port(["a1", "a2", "a3", "a4"]), ctl.port(["F1", "F2", "F3", "F4"])
    for k in range(len(road)):
        f, a = cf.get().copy(), sens.get().copy()
        assert np.all(np.isfinite(outs.get())) and np.all(np.isfinite(f)), k
        assert np.abs(f).max() <= 50.0
        zr.set(road[k])
        pf.set(f)
        ca.set(a)
        plant.fmu.doStep(k * 1e-3, 1e-3)
        ctl.fmu.doStep(k * 1e-3, 1e-3)
    plant.free()
    ctl.free()
