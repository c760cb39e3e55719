#!/usr/bin/env bash
# All tests: Rust unit and integration tests, then the Python suite against the built FMUs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-venv.sh
bash scripts/build.sh
cargo test --release --workspace
.venv/bin/python -m pytest -q --durations=25 tests/python
