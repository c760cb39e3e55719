#!/usr/bin/env bash
# Runs a design study: bash scripts/study.sh SPEC [--scheduler tcp://HOST:PORT] [--workers N]
# [--out DIR] [--engine serial] ... (tools/src/suspension_tools/study/README.md): the command
# suspension-study of .venv (set up here by scripts/setup-venv.sh). Needs the FMUs in dist/
# (bash scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-venv.sh
exec .venv/bin/suspension-study "$@"
