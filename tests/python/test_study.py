"""Design studies (suspension_tools.study, bash scripts/study.sh): bad specs refused before any work, the
shipped smoke study end to end through the CLI, a rerun that computes nothing, a worker and
the client killed mid-run without a finished case lost or computed twice, a failing case
recorded with its error."""
import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
pq = pytest.importorskip("pyarrow.parquet")
pytest.importorskip("dask.distributed")

from suspension_tools.study.run import run_study  # noqa: E402
from suspension_tools.study.spec import StudyError, Variables, load, parse  # noqa: E402
from suspension_tools.study.store import Store  # noqa: E402

STUDY_SH = ROOT / "scripts" / "study.sh"


@pytest.fixture(scope="module")
def variables(plant_fmu, controller_fmu):
    return Variables.of(plant_fmu, controller_fmu)


def spec(body, study='name = "t"\ndesigns = ["Passenger"]'):
    return f"[study]\n{study}\n{body}"


@pytest.mark.parametrize("text, message", [
    (spec('[parameters."passenger1.mass"]\ndistribution = "values"\nvalues = [45.0]'),
     "VehiclePassenger.fmu has no parameter 'passenger1.mass'"),
    (spec('[parameters."passenger1.mb"]\ndistribution = "values"\nvalues = [45.0, -3.0]'),
     "parameters.passenger1.mb: the value -3 kg must be > 0"),
    (spec('[parameters."passenger1.mb"]\ndistribution = "normal"\nmean = 45.0\nstd = 40.0',
          'name = "t"\nsamples = 200\nseed = 1'),
     "parameters.passenger1.mb: the value -"),
    (spec('[parameters."passenger1.kp3"]\ndistribution = "uniform"\nlow = 9e4\nhigh = 9e4'),
     "uniform low = 90000.0 >= high = 90000.0: an empty range"),
    (spec('[parameters."passenger1.kp3"]\ndistribution = "values"\nvalues = []'),
     "parameters.passenger1.kp3.values: the list is empty"),
    (spec('[parameters."passenger1.kp3"]\ndistribution = "grid"\nstart = 1e4\nstop = 2e4\nnum = 0'),
     "num = 0: an empty range"),
    (spec("", 'name = "t"\ndesigns = ["Passenger", "Comfort"]'),
     "study.designs[1]: unknown design 'Comfort'"),
    (spec("", 'name = "t"\nroad_classes = ["Z"]'), "unknown road class 'Z'"),
    (spec("", 'name = "t"\nspeeds_kmh = [-10.0]'), "speed -10.0 km/h must be > 0"),
    (spec("", 'name = "t"\nduration = 2.0\ndiscard = 2.0'), "discard = 2.0 s must lie in [0, duration"),
    (spec("", 'name = "t"\nsamples = 0'), "an empty population"),
    (spec("", 'name = "t"\nspeed = 60'), "study: unknown key(s) ['speed']"),
    (spec('[controller]\nforce_limt = 1000.0'), "controller.force_limt: HinfController.fmu has no such"),
    (spec('[parameters."passenger1.kp3"]\ndistribution = "gauss"\nmean = 1.0'), "distribution 'gauss'"),
    (spec('[parameters."passenger1.kp3"]\ndistribution = "normal"\nmean = 1.0'), "normal needs ['std']"),
    ("[study\n", "not valid TOML"),
    (spec('[parameters."passenger1.kp3"]\ndistribution = "values"\nvalues = [nan]'), "is not a finite number"),
])
def test_bad_specs_are_refused_with_a_clear_error(variables, text, message):
    with pytest.raises(StudyError) as e:
        parse(text, variables)
    assert message in str(e.value), str(e.value)


