"""The paper's closed loop in independent masters, against fmpy's Jacobi loop (cosim.run_loop)
on the same road samples: libcosim (libcosimpy) from tests/cosim/OspSystemStructure.xml and
from the SSP archive, and fmpy's own SSP runner; the native C master (tests/cosim/loop_driver.c)
in Jacobi and both sequential orders against run_loop of the same order. See
tests/cosim/README.md."""
import sys
import zipfile

import numpy as np
import pytest

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[1]))
from cosim import masters as M  # noqa: E402
from cosim import native  # noqa: E402
from cosim import ssp  # noqa: E402
from suspension_tools.cosim import DESIGNS, run_loop  # noqa: E402
from suspension_tools.ridecomfort.iso8608 import road_profile  # noqa: E402

TOL = 1e-9
DURATION = 10.0


@pytest.fixture(scope="module")
def road():
    _, z = road_profile("C", speed=16.6, duration=DURATION, dt=1e-3, seed=7)
    return z


@pytest.fixture(scope="module")
def reference(plant_fmu, controller_fmu, road):
    """fmpy's Jacobi loop, per design (cached)."""
    cache = {}

    def get(design, n=None):
        key = (design, n)
        if key not in cache:
            cache[key] = M.fmpy_reference(plant_fmu, controller_fmu, road[:n], design)[1]
        return cache[key]
    return get


@pytest.fixture(scope="module")
def archive(plant_fmu, controller_fmu):
    """dist/ClosedLoop.ssp, (re)built here from dist/*.fmu by tests/cosim/ssp.py (the same as
    `.venv/bin/python tests/cosim/ssp.py`; written via a temporary file and a rename)."""
    return ssp.build(plant_fmu.parent / "ClosedLoop.ssp", plant_fmu, controller_fmu)


def _check(y, yref, what):
    """libcosim / fmpy-SSP row k (after step k) against run_loop row k+1."""
    assert np.all(np.isfinite(y))
    rel = M.rel_error(y[:-1], yref[1:])
    worst = max(zip(rel, M.REC_NAMES))
    print(f"{what}: max relative difference {worst[0]:.2e} ({worst[1]})")
    assert worst[0] < TOL, list(zip(M.REC_NAMES, rel))
    assert np.sqrt(np.mean(yref[:, -4:] ** 2)) > 1.0, "the controller acts"
    return worst[0]


def test_libcosimpy_imports():
    from libcosimpy.CosimExecution import CosimExecution  # noqa: F401
    from libcosimpy import __about__
    assert __about__.__version__ == "0.0.6"


def test_libcosim_osp_config_matches_fmpy_jacobi(road, reference):
    _, y, status = M.libcosim_run(M.OSP_CONFIG, road)
    assert status.current_time == len(road) * 1_000_000
    _check(y, reference("Passenger"), "libcosim OSP Passenger 10 s")


def test_libcosim_difference_is_its_step_size_arithmetic(plant_fmu, controller_fmu, road):
    """libcosim keeps time in integer nanoseconds and passes the step size t_{k+1} - t_k as a
    double difference, which is not exactly 0.001 from step 8 on: fmpy's loop with the same step
    sizes gives libcosim's results bit for bit."""
    n = 3000
    _, y, _ = M.libcosim_run(M.OSP_CONFIG, road[:n])
    assert np.array_equal(y, M.fmpy_loop_libcosim_times(plant_fmu, controller_fmu, road[:n]))


@pytest.mark.parametrize("design", ["SeatPosition", "VehicleCoG", "Occupants"])
def test_libcosim_osp_other_designs(plant_fmu, controller_fmu, road, reference, design, tmp_path):
    """libcosim drops Enumeration variables: the design is chosen through an Integer-declared
    copy of the controller FMU (same binary) and an OSP initial value."""
    n = len(road)
    ctl = M.integer_design_copy(controller_fmu, tmp_path)
    cfg = M.write_osp_config(tmp_path, plant_fmu, ctl, design)
    _, y, _ = M.libcosim_run(cfg, road[:n])
    _check(y, reference(design, n), f"libcosim OSP {design} 10 s")
    assert M.rel_error(y[:-1], reference("Passenger", n)[1:]).max() > 1e-3, "the design was applied"


def test_libcosim_ssp_matches_fmpy_jacobi(archive, road, reference):
    _, y, _ = M.libcosim_run(archive, road, ssp=True)
    _check(y, reference("Passenger"), "libcosim SSP Passenger 10 s")


def test_libcosim_ignores_the_design_of_ssp_variants(archive, road, reference, tmp_path):
    """Documents a libcosim 0.0.6 limitation: the SeatPosition.ssd variant's design = 2 is
    dropped (Enumeration variable not supported), so libcosim runs the default Passenger."""
    n = 2001
    _, y, _ = M.libcosim_run(f"{archive}:SeatPosition.ssd", road[:n], ssp=True, extract_dir=tmp_path)
    assert M.rel_error(y[:-1], reference("Passenger", n)[1:]).max() < TOL


