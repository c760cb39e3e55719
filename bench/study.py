"""Throughput of design studies (suspension_tools.study): cases per second through a plain single-process
loop (fmi2Reset between cases, and new instances per case) and on a LocalCluster of 1 and 2
workers, and the fixed cost per case (the intercept of the time per case against the simulated
duration: instantiation or reset, road, metrics, the analytic statistics, scheduling).

    .venv/bin/python bench/study.py [--cases 48] [--duration 10]

Prints a Markdown table (tools/src/suspension_tools/study/README.md quotes it with the machine it ran on).
"""
import argparse
import pathlib
import tempfile

from suspension_tools.study.run import run_study
from suspension_tools.study.spec import Variables, parse

ROOT = pathlib.Path(__file__).resolve().parents[1]


def study_of(variables, cases, duration):
    return parse(f"""[study]
name = "bench"
designs = ["Passenger"]
duration = {duration}
discard = 1.0
[parameters."passenger1.kp3"]
distribution = "grid"
start = 60000.0
stop = 130000.0
num = {cases}
""", variables)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=48)
    ap.add_argument("--duration", type=float, default=10.0)
    a = ap.parse_args()
    plant, ctl = ROOT / "dist" / "VehiclePassenger.fmu", ROOT / "dist" / "HinfController.fmu"
    variables = Variables.of(plant, ctl)
    runs = [("plain loop, fmi2Reset", dict(engine="serial")),
            ("plain loop, new instances", dict(engine="serial", reuse=False)),
            ("dask, 1 worker", dict(engine="dask", workers=1)),
            ("dask, 2 workers", dict(engine="dask", workers=2))]
    import time
    from dask.distributed import Client, LocalCluster
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, \
            Client(c):
        startup = time.perf_counter() - t0
    print(f"{a.cases} cases of the Passenger design, {a.duration} s each (1 ms loop through fmpy); "
          f"starting a LocalCluster of 2 workers takes {startup:.1f} s (in the dask rows)\n")
    print("| engine | cases/s | s per case | fixed cost per case [s] |")
    print("|---|---|---|---|")
    for label, kw in runs:
        rates = {}
        for dur in (a.duration, 2.0):
            with tempfile.TemporaryDirectory() as out:
                s = run_study(study_of(variables, a.cases, dur), plant, ctl, out, progress=False, chunk=2, **kw)
            assert s["failed"] == 0, s
            rates[dur] = s["cases_per_s"]
        per = {d: 1.0 / r for d, r in rates.items()}
        # time per case = fixed + slope * duration, from the two durations
        slope = (per[a.duration] - per[2.0]) / (a.duration - 2.0)
        fixed = per[2.0] - slope * 2.0
        print(f"| {label} | {rates[a.duration]:.3f} | {per[a.duration]:.3f} | {fixed:.3f} |", flush=True)


if __name__ == "__main__":
    main()
