"""Initialization time of HinfController.fmu through fmpy when it synthesizes its controller (a
`loop_delay` other than 1, a `sample_period` other than the shipped 1 ms), per design, minimum
and median of RUNS runs (default 5):

- `FMU`: what the FMU does, `fmi2Instantiate` through `fmi2ExitInitializationMode` (the
  library loaded, the parameters set): the synthesis with its instantiation;
- `with extraction`: also fmpy's reading of modelDescription.xml and unzipping of the archive
  (about 22 ms here, a host's cost, paid once per FMU file rather than per instance).

    .venv/bin/python bench/fmu_synthesis_time.py [--runs RUNS] [FMU ...]

With several FMUs (for instance the builds of two commits) the runs are interleaved.
"""
import argparse
import pathlib
import statistics
import sys
import tempfile
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from suspension_tools import cosim

ROOT = pathlib.Path(__file__).resolve().parent.parent

CASES = [("loop_delay 0", {"loop_delay": 0}), ("loop_delay 2", {"loop_delay": 2}),
         ("sample_period 0.002", {"sample_period": 0.002}),
         ("sample_period 0.005", {"sample_period": 0.005})]


def once(fmu, design, params):
    """(FMU part, total) in seconds for one instance."""
    t0 = time.perf_counter()
    md = read_model_description(fmu)
    unzipped = extract(fmu, unzipdir=tempfile.mkdtemp(prefix="K"))
    f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="K")
    log = []
    callbacks = cosim.collecting_callbacks(log)
    t1 = time.perf_counter()
    f.instantiate(callbacks=callbacks, loggingOn=False)
    s = cosim.Slave.__new__(cosim.Slave)
    s.md, s.fmu = md, f
    s.vr = {v.name: v.valueReference for v in md.modelVariables}
    s.var = {v.name: v for v in md.modelVariables}
    s._start({"design": design, **params})
    t2 = time.perf_counter()
    f.terminate()
    f.freeInstance()
    return t2 - t1, t2 - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("fmus", nargs="*")
    a = ap.parse_args()
    fmus = a.fmus or [str(ROOT / "dist" / "HinfController.fmu")]
    for f in fmus:
        if not pathlib.Path(f).exists():
            sys.exit(f"{f} missing: bash scripts/build.sh")
    print("FMU: fmi2Instantiate .. fmi2ExitInitializationMode, minimum (median) of "
          f"{a.runs} runs; with extraction: also fmpy's read_model_description and extract")
    print()
    print(f"| parameter | FMU | {' | '.join(cosim.DESIGNS)} | with extraction (min) |")
    print("|---|---|" + "---|" * len(cosim.DESIGNS) + "---|")
    for name, params in CASES:
        runs = {f: {d: [] for d in cosim.DESIGNS} for f in fmus}
        for _ in range(a.runs):
            for d in cosim.DESIGNS:
                for f in fmus:
                    runs[f][d].append(once(f, d, params))
        for f in fmus:
            cells = " | ".join(
                f"{min(r[0] for r in runs[f][d]):.3f} s "
                f"({statistics.median(r[0] for r in runs[f][d]):.3f})" for d in cosim.DESIGNS)
            total = ", ".join(f"{min(r[1] for r in runs[f][d]):.3f}" for d in cosim.DESIGNS)
            print(f"| {name} | {pathlib.Path(f).name} | {cells} | {total} |", flush=True)


if __name__ == "__main__":
    main()
