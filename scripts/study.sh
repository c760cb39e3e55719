#!/usr/bin/env bash
# Runs a design study: bash scripts/study.sh SPEC [--scheduler tcp://HOST:PORT] [--workers N]
# [--out DIR] [--engine serial] ... (tests/study/README.md). Needs the FMUs in dist/
# (bash scripts/build.sh) and .venv (bash scripts/setup-venv.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-venv.sh
PYTHONPATH="$PWD/tests${PYTHONPATH:+:$PYTHONPATH}" exec .venv/bin/python -m study "$@"
