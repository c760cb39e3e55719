"""suspension-study SPEC [options] (bash scripts/study.sh, python -m suspension_tools.study): runs
a design study (README.md here)."""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

from ..checkout import ROOT
from .report import write_report
from .run import run_study
from .spec import StudyError, Variables, load
from .store import Store



def main(argv=None):
    ap = argparse.ArgumentParser(prog="suspension-study", description="Design studies of the FMUs on dask.")
    ap.add_argument("spec", help="study spec (TOML), e.g. studies/smoke.toml")
    ap.add_argument("--out", help="output folder (default studies/out/<study name>)")
    ap.add_argument("--scheduler", help="address of an existing dask scheduler, tcp://HOST:PORT "
                    "(default: an embedded LocalCluster)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    ap.add_argument("--engine", choices=["dask", "serial"], default="dask",
                    help="serial: this process, no dask (default dask)")
    ap.add_argument("--chunk", type=int, default=4, help="cases per dask task (default 4)")
    ap.add_argument("--fresh-instances", action="store_true",
                    help="instantiate the FMUs for every case instead of fmi2Reset")
    ap.add_argument("--dist", default=str(ROOT / "dist"), help="folder of the FMUs (default dist/)")
    ap.add_argument("--no-report", action="store_true", help="results only")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    a = ap.parse_args(argv)
    try:
        dist = pathlib.Path(a.dist)
        plant, controller = dist / "VehiclePassenger.fmu", dist / "HinfController.fmu"
        missing = [str(p) for p in (plant, controller) if not p.is_file()]
        if missing:
            raise StudyError(f"missing {missing}: build the FMUs first (bash scripts/build.sh)")
        if a.workers < 1 or a.chunk < 1:
            raise StudyError("--workers and --chunk must be >= 1")
        variables = Variables.of(plant, controller)
        study = load(a.spec, variables)
        out = pathlib.Path(a.out) if a.out else ROOT / "studies" / "out" / study.name
        out.mkdir(parents=True, exist_ok=True)
        cases = study.cases()
        print(f"study {study.name}: {len(cases)} cases ({len(study.designs)} designs x "
              f"{len(study.road_classes)} road classes x {len(study.speeds_kmh)} speeds x "
              f"{len(study.seeds)} seeds x {len(cases) // max(1, len(study.designs) * len(study.road_classes) * len(study.speeds_kmh) * len(study.seeds))} "
              f"parameter sets), {study.duration} s each -> {out}", flush=True)
        summary = run_study(study, plant, controller, out, scheduler=a.scheduler, workers=a.workers,
                            engine=a.engine, chunk=a.chunk, reuse=not a.fresh_instances,
                            progress=not a.no_progress)
    except StudyError as e:
        print(f"study: error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(summary))
    if not a.no_report:
        table = Store(out).read()
        if table.num_rows:
            print(f"report: {write_report(table, out, study.name)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
