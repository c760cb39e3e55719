"""Shared fixtures: where the repository, the built FMUs and the Rust tools are."""
import os
import pathlib
import sys
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIST = pathlib.Path(os.environ.get("FMU_DIST", ROOT / "dist"))
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


def _need(path: pathlib.Path, how: str) -> pathlib.Path:
    if not path.exists():
        pytest.fail(f"{path} is missing; build it first with: {how}")
    return path


@pytest.fixture(scope="session")
def plant_fmu() -> pathlib.Path:
    return _need(DIST / "VehiclePassenger.fmu", "cargo run --release -p packaging -- build")


@pytest.fixture(scope="session")
def vp_simulate() -> pathlib.Path:
    exe = TARGET / "release" / "vp-simulate"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "fmu-plant", "--bin", "vp-simulate"], cwd=ROOT, check=True)
    return _need(exe, "cargo build --release -p fmu-plant --bin vp-simulate")


@pytest.fixture(scope="session")
def controller_fmu() -> pathlib.Path:
    return _need(DIST / "HinfController.fmu", "bash scripts/build.sh")


def _tool(name: str, package: str) -> pathlib.Path:
    exe = TARGET / "release" / name
    if not exe.exists():
        subprocess.run(["cargo", "build", "--release", "-p", package, "--bin", name], cwd=ROOT, check=True)
    return _need(exe, f"cargo build --release -p {package} --bin {name}")


@pytest.fixture(scope="session")
def closed_loop_bin() -> pathlib.Path:
    return _tool("closed-loop", "fmu-controller")


@pytest.fixture(scope="session")
def ride_table() -> pathlib.Path:
    """The ride crate's weightings and road PSDs as JSON (ride/src/bin/ride-table.rs)."""
    return _tool("ride-table", "ride")


@pytest.fixture(scope="session")
def native_fmus(plant_fmu, controller_fmu):
    """Both FMUs extracted for the native C master (tests/cosim/native.py), removed at the end."""
    sys.path.insert(0, str(ROOT / "tests"))
    from cosim import native
    e = native.Extracted(plant_fmu), native.Extracted(controller_fmu)
    yield e
    for x in e:
        x.cleanup()
