"""The paper's closed loop through fmpy: plant and controller FMUs stepped at 1 ms for 10 s
on an ISO 8608 class C road, against the monolithic Rust simulation of the same discrete loop
on the same road samples, under Jacobi and Gauss-Seidel exchange."""
import json
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description
from suspension_tools.cosim import DESIGNS, run_loop
from suspension_tools.ridecomfort.iso8608 import road_profile


@pytest.fixture(scope="module")
def road():
    _, z = road_profile("C", speed=16.6, duration=10.0, dt=1e-3, seed=7)
    return z


def test_controller_fmu_validates(controller_fmu):
    r = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(controller_fmu)], capture_output=True, text=True)
    assert "No problems found" in r.stdout, r.stdout + r.stderr
    md = read_model_description(str(controller_fmu))
    # F1..F4 change only at sample instants: no input dependency (no direct feedthrough) and,
    # the controller having no continuous states, no state dependency either
    deps = {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    assert {k: [d for d in ds if d in inputs] for k, ds in deps.items()} == {"F1": [], "F2": [], "F3": [], "F4": []}
    assert md.numberOfContinuousStates == 0
    assert deps == {"F1": [], "F2": [], "F3": [], "F4": []}


def _monolithic(closed_loop_bin, tmp_path, controller_fmu, road, design, **extra):
    import zipfile
    res = tmp_path / "res"
    with zipfile.ZipFile(controller_fmu) as z:
        z.extract("resources/controllers.json", res)
    (tmp_path / "in.json").write_text(json.dumps({"resources": str(res / "resources"), "design": design,
                                                   "dt": 1e-3, "road": road.tolist(), **extra}))
    subprocess.run([str(closed_loop_bin), str(tmp_path / "in.json"), str(tmp_path / "out.json")], check=True)
    ref = json.loads((tmp_path / "out.json").read_text())
    return ref["names"], np.array(ref["y"])


@pytest.mark.parametrize("design", DESIGNS)
def test_fmpy_jacobi_loop_matches_monolithic_rust(plant_fmu, controller_fmu, closed_loop_bin, road, design, tmp_path):
    names_ref, yref = _monolithic(closed_loop_bin, tmp_path, controller_fmu, road, design)
    rec = [n for n in names_ref if not n.startswith("F")]
    names, y = run_loop(plant_fmu, controller_fmu, road, design, record=rec)
    assert names == names_ref
    assert np.all(np.isfinite(y))
    f = y[:, -4:]
    assert 1.0 < np.sqrt(np.mean(f ** 2)) < 1e5, "the controller acts and the loop stays bounded"
    scale = np.max(np.abs(yref), axis=0)
    act = scale > 0
    rel = np.max(np.abs(y - yref), axis=0)[act] / scale[act]
    assert rel.max() < 1e-9, sorted(zip(rel, np.array(names)[act]))[-3:]


@pytest.mark.parametrize("design", ["Passenger", "Occupants"])
def test_gauss_seidel_exchange_closes_the_same_loop(plant_fmu, controller_fmu, road, design):
    rec = ["head1.az", "head2.az", "a1", "sensor.a1"]
    _, yj = run_loop(plant_fmu, controller_fmu, road[:3000], design, record=rec, order="jacobi")
    _, yg = run_loop(plant_fmu, controller_fmu, road[:3000], design, record=rec, order="gauss-seidel")
    assert np.array_equal(yj, yg)


@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("limit", [1500.0, 500.0])
def test_force_limit_with_anti_windup(plant_fmu, controller_fmu, closed_loop_bin, road, design, limit, tmp_path):
    """force_limit on the class C road: every design runs the 10 s with fmi2OK, |F| <= limit,
    bounded, head-1 Wk RMS below the passive car's, and the FMU equals the monolithic loop with
    the same saturation and anti-windup up to amplified rounding (the open-loop unstable Passenger controller gets the
    model-recovery anti-windup, the stable ones are clipped as they are)."""
    from suspension_tools.ridecomfort import iso2631
    names_ref, yref = _monolithic(closed_loop_bin, tmp_path, controller_fmu, road, design, force_limit=limit)
    rec = [n for n in names_ref if not n.startswith("F")]
    names, y = run_loop(plant_fmu, controller_fmu, road, design, record=rec,
                        controller_params={"force_limit": limit})
    assert np.all(np.isfinite(y))
    f = y[:, -4:]
    assert np.abs(f).max() <= limit and np.abs(f).max() == limit, "saturation is active"
    scale = np.max(np.abs(yref), axis=0)
    act = scale > 0
    rel = np.max(np.abs(y - yref), axis=0)[act] / scale[act]
    # The FMU runs the controller in real Schur coordinates, the monolithic loop in the shipped
    # ones: ≈ 4e-12 of rounding per sample, kept by the saturated loops too (measured with
    # `pytest -s -k force_limit_with_anti_windup` on the 2-vCPU AMD EPYC VM: at most 3.3e-12,
    # Passenger at 500 N with the model-recovery anti-windup), the bound of the unsaturated ones.
    assert rel.max() < 1e-9, sorted(zip(rel, np.array(names)[act]))[-3:]
    _, ypas = _monolithic(closed_loop_bin, tmp_path, controller_fmu, road, None)
    h = names.index("head1.az")
    w_ctl = iso2631.weighted_rms(y[:, h], 1000.0, "Wk", discard=2.0)
    w_pas = iso2631.weighted_rms(ypas[:, h], 1000.0, "Wk", discard=2.0)
    print(f"\n{design} force_limit {limit:g} N: RMS F {np.sqrt(np.mean(f[2000:] ** 2)):.1f} N, "
          f"head1 Wk {w_ctl:.3f} vs passive {w_pas:.3f} m/s2; FMU vs monolithic {rel.max():.1e}")
    assert w_ctl < 0.95 * w_pas


def test_passenger_limit_cycle_without_anti_windup(plant_fmu, controller_fmu, closed_loop_bin, road, tmp_path):
    """anti_windup = false: plain clipping of the open-loop unstable Passenger controller (an
    unstable pair at 14.9 Hz, |z| = 1.024, dist/designs/passenger.json) at 1500 N: the loop
    falls into a limit cycle near that frequency with every force at the limit most of the
    time, worse than the passive car; the default model-recovery anti-windup (test above)
    avoids it."""
    from suspension_tools.ridecomfort import iso2631
    names, y = run_loop(plant_fmu, controller_fmu, road, "Passenger", record=["head1.az"],
                        controller_params={"force_limit": 1500.0, "anti_windup": False})
    assert np.all(np.isfinite(y))
    f = y[2000:, -4:]
    at_limit = float(np.mean(np.abs(f) >= 1500.0 * (1 - 1e-12)))
    spec = np.abs(np.fft.rfft(f[:, 0] - f[:, 0].mean()))
    freq = np.fft.rfftfreq(len(f), 1e-3)
    f_peak = float(freq[np.argmax(spec)])
    names_pas, ypas = _monolithic(closed_loop_bin, tmp_path, controller_fmu, road, None)
    w_ctl = iso2631.weighted_rms(y[:, names.index("head1.az")], 1000.0, "Wk", discard=2.0)
    w_pas = iso2631.weighted_rms(ypas[:, names_pas.index("head1.az")], 1000.0, "Wk", discard=2.0)
    print(f"\nPassenger clipped at 1500 N: {at_limit:.0%} of the samples at the limit, F1 peak at "
          f"{f_peak:.1f} Hz, head1 Wk {w_ctl:.3f} vs passive {w_pas:.3f} m/s2")
    assert at_limit > 0.9
    assert 13.0 < f_peak < 17.0
    assert w_ctl > w_pas