def test_ssp_archive_layout_schema_and_determinism(archive, plant_fmu, controller_fmu, tmp_path):
    from fmpy.ssp.ssd import read_ssd, read_ssv, validate_tree
    from lxml import etree
    with zipfile.ZipFile(archive) as z:
        names = sorted(z.namelist())
        assert names == sorted(["SystemStructure.ssd", "SeatPosition.ssd", "VehicleCoG.ssd",
                                "Occupants.ssd",
                                "resources/VehiclePassenger.fmu", "resources/HinfController.fmu",
                                "resources/Passenger.ssv", "resources/SeatPosition.ssv",
                                "resources/VehicleCoG.ssv", "resources/Occupants.ssv"])
        assert z.read("resources/HinfController.fmu") == controller_fmu.read_bytes()
        for n in names:
            if n.endswith(".ssd"):
                validate_tree(etree.fromstring(z.read(n)), "SystemStructureDescription.xsd")
    s = read_ssd(str(archive))  # validates SystemStructure.ssd
    assert [c.name for c in s.system.elements] == ["plant", "controller"]
    conns = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in s.system.connections}
    assert conns == {("plant", f"sensor.a{i}", "controller", f"a{i}") for i in range(1, 5)} | \
                    {("controller", f"F{i}", "plant", f"F{i}") for i in range(1, 5)}
    for d, v in ssp.DESIGNS.items():
        ps = read_ssv(str(archive), resource=f"resources/{d}.ssv")
        assert {p.name: p.value for p in ps.parameters}["design"] == str(v)
    again = ssp.build(tmp_path / "again.ssp", plant_fmu, controller_fmu)
    assert again.read_bytes() == archive.read_bytes()


@pytest.mark.parametrize("design", DESIGNS)
def test_fmpy_ssp_runner_with_constant_road(archive, plant_fmu, controller_fmu, design):
    """fmpy's simulate_ssp on the archive: parameter set of the design from its .ssv, a
    constant road (different per wheel) as start values of plant.zr1..4."""
    n, const = 10_000, [0.01, -0.005, 0.02, 0.0]
    _, y = M.fmpy_ssp_run(archive, n, design, constant_road=const)
    _, yref = M.fmpy_reference(plant_fmu, controller_fmu, np.tile(const, (n + 1, 1)), design)
    _check(np.vstack([y, y[-1:]]), yref, f"fmpy SSP {design} constant road 10 s")


def test_fmpy_ssp_runner_with_road_inputs(plant_fmu, controller_fmu, road, tmp_path):
    """fmpy's simulate_ssp drives system-level road inputs, one step late: it sets them at the
    start of a step but passes them to the plant with the connections after the step."""
    n = 10_000
    a = ssp.build(tmp_path / "road.ssp", plant_fmu, controller_fmu, road_inputs=True)
    _, y = M.fmpy_ssp_run(a, n, "Passenger", road=road[:n])
    shifted = np.vstack([np.zeros((1, 4)), road[:n]])
    _, yref = M.fmpy_reference(plant_fmu, controller_fmu, shifted, "Passenger")
    _check(np.vstack([y, y[-1:]]), yref, "fmpy SSP Passenger road inputs (delayed one step) 10 s")


@pytest.mark.parametrize("design", DESIGNS)
def test_native_master_orders_match_fmpy_run_loop(native_fmus, plant_fmu, controller_fmu, road, design,
                                                  tmp_path):
    """loop_driver.c --order jacobi | plant-first | controller-first over the 10 s class C road:
    every call fmi2OK, finite and bounded, the controller acting; each sequential order equal to
    run_loop of the same order (head1.az and F1..4) bit for bit (measured: max |diff| 0, every
    design); plant first and controller first the same loop (bit for bit: the controller's
    forces before any step and after a step on the car at rest are both 0, and from there on
    each controller step sees the same sensor sample); the sequential loop not the Jacobi one."""
    exe = native.compile_driver(tmp_path)
    y = {}
    for order in native.ORDERS:
        info, y[order] = native.run(*native_fmus, road, design, exe=exe, order=order)
        assert (info["steps"], info["status"], info["nonfinite_ok"], info["order"]) == (len(road), 0, 0, order), info
        assert np.all(np.isfinite(y[order])) and np.abs(y[order][:, 1:]).max() < 2e4
        assert np.sqrt(np.mean(y[order][:, 1:] ** 2)) > 100.0, "the controller acts"
    for order in ("plant-first", "controller-first"):
        _, yf = run_loop(str(plant_fmu), str(controller_fmu), road, design, order=order, record=["head1.az"])
        rel = M.rel_error(y[order], yf)
        print(f"\n{design} {order}: native vs fmpy run_loop max |diff| / max |ref| {rel.max():.1e}")
        assert np.array_equal(y[order], yf), list(zip(native.NAMES, rel))
    assert np.array_equal(y["plant-first"], y["controller-first"])
    assert M.rel_error(y["plant-first"], y["jacobi"]).max() > 1e-3, "the order was applied"
