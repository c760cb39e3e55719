"""``suspension-reproduce`` (``python -m suspension_tools.reproduce``): the paper's closed loop through fmpy, the metrics of its Figs 11-18,
statistics (seeds, long run, analytic), the paper's claims checked, report/ written."""
from __future__ import annotations

import argparse
import pathlib
import sys

from .sim import ROOT, Paths, ReproduceError


def parse(argv=None):
    p = argparse.ArgumentParser(
        prog="suspension-reproduce",
        description="Reproduce section 4 of Suzuki & Takahashi (H-infinity active suspension for the "
                    "passenger's head) with dist/VehiclePassenger.fmu and dist/HinfController.fmu: passive car "
                    "and the Vehicle CoG, Seat Position and Passenger designs on an ISO 8608 class C road at "
                    "16.6 m/s; writes results.json, Figs 11-18 (PNG) and index.md.",
        epilog="Installed into .venv by bash scripts/setup-venv.sh. Build the FMUs first: bash scripts/build.sh")
    p.add_argument("--out", type=pathlib.Path, default=ROOT / "report", help="output directory (default: report/)")
    p.add_argument("--duration", type=float, default=10.0, help="paper-length co-simulation [s] (default 10)")
    p.add_argument("--seed", type=int, default=1, help="road seed of the paper-length run (default 1)")
    p.add_argument("--long-duration", type=float, default=300.0,
                   help="long record per configuration [s], for the comparison with the analytic values (default 300)")
    p.add_argument("--seeds", type=int, default=8, help="number of seeds of paper-length records for the scatter (default 8; 0 or 1: none)")
    p.add_argument("--discard", type=float, default=1.0, help="start-up left out of every metric [s] (default 1)")
    p.add_argument("--impulse-seconds", type=float, default=20.0, help="length of the impulse responses [s] (default 20)")
    p.add_argument("--dist", type=pathlib.Path, default=None, help="folder of the FMUs and designs/ (default dist/ or $FMU_DIST)")
    p.add_argument("--engine", choices=["binary", "fmpy"], default="binary",
                   help="what runs the impulse responses, seeds and long records: the monolithic Rust loop "
                        "target/release/closed-loop (default) or the FMUs through fmpy; the paper-length runs always use fmpy")
    p.add_argument("--jobs", type=int, default=2, help="parallel closed-loop processes (default 2)")
    p.add_argument("--quiet", action="store_true", help="no progress lines and tables")
    return p.parse_args(argv)


def main(argv=None):
    a = parse(argv)
    from . import pipeline, report
    try:
        if a.long_duration < 20:
            raise ReproduceError("--long-duration must be at least 20 s (4 parts of at least 5 s)")
        res, series = pipeline.run(duration=a.duration, seed=a.seed, long_duration=a.long_duration,
                                   seeds=a.seeds, discard=a.discard, impulse_seconds=a.impulse_seconds,
                                   paths=Paths(dist=a.dist), quiet=a.quiet, parallel=max(1, a.jobs),
                                   engine=a.engine)
        report.write(a.out, res, series, quiet=a.quiet)
    except ReproduceError as e:
        print(f"reproduce: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
