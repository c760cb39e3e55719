"""Instantiation and initialization time of HinfController.fmu through fmpy when it synthesizes
its controller (a `loop_delay` other than 1, a `sample_period` other than the shipped 1 ms):
the `cosim.Slave` of tests/python with each parameter, per design, median of 3 runs.

    .venv/bin/python bench/fmu_synthesis_time.py [FMU ...]

With several FMUs (for instance the builds of two commits) the runs are interleaved.
"""
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tests.python import cosim  # noqa: E402

CASES = [("loop_delay 0", {"loop_delay": 0}), ("loop_delay 2", {"loop_delay": 2}),
         ("sample_period 0.002", {"sample_period": 0.002}),
         ("sample_period 0.005", {"sample_period": 0.005})]


def once(fmu, design, params):
    t = time.perf_counter()
    s = cosim.Slave(fmu, "K", {"design": design, **params}, log=[])
    elapsed = time.perf_counter() - t
    s.fmu.terminate()
    s.fmu.freeInstance()
    return elapsed


def main():
    fmus = sys.argv[1:] or [str(ROOT / "dist" / "HinfController.fmu")]
    for f in fmus:
        if not pathlib.Path(f).exists():
            sys.exit(f"{f} missing: bash scripts/build.sh")
    print(f"| parameter | FMU | {' | '.join(cosim.DESIGNS)} |")
    print("|---|---|" + "---|" * len(cosim.DESIGNS))
    for name, params in CASES:
        runs = {f: {d: [] for d in cosim.DESIGNS} for f in fmus}
        for _ in range(3):
            for d in cosim.DESIGNS:
                for f in fmus:
                    runs[f][d].append(once(f, d, params))
        for f in fmus:
            cells = " | ".join(f"{statistics.median(runs[f][d]):.3f} s" for d in cosim.DESIGNS)
            print(f"| {name} | {pathlib.Path(f).name} | {cells} |", flush=True)


if __name__ == "__main__":
    main()