def test_a_bad_spec_stops_the_command_before_any_work(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(spec('[parameters."passenger1.mb"]\ndistribution = "values"\nvalues = [-45.0]'))
    out = tmp_path / "out"
    r = subprocess.run(["bash", str(STUDY_SH), str(bad), "--out", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "study: error: parameters.passenger1.mb: the value -45 kg must be > 0" in r.stderr, r.stderr
    assert not out.exists()


def test_the_spec_expands_into_the_product_of_its_axes(variables):
    s = parse(spec('[parameters."passenger1.kp3"]\ndistribution = "values"\nvalues = [5e4, 9e4]\n'
                   '[parameters."passenger1.mb"]\ndistribution = "lognormal"\nmean = 45.0\nstd = 5.0',
                   'name = "t"\ndesigns = ["Passive", "Passenger"]\nspeeds_kmh = [40.0, 60.0]\n'
                   'samples = 3\nseed = 7'), variables)
    cases = s.cases()
    assert len(cases) == 2 * 2 * 2 * 3
    mb = sorted({c["params"]["passenger1.mb"] for c in cases})
    assert len(mb) == 3 and all(30 < m < 60 for m in mb)
    assert parse(spec('[parameters."passenger1.mb"]\ndistribution = "lognormal"\nmean = 45.0\nstd = 5.0',
                      'name = "t"\nsamples = 3\nseed = 7'), variables).random["passenger1.mb"].tolist() \
        == s.random["passenger1.mb"].tolist(), "the draws depend on the seed only"


def _summary(stdout):
    return json.loads(next(ln for ln in stdout.splitlines() if ln.startswith("{")))


def test_smoke_study_through_the_command_and_a_rerun_computes_nothing(tmp_path, plant_fmu, controller_fmu):
    out = tmp_path / "smoke"
    cmd = ["bash", str(STUDY_SH), str(ROOT / "studies" / "smoke.toml"), "--out", str(out), "--no-progress"]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - t0
    assert r.returncode == 0, r.stdout + r.stderr
    s = _summary(r.stdout)
    assert (s["cases"], s["computed"], s["failed"]) == (15, 15, 0), s
    print(f"\nsmoke study: {elapsed:.1f} s, {s['cases_per_s']:.2f} cases/s")
    t = pq.read_table(out / "results.parquet").to_pydict()
    assert len(t["key"]) == len(set(t["key"])) == 15
    assert set(t["design"]) == {"Passive", "Passenger", "SeatPosition", "VehicleCoG", "Occupants"}
    assert all(e == "" for e in t["error"])
    for m in ("head1_wk_rms", "head2_wk_rms", "rms_force_n", "peak_force_n"):
        assert np.all(np.isfinite(t[m])), m
    by = {(d, k): (h, f) for d, k, h, f in zip(t["design"], t["param.passenger1.kp3"], t["head1_wk_rms"],
                                                 t["rms_force_n"])}
    # the designs act (the paper's ordering on the nominal passenger) and the passive car applies no force
    assert by[("Passive", 96000.0)][1] == 0.0
    assert by[("Passenger", 96000.0)][0] < by[("SeatPosition", 96000.0)][0] < by[("VehicleCoG", 96000.0)][0] \
        < by[("Passive", 96000.0)][0]
    # the analytic statistics of every case: the design records' for the nominal passenger, and
    # a 3 s record within the scatter of such short records (the simulated road's band also
    # differs: 0.011 cycle/m .. Nyquist against the records' first-order cut-off). Measured worst:
    # head 1 15 % (Passenger), force 27 % (VehicleCoG, whose ~1 Hz body modes a 3 s record holds
    # three periods of); bound 35 %.
    records = {"Passive": "passive", "Passenger": "passenger", "SeatPosition": "seat", "VehicleCoG": "cog",
               "Occupants": "occupants"}
    for d, k, h, a, f, af in zip(t["design"], t["param.passenger1.kp3"], t["head1_wk_rms"],
                                 t["analytic_head1_wk_rms"], t["rms_force_n"], t["analytic_rms_force_n"]):
        assert np.isfinite(a) and np.isfinite(af), (d, k)
        assert abs(h / a - 1) < 0.35, (d, k, h, a)
        if d != "Passive":
            assert abs(f / af - 1) < 0.35, (d, k, f, af)
        if k == 96000.0:
            rec = json.loads((pathlib.Path(plant_fmu).parent / "designs" / f"{records[d]}.json").read_text())
            stats = rec.get("discrete", {}).get("record", rec)["stats"]
            assert a == pytest.approx(stats["weighted_rms"][3], rel=1e-9), d
            assert af == pytest.approx(stats["rms_force_n"], rel=1e-9, abs=1e-9), d
    import hashlib
    assert set(t["sha256.plant"]) == {hashlib.sha256(pathlib.Path(plant_fmu).read_bytes()).hexdigest()}
    assert (out / "report.md").exists() and (out / "box_passenger1_kp3.png").exists()
    report = (out / "report.md").read_text()
    assert "## Percentiles" in report and "## Worst case of each design" in report
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    s = _summary(r.stdout)
    assert (s["already_done"], s["computed"]) == (15, 0), s
    assert len(pq.read_table(out / "results.parquet").column("key")) == 15


def _quick(variables, n, name="kill"):
    return parse(spec('[parameters."passenger1.kp3"]\ndistribution = "grid"\nstart = 6e4\nstop = 1.3e5\n'
                      f'num = {n}', f'name = "{name}"\ndesigns = ["Passive"]\nduration = 2.0\ndiscard = 0.5'),
                 variables)


def test_a_killed_worker_loses_no_case_and_computes_none_twice(tmp_path, variables, plant_fmu, controller_fmu):
    from dask.distributed import Client, LocalCluster
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=50)
    client = Client(cluster)
    killed = []

    def kill_one(summary):
        if not killed:
            pid = next(iter(client.run(os.getpid).values()))
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)
    try:
        study = _quick(variables, 16)
        s = run_study(study, plant_fmu, controller_fmu, tmp_path, scheduler=cluster.scheduler_address,
                      chunk=1, batch=1, progress=False, on_batch=kill_one)
    finally:
        client.close()
        cluster.close()
    assert killed, "no worker was killed"
    assert (s["cases"], s["computed"], s["failed"]) == (16, 16, 0), s
    keys = Store(tmp_path).read(columns=["key"]).column("key").to_pylist()
    assert len(keys) == len(set(keys)) == 16


def test_a_killed_client_loses_no_finished_case_and_the_rerun_completes(tmp_path, plant_fmu):
    study = tmp_path / "kill.toml"
    study.write_text(spec('[parameters."passenger1.kp3"]\ndistribution = "grid"\nstart = 6e4\nstop = 1.3e5\n'
                          'num = 24', 'name = "kill"\ndesigns = ["Passive"]\nduration = 2.0\ndiscard = 0.5'))
    out = tmp_path / "out"
    cmd = ["bash", str(STUDY_SH), str(study), "--out", str(out), "--no-progress", "--chunk", "1",
           "--no-report"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    parts = out / "results.parquet"
    deadline = time.time() + 300
    while time.time() < deadline and not list(parts.glob("part-*.parquet")):
        time.sleep(0.2)
    os.killpg(p.pid, signal.SIGKILL)  # the client and its LocalCluster, mid-run
    p.communicate()
    first = Store(out).read(columns=["key"]).column("key").to_pylist()
    assert 0 < len(first) < 24, len(first)
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    s = _summary(r.stdout)
    assert s["already_done"] == len(first) and s["computed"] == 24 - len(first), s
    keys = Store(out).read(columns=["key"]).column("key").to_pylist()
    assert len(keys) == len(set(keys)) == 24


def test_a_failing_case_is_recorded_with_its_error(tmp_path, variables, plant_fmu, controller_fmu):
    # a negative force_limit passes the spec (a number) but the FMU refuses it in fmi2SetReal
    # (fmi2Error, "force_limit must be >= 0"): the case is a result with its error, the passive
    # case (no controller) is computed
    study = parse(spec("[controller]\nforce_limit = -1.0",
                       'name = "fail"\ndesigns = ["Passive", "SeatPosition"]\nduration = 2.0\ndiscard = 0.5'),
                  variables)
    s = run_study(study, plant_fmu, controller_fmu, tmp_path, engine="serial", progress=False)
    assert (s["computed"], s["failed"]) == (2, 1), s
    t = Store(tmp_path).read().to_pydict()
    row = {d: (e, h) for d, e, h in zip(t["design"], t["error"], t["head1_wk_rms"])}
    assert row["Passive"][0] == "" and np.isfinite(row["Passive"][1])
    assert "FMICallException" in row["SeatPosition"][0] and np.isnan(row["SeatPosition"][1]), row


def test_the_report_groups_names_values_and_ranges(tmp_path):
    """Road classes (names), a grid (a few values) and a continuous draw (quantile bins) are each
    a box plot; the percentile and worst-case tables name every design."""
    import pyarrow as pa
    from suspension_tools.study.report import write_report
    rng = np.random.default_rng(3)
    n = 40
    t = pa.table({"key": [f"k{i}" for i in range(n)], "design": ["Passive", "Passenger"] * (n // 2),
                  "road_class": ["C", "D"] * (n // 2), "speed_kmh": [60.0] * n, "seed": [1] * n,
                  "param.passenger1.kp3": [5e4, 9e4, 1.3e5, 9e4] * (n // 4),
                  "param.passenger1.mb": rng.normal(45, 5, n).tolist(),
                  "head1_wk_rms": rng.uniform(0.1, 1.0, n).tolist(), "head2_wk_rms": [0.5] * n,
                  "rms_force_n": rng.uniform(0, 2000, n).tolist(), "analytic_head1_wk_rms": [0.4] * n,
                  "analytic_rms_force_n": [1000.0] * n, "error": [""] * (n - 1) + ["FMICallException: x"]})
    report = write_report(t, tmp_path, "t").read_text()
    for name in ("road_class", "passenger1_kp3", "passenger1_mb"):
        assert (tmp_path / f"box_{name}.png").stat().st_size > 1000, name
    assert report.index("| Passive |") < report.index("| Passenger |")
    assert "## Failed cases" in report and "FMICallException: x" in report


def test_an_existing_cluster_started_with_the_dask_commands(tmp_path, variables, plant_fmu, controller_fmu):
    """`dask scheduler` (without the study code) and `dask worker` processes: the study runs
    on them; a worker without the study code is refused with a clear error. "Without the study
    code": a package ``suspension_tools`` that has no ``study`` ahead of the installed one on
    PYTHONPATH (as an older or another install would be)."""
    import socket
    bin_dir = pathlib.Path(sys.executable).parent
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    bare = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    stub = tmp_path / "stub"
    (stub / "suspension_tools").mkdir(parents=True)
    (stub / "suspension_tools" / "__init__.py").write_text('"""A suspension_tools without the study code."""\n')
    without_study = dict(bare, PYTHONPATH=str(stub))
    procs = [subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--port", str(port), "--no-dashboard"],
                              env=without_study, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]

    def worker(env):
        procs.append(subprocess.Popen([str(bin_dir / "dask"), "worker", address, "--nworkers", "1",
                                       "--nthreads", "1", "--no-dashboard"], env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))

    def wait_for(n):
        from dask.distributed import Client
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(n, timeout=60)
    try:
        worker(bare)
        wait_for(1)
        s = run_study(_quick(variables, 4, "external"), plant_fmu, controller_fmu, tmp_path / "ok",
                      scheduler=address, chunk=1, progress=False)
        assert (s["computed"], s["failed"]) == (4, 0), s
        worker(without_study)
        wait_for(2)
        with pytest.raises(StudyError) as e:
            run_study(_quick(variables, 4, "external"), plant_fmu, controller_fmu, tmp_path / "bad",
                      scheduler=address, chunk=1, progress=False)
        assert "cannot import the study code" in str(e.value), str(e.value)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